"""In the loop: the generated C law reproduces the simulator sample for sample.

For each controller (PI, scaled ABC, printed ABC, RASMC with sgn and with a boundary
layer), with tuned gains (committed results/, tests/conftest.py) and preset gains, on the
canonical scenarios (ideal and rig sensors, one with a perturbed true plant):

* open loop — the compiled C step is fed the engine's own measurements of a
  ``simulate(..., traces=True)`` run (plant state and controller memory from the traces,
  measured through the engine's noise/ADC model): its command, saturated command and
  memory update must equal the engine's at every sample;
* closed loop — the C step alone drives the plant (``model/plant.py`` RK4 substeps, ZOH,
  the rig's one-sample delay), and the force, command, valve and memory traces must equal
  the simulator's over the whole run, and a run must diverge at the same sample.

Tolerance: 1e-9 relative at every sample (what the issue asks; the build without FMA
contraction in fact agrees bit for bit, which the report prints).  Diverging and
saturating preset cases are compared up to the divergence.
"""

import numpy as np
import pytest
from conftest import STABLE_GAINS

from ehfls_tune.codegen.loop import build_library, compiler, replay_measurements, run_closed_loop
from ehfls_tune.control import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import Scenario, Uncertainty, build_instances
from ehfls_tune.rig.gainfile import load_gain_file
from ehfls_tune.sim import engine
from ehfls_tune.sim.simulate import simulate

pytestmark = pytest.mark.skipif(
    compiler() is None, reason="no C compiler (gcc/cc): generated code cannot be run"
)

RTOL = 1e-9
SCENARIOS = [
    Scenario("multisine", "step", "ideal"),
    Scenario("multisine", "random", "ideal"),
    Scenario("multisine", "step", "rig"),
    Scenario("multisine", "random", "rig"),
    Scenario("sine", "random", "rig", uncertainty=Uncertainty(n_plants=1, seed=4)),
]


def _tuned(path):
    g = load_gain_file(path)
    assert g.nominal == PAPER_PARAMETERS, path
    return g.controller, g.options, g.gains


def _preset(controller):
    spec = get_controller(controller)
    return controller, spec.resolve_options("paper"), spec.resolve("paper")


def _stable(controller, options=None, **changes):
    spec = get_controller(controller)
    return (
        controller,
        spec.resolve_options(None, options),
        spec.resolve(None, {**STABLE_GAINS[controller], **changes}),
    )


CASES = {
    "pi-tuned": _tuned("results/compare_controllers/pi/best.yaml"),
    "pi-stable": _stable("pi"),
    "pi-paper": _preset("pi"),
    "abc-tuned": _tuned("results/compare_controllers/abc/best.yaml"),
    "abc-stable": _stable("abc"),
    # every adaptive and robust term of the scaled design switched on
    "abc-adaptive-robust": _stable("abc", gamma2=1e-20, gamma4=1e-3, gamma5=1e-33, F1=1e2, F2=1e3, F3=1e4),
    "abc-printed-paper": _preset("abc"),
    "abc-printed-stable": _stable("abc", {"scaling": "paper"}),
    "rasmc-tuned": _tuned("results/rasmc_step/best.yaml"),
    "rasmc-robust-tuned": _tuned("results/rasmc_robust/best.yaml"),
    "rasmc-stable": _stable("rasmc"),
    "rasmc-boundary-layer": _stable("rasmc", beta=5e4, phi=2e4, eps3=1e-3),
    "rasmc-paper": _preset("rasmc"),
}


@pytest.fixture(scope="module")
def instances():
    return build_instances(SCENARIOS, PAPER_PARAMETERS)


@pytest.fixture(scope="module")
def libraries(tmp_path_factory):
    cache = {}

    def get(controller, options):
        key = (controller, tuple(sorted(options.items())))
        if key not in cache:
            cache[key] = build_library(controller, options, tmp_path_factory.mktemp(controller))
        return cache[key]

    return get


def rel_diff(a, b):
    """Max over samples of |a − b| / |b| (0 where both are equal, inf where b = 0 ≠ a)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = np.abs(a - b)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(d == 0, 0.0, d / np.abs(b))
    return float(r.max()) if r.size else 0.0


def _memory_trace(tr, n_mem):
    return tr[[engine.T_C0, engine.T_C1, engine.T_C2][:n_mem]].T


@pytest.mark.parametrize("case", list(CASES))
def test_generated_law_reproduces_the_simulator(case, instances, libraries):
    controller, options, gains = CASES[case]
    ctrl = libraries(controller, options)
    res = simulate(controller, gains, instances, options=options, traces=True)
    n_mem = len(ctrl.init(ctrl.model(PAPER_PARAMETERS)))
    worst = {}
    for i, label in enumerate(instances.labels):
        tr = res.traces[0, i]
        N = tr.shape[1]
        div = res.diverged_at_s[0, i]
        n = N if np.isnan(div) else int(round(div / PAPER_PARAMETERS.sample_period_s))
        mem_tr = _memory_trace(tr, n_mem)
        # memory at t_0 = what the C init sets
        if n > 0:
            assert ctrl.init(ctrl.model(PAPER_PARAMETERS)) == tuple(mem_tr[0])
        # --- open loop: the engine's measurements into the C step
        op = replay_measurements(ctrl, gains, PAPER_PARAMETERS, instances, tr, i)
        assert (op.diverged_at or N) == n, label
        diffs = {
            "open u_cmd": rel_diff(op.valve_command[:n], tr[engine.T_UCMD, :n]),
            "open valve": rel_diff(op.valve[:n], tr[engine.T_U, :n]),
            "open memory": rel_diff(op.memory_next[: n - 1], mem_tr[1:n]),
        }
        # --- closed loop: the C step drives the plant
        cl = run_closed_loop(ctrl, gains, PAPER_PARAMETERS, instances, i)
        assert (cl.diverged_at or N) == n, (label, cl.diverged_at, n)
        diffs |= {
            "closed force": rel_diff(cl.force[:n], tr[engine.T_FORCE, :n]),
            "closed u_cmd": rel_diff(cl.valve_command[:n], tr[engine.T_UCMD, :n]),
            "closed valve": rel_diff(cl.valve[:n], tr[engine.T_U, :n]),
            "closed memory": rel_diff(cl.memory[:n], mem_tr[:n]),
        }
        for key, d in diffs.items():
            assert d <= RTOL, (case, label, key, d)
            worst[key] = max(worst.get(key, 0.0), d)
    print(
        f"\n{case}: max relative differences {worst}; diverged at "
        f"{[None if np.isnan(t) else float(t) for t in res.diverged_at_s[0]]}"
    )


def test_cases_cover_saturation_divergence_and_every_memory(instances):
    """The case list is not all benign: some preset runs diverge, some saturate, and the
    adaptive memories actually move (so their updates are compared, not constants)."""
    diverged, saturated, moving = set(), set(), set()
    for case, (controller, options, gains) in CASES.items():
        res = simulate(controller, gains, instances, options=options, traces=True)
        if res.diverged.any():
            diverged.add(case)
        if (res.saturation_fraction > 0.05).any():
            saturated.add(case)
        tr = res.traces[0, 0]
        n = np.isfinite(tr[engine.T_C0]).sum()
        if n > 1 and np.ptp(tr[[engine.T_C0, engine.T_C1, engine.T_C2], :n], axis=1).max() > 0:
            moving.add(controller)
    assert {"abc-printed-paper"} <= diverged
    assert {"pi-paper", "rasmc-paper"} & saturated
    assert moving == {"pi", "abc", "rasmc"}
