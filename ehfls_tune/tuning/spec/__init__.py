"""The study file: its models and checks (``study_file``, ``scenario``, ``checks``), metric
labels and units (``labels``), safe study names and the results path (``names``).

The lowest room of tuning: it imports nothing of tuning but the search registry.
"""

__all__: list[str] = []
