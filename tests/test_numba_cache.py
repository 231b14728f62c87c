"""numba caches the toolkit's functions in the source-hash folder, and only those."""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil

import numba
from numba.core.caching import NullCache
from numba.core.dispatcher import Dispatcher

import ehfls_tune
from ehfls_tune.model.numba_cache import ToolkitCacheLocator, cache_dir


def _cached_dispatchers():
    for info in pkgutil.walk_packages(ehfls_tune.__path__, "ehfls_tune."):
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if isinstance(value, Dispatcher) and not isinstance(value._cache, NullCache):
                yield value
    # the per-controller kernels: closures built at run time (sim.engine.kernel_for, batch_map)
    from ehfls_tune.control import CONTROLLERS
    from ehfls_tune.sim.engine import kernel_for
    from ehfls_tune.stability.batch_map import map_kernel_for

    for controller in CONTROLLERS.values():
        yield kernel_for(controller).run_kernel
        yield map_kernel_for(controller)


def test_toolkit_functions_are_cached_under_the_source_hash_folder():
    dispatchers = {d.py_func.__qualname__: d for d in _cached_dispatchers()}
    assert {"run_kernel", "clip"} <= {name.rsplit(".", 1)[-1].split("__")[0] for name in dispatchers}
    for name, d in dispatchers.items():
        locator = d._cache._impl.locator
        assert isinstance(locator, ToolkitCacheLocator), name
        assert locator.get_cache_path().startswith(cache_dir()), name
    assert numba.config.CACHE_DIR != cache_dir()  # numba's own setting is left alone


def test_functions_outside_the_package_keep_numbas_own_cache_rules(tmp_path):
    src = tmp_path / "elsewhere.py"
    src.write_text("from numba import njit\n\n\n@njit(cache=True)\ndef add_one(x):\n    return x + 1\n")
    spec = importlib.util.spec_from_file_location("elsewhere", src)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    locator = module.add_one._cache._impl.locator
    assert not isinstance(locator, ToolkitCacheLocator)
    assert not locator.get_cache_path().startswith(cache_dir())
