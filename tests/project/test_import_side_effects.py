"""Importing ehfls_tune (every submodule) changes no process-wide state.

A fresh interpreter imports the third-party dependencies first (what they do at import
is theirs), snapshots the global settings a library must not touch, imports every
module of the package and compares.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import json, logging, os, pkgutil, signal, sys, warnings, importlib

import casadi, click, cvxpy, matplotlib, numba, numpy, optuna, pandas, pydantic, scipy, sqlalchemy, tqdm, yaml


def loggers():
    out = {"<root>": (logging.root.level, [repr(h) for h in logging.root.handlers])}
    for name, lg in logging.Logger.manager.loggerDict.items():
        if isinstance(lg, logging.Logger):
            handlers = [repr(h) for h in lg.handlers if not isinstance(h, logging.NullHandler)]
            if handlers or lg.level != logging.NOTSET or not lg.propagate:
                out[name] = (lg.level, handlers, lg.propagate)
    return out


def snapshot():
    return {
        "matplotlib backend": str(dict.__getitem__(matplotlib.rcParams, "backend")),
        "matplotlib rcParams": {k: repr(v) for k, v in dict.items(matplotlib.rcParams)},
        "optuna verbosity": optuna.logging.get_verbosity(),
        "warnings.filters": [repr(f) for f in warnings.filters],
        "numba.config.CACHE_DIR": repr(numba.config.CACHE_DIR),
        "logging": loggers(),
        "os.environ": dict(os.environ),
        "sys.path": list(sys.path),
        "numpy errstate": numpy.geterr(),
        "signal handlers": {s.name: repr(signal.getsignal(s)) for s in (signal.SIGINT, signal.SIGTERM)},
    }


before = snapshot()
import ehfls_tune
names = [m.name for m in pkgutil.walk_packages(ehfls_tune.__path__, "ehfls_tune.")]
for name in names:
    importlib.import_module(name)
after = snapshot()
changed = {k: {"before": before[k], "after": after[k]} for k in before if before[k] != after[k]}
print(json.dumps({"modules": names, "changed": changed}, default=str))
"""


def test_importing_every_module_changes_no_global_state():
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the backend as a user has it
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert {
        "ehfls_tune.api",
        "ehfls_tune.cli",
        "ehfls_tune.tuning.search.study",
        "ehfls_tune.report.figures",
        "ehfls_tune.model.ops",
    } <= set(out["modules"])
    assert out["changed"] == {}, json.dumps(out["changed"], indent=1)[:4000]
