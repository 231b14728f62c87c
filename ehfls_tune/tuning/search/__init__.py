"""The searches of the parameter box, one module each (``cmaes_search``, ``nsga2_search``,
``ask_tell`` with the Optuna ``samplers``, ``scipy_search``, ``gradient`` and
``stability_nlp`` for IPOPT, ``local`` for the hybrid's local phase), the built-in ones
registered in ``searches``; around them the study opened with its sampler (``study``),
Ctrl-C (``interrupt``), progress, and ``runner`` (several processes on one study).
The top room of tuning."""

__all__: list[str] = []
