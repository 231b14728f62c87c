"""numba caches the toolkit's functions in the source-hash folder, and only those."""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import pkgutil
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba.core.caching import NullCache
from numba.core.dispatcher import Dispatcher

import ehfls_tune
from ehfls_tune.model import numba_cache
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


def _locator_figures(root) -> dict:
    """cache_dir, per-function cache path and source stamp, read in a fresh interpreter
    importing the package from ``root``."""
    code = (
        "import json\n"
        "from ehfls_tune.model.numba_cache import cache_dir\n"
        "from ehfls_tune.model import ops\n"
        "from ehfls_tune.control import get_controller\n"
        "from ehfls_tune.sim.engine import kernel_for\n"
        "from ehfls_tune.stability.batch_map import map_kernel_for\n"
        "loc = ops.clip._cache._impl.locator\n"
        "keys = {}\n"
        "for name in ('pi', 'rasmc'):\n"
        "    for k in (kernel_for(get_controller(name)).run_kernel, map_kernel_for(get_controller(name))):\n"
        "        keys[k.py_func.__qualname__] = repr(k._cache._index_key(None, k.targetctx.codegen()))\n"
        "print(json.dumps(dict(file=ops.__file__, dir=cache_dir(), path=loc.get_cache_path(),"
        " stamp=loc.get_source_stamp(), closure_keys=keys)))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(root)}
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_second_copy_of_the_same_version_at_another_path_reuses_the_cache(tmp_path):
    """Same sources at two paths with other modification times -> the same cache entries
    (numba's own locator would key them by the absolute path and the mtime)."""
    package = Path(ehfls_tune.__file__).resolve().parent
    copy = tmp_path / "second clone"
    shutil.copytree(package, copy / "ehfls_tune", ignore=shutil.ignore_patterns("__pycache__"))
    later = time.time() + 3600
    for f in (copy / "ehfls_tune").rglob("*.py"):
        os.utime(f, (later, later))
    here, there = _locator_figures(package.parent), _locator_figures(copy)
    assert Path(there["file"]).resolve().is_relative_to(copy)  # really the copy was imported
    assert there["dir"] == here["dir"] and there["path"] == here["path"]
    assert there["stamp"] == here["stamp"]
    # the per-controller closure kernels too: their index key hashes the pickled closure
    # variables, which name the package's absolute folder
    assert len(here["closure_keys"]) == 4
    assert there["closure_keys"] == here["closure_keys"]
    # an edited model source is another cache folder: never stale machine code
    ops_py = copy / "ehfls_tune" / "model" / "ops.py"
    ops_py.write_text(ops_py.read_text() + "\n# edited\n")
    assert _locator_figures(copy)["dir"] != here["dir"]


def test_background_compile_runs_its_target_in_a_child_and_waits_for_it(tmp_path, monkeypatch):
    (tmp_path / "marker_target.py").write_text(
        "import os, time\n\n\ndef main():\n    time.sleep(0.5)\n"
        "    open(os.environ['MARKER'], 'w').write(str(os.getpid()))\n"
    )
    marker = tmp_path / "marker.txt"
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    monkeypatch.setenv("MARKER", str(marker))
    numba_cache.compile_in_background("marker_target:main")
    numba_cache.wait_for_background_compile()
    assert int(marker.read_text()) != os.getpid()  # written by another process, before the wait ended
    numba_cache.wait_for_background_compile()  # nothing pending: returns at once


def test_the_background_compile_warms_exactly_the_signatures_the_certificate_calls():
    """A real evaluation (the quickstart study: certificate with the one-sample delay and
    margins) and the first run's child process compile the same kernel signatures, so the
    machine code the child leaves in the cache is the code the certificate loads (and the
    margins kernel compiled ahead is the one it calls)."""
    from ehfls_tune.stability import batch_minimal, margins
    from ehfls_tune.stability.first_compile import compile_margins_kernel, compile_minimal_part_kernels
    from ehfls_tune.tuning.problem.tuning_problem import TuningProblem
    from ehfls_tune.tuning.spec.study_file import load_study

    kernels = (batch_minimal._newton_kernel, batch_minimal._minimal_kernel, margins._margin_kernel)
    spec, base = load_study(Path(__file__).resolve().parents[2] / "studies" / "quickstart.yaml")
    problem = TuningProblem(spec, base)
    problem.evaluate(problem.space.from_unit(np.full((3, problem.space.d), 0.5)))
    real = [set(k.signatures) for k in kernels]
    assert all(real)
    compile_minimal_part_kernels()  # the child's part
    compile_margins_kernel()  # the main process's part
    assert [set(k.signatures) for k in kernels] == real
