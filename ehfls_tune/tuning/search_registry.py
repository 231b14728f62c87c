"""The search registry: ``Search`` (a name, what it can do, ``run``), ``register_search``,
``get_search``, ``SEARCHES``.

A study file names its search with ``optimizer.sampler`` (``optimizer.type: scipy-de`` names
SciPy's differential evolution); ``run`` picks the registered search of that name and asks it
only what it declares — whether several processes may share it (``multi_process``: ``run
--workers``, ``worker``), whether it handles several objectives — never which one it is.
The built-in searches (ipop-cmaes, nsga2, the Optuna samplers, scipy-de) register in
:mod:`ehfls_tune.tuning.search.searches`; a search defined elsewhere is usable by study files once
registered (docs/design.md, "Searches").

This module imports nothing of the package but :mod:`ehfls_tune.errors`, so the study-file
models can read the registered names.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import BadInput
from ..registry import add_named

__all__ = [
    "SEARCHES",
    "Search",
    "SearchOutcome",
    "get_search",
    "register_search",
    "search_name",
    "unregister_search",
]


@dataclass(frozen=True)
class SearchOutcome:
    """What a search's ``run`` reports: ``interrupted`` (a first Ctrl-C/SIGTERM: the batch in
    progress finished, the folder is written, the local phase skipped); ``n_new`` and
    ``wall_s`` when the search counts its own trials and seconds (None: the caller counts the
    study's complete trials and the seconds around ``run``)."""

    interrupted: bool = False
    n_new: int | None = None
    wall_s: float | None = None


@dataclass(frozen=True)
class Search:
    """One search of the parameter box.

    ``run(problem, study, n_trials, *, progress, warm_start, out) -> SearchOutcome`` runs (or
    resumes) it until ``study`` holds ``n_trials`` complete trials, storing every candidate
    it evaluates as a trial (``tuning/store/trial_store.py``); ``warm_start`` is the study's
    ``optimizer.warm_start`` gains (or None), ``out`` the results folder.

    * ``multi_process``: several worker processes may share one study (each asks Optuna for
      its own trials); False: ``run`` drives it in one process and ``one_process`` says why,
      and what to use instead, in one line (``run --workers`` and ``worker`` refuse it);
    * ``multi_objective``: it handles several objectives (False: the first only);
    * ``keeps_budget``: it stops at ``n_trials`` complete trials exactly (False: it may end a
      generation beyond it, so a study with more trials than its budget is not corrupted).
    * ``summary``: the optimiser line of ``summary.md`` from the study's ``optimizer`` section
      (None: name, batch size, seed).
    """

    name: str
    run: Callable[..., SearchOutcome]
    multi_process: bool = False
    multi_objective: bool = False
    keeps_budget: bool = True
    one_process: str = ""
    summary: Callable[[Any], str] | None = None

    def describe(self, optimizer: Any) -> str:
        """The optimiser line of ``summary.md`` for a study's ``optimizer`` section (``summary``;
        by default the name, batch size and seed)."""
        if self.summary is not None:
            return self.summary(optimizer)
        return f"{self.name}, batch {optimizer.batch_size}, seed {optimizer.seed}"

    def __post_init__(self) -> None:
        if not self.name or not isinstance(self.name, str):
            raise BadInput(f"register_search: a search needs a name; got {self.name!r}")
        if not callable(self.run):
            raise BadInput(f"search {self.name!r}: run must be callable")
        if not self.multi_process and not self.one_process:
            raise BadInput(f"search {self.name!r}: a one-process search says why (one_process=...)")


#: every registered search by name
SEARCHES: dict[str, Search] = {}


def register_search(search: Search, *, replace: bool = False) -> Search:
    """Add ``search`` to the registry (returns it); a name already taken is an error unless
    ``replace``."""
    if not isinstance(search, Search):
        raise BadInput(f"register_search: expected a Search, got {type(search).__name__}")
    return add_named(SEARCHES, search.name, search, "search", BadInput, replace)


def unregister_search(name: str) -> None:
    """Remove a search from the registry (tests)."""
    SEARCHES.pop(name, None)


def get_search(name: str) -> Search:
    """The search by name, or a :class:`~ehfls_tune.errors.BadInput` listing the names."""
    try:
        return SEARCHES[name]
    except (KeyError, TypeError):
        raise BadInput(f"unknown search {name!r}; allowed: {', '.join(SEARCHES)}") from None


def search_name(optimizer: Any) -> str:
    """The name of the search a study's ``optimizer`` section chooses: its ``type`` for SciPy's
    differential evolution, else its sampler (the global one of a hybrid study)."""
    return "scipy-de" if optimizer.type == "scipy-de" else optimizer.sampler
