"""Reading, choosing, showing: the trials table and the best trial (``trials``), a results
folder read back (``folder``), its evidence checked (``evidence``), ``show`` and
``sensitivity``.  Writing the results folder is ``app/results_writer.py``."""

__all__: list[str] = []
