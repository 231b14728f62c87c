"""The application layer: runs a study file end to end and writes what it produces (results
folders, summaries, figures, comparison tables, the HTML report); the commands of
``ehfls-tune`` (``cli.py``) call it.  Nothing below it imports from here (docs/design.md, Layers)."""

__all__ = []
