"""Third-party internals behind adapters (issue 25): every private name of Optuna, numba and
cmaes that the toolkit uses is declared in one adapter module (its ``PRIVATE_API``), the
installed libraries still have each of them (a failure names the library version and what is
gone: the upgrade that broke the adapter), and no other module touches them."""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest

from ehfls_tune.model import numba_cache
from ehfls_tune.tuning.search import cmaes_state
from ehfls_tune.tuning.store import optuna_backend

PACKAGE = Path(__file__).resolve().parents[2] / "ehfls_tune"
ADAPTERS = {
    "tuning/store/optuna_backend.py": optuna_backend,
    "model/numba_cache.py": numba_cache,
    "tuning/search/cmaes_state.py": cmaes_state,
}
#: private third-party names (attribute or module) that only the adapters may use
PRIVATE = re.compile(
    r"\.(_storage|_study_id|_trial_id|_backend|_sigma|_C|_set_uuid|_index_key|_cache_file|_load_index"
    r"|_set_trial_attr_without_commit|_get_prepared_new_trial|_create_scoped_session|_CacheLocator"
    r"|_CacheImpl|_SourceFileBackedLocatorMixin)\b"
    r"|optuna\.storages\._|numba\.core\.caching\._"
)


def _resolve(path: str):
    module, _, name = path.rpartition(".")
    try:
        return importlib.import_module(path)
    except ImportError:
        return getattr(importlib.import_module(module), name)


def _version(path: str) -> str:
    lib = importlib.import_module(path.split(".")[0])
    return f"{lib.__name__} {getattr(lib, '__version__', '?')}"


@pytest.mark.parametrize(
    "owner, attr",
    [entry for adapter in ADAPTERS.values() for entry in adapter.PRIVATE_API],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_the_installed_library_still_has_each_private_name(owner, attr):
    try:
        obj = _resolve(owner)
    except (ImportError, AttributeError):
        pytest.fail(f"{_version(owner)}: {owner} is gone (the adapter needs its {attr})")
    # an instance attribute is set in the class's own code (``self.<attr> = …``)
    present = hasattr(obj, attr) or (inspect.isclass(obj) and f"self.{attr}" in inspect.getsource(obj))
    assert present, f"{_version(owner)}: {owner}.{attr} is gone: the adapter must follow the upstream change"


def test_no_module_but_the_adapters_touches_a_third_party_private_name():
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel in ADAPTERS:
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if PRIVATE.search(code) and "self._" not in code:
                offenders.append(f"ehfls_tune/{rel}:{n}: {line.strip()}")
    assert not offenders, "third-party private names outside the adapters:\n" + "\n".join(offenders)


def test_the_check_can_fail(tmp_path):
    """The pattern catches the accesses the adapters replaced."""
    for code in (
        "study._storage.get_trials()",
        "t._trial_id",
        "cma._sigma",
        "from optuna.storages._rdb import models",
    ):
        assert PRIVATE.search(code), code
