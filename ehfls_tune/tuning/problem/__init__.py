"""The batched tuning problem: the search box (``search_space``), the constraints
(``constraints``), objectives and evaluation (``tuning_problem``), evaluation on a Dask
cluster (``cluster``).  Imports the study-file room only."""

__all__: list[str] = []
