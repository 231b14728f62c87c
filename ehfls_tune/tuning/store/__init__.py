"""Where trials are kept: the only room that opens an Optuna storage or SQLAlchemy —
storage URLs and retries (``storage``), Optuna's internals (``optuna_backend``), what a
trial records (``trial_store``), the writer lock, the trial budget, storage integrity, and
the results folder as evidence of a study (``trials_csv``, ``ownership``, ``seed``)."""

__all__: list[str] = []
