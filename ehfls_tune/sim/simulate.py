"""Public batched simulator: ``simulate(controller, gains, scenarios)``.

One call evaluates every candidate gain set on every scenario instance (scenario ×
sampled plant) in one compiled computation; diverged runs are flagged, never raised.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..control import CONTROLLERS, ControllerSpec, GainError, get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import Instances, Scenario, ScenarioError, build_instances, check_delay_samples
from . import engine

__all__ = [
    "METRIC_NAMES",
    "MAX_N_SUB",
    "CONTROLLER_TRACE_COLUMNS",
    "memory_columns",
    "SimulationResult",
    "trace_table",
    "simulate_to_csv",
    "with_timing",
    "simulate",
]

METRIC_NAMES = ("rmse_N", "peak_error_N", "chattering_energy_V2", "saturation_fraction")
#: most RK4 substeps per sample :func:`simulate` takes (as study files and gain files)
MAX_N_SUB = 1000


class _TraceColumns(Mapping[str, Mapping[str, str]]):
    """Controller name → {engine slot: column} of every registered controller."""

    def __getitem__(self, name: str) -> dict[str, str]:
        return get_controller(name).trace_columns()

    def __iter__(self) -> Iterator[str]:
        return iter(CONTROLLERS)

    def __len__(self) -> int:
        return len(CONTROLLERS)


#: the controller-specific trace columns, named by what they hold (docs/model.md, "Time traces"):
#: engine slot → column.  aux is a value of the law at t_k; memory0..2 the memory the law used at t_k.
CONTROLLER_TRACE_COLUMNS: Mapping[str, Mapping[str, str]] = _TraceColumns()


def memory_columns(controller: str) -> list[str]:
    """Trace columns of the controller memory (the sampled-data state), in engine order."""
    cols = CONTROLLER_TRACE_COLUMNS[controller]
    return [cols[k] for k in ("memory0", "memory1", "memory2") if k in cols]


@dataclass
class SimulationResult:
    """Metrics of n_candidates × n_instances runs (arrays shaped (n_cand, n_inst)).

    A diverged run keeps the metrics accumulated up to its divergence (finite) and is
    flagged in ``diverged``; ``diverged_at_s`` is its divergence time (NaN if none).
    """

    controller: str
    instances: Instances
    rmse_N: np.ndarray
    peak_error_N: np.ndarray
    chattering_energy_V2: np.ndarray
    saturation_fraction: np.ndarray
    diverged: np.ndarray
    diverged_at_s: np.ndarray
    traces: np.ndarray | None = None  # (n_cand, n_inst, N_TRACE, N)
    sample_period_s: float = 1e-3

    @property
    def n_candidates(self) -> int:
        return self.rmse_N.shape[0]

    def metric(self, name: str) -> np.ndarray:
        return getattr(self, name)

    def run_summary(self, candidate: int = 0, instance: int = 0) -> dict[str, object]:
        """Metrics of one run as plain Python values (the CLI's JSON object)."""
        out: dict[str, object] = {m: float(self.metric(m)[candidate, instance]) for m in METRIC_NAMES}
        out["diverged"] = bool(self.diverged[candidate, instance])
        t = self.diverged_at_s[candidate, instance]
        out["diverged_at_s"] = None if np.isnan(t) else float(t)
        return out

    def to_frame(self) -> pd.DataFrame:
        """Long table: one row per (candidate, instance)."""
        n_c, n_i = self.rmse_N.shape
        df = pd.DataFrame(
            {
                "candidate": np.repeat(np.arange(n_c), n_i),
                "instance": np.tile(np.arange(n_i), n_c),
                "scenario": np.tile(np.asarray(self.instances.labels, dtype=object), n_c),
            }
        )
        for m in METRIC_NAMES + ("diverged", "diverged_at_s"):
            df[m] = self.metric(m).ravel()
        return df

    def trace_frame(self, candidate: int = 0, instance: int = 0) -> pd.DataFrame:
        """Time traces of one run at the sample instants.

        Columns: t_s, force_N, reference_N, error_N, valve_V (applied), valve_command_V, the
        plant state the law saw (velocity_m_s, pressure_Pa, xd_m, vd_m_s), then the
        controller's own columns (:data:`CONTROLLER_TRACE_COLUMNS`): PI error_sum_N (Σe
        including e_k) and error_sum_before_N; ABC z3 (N/s², or Pa with ``scaling: paper``),
        theta2_hat_1_s, theta4_hat_N_m3, theta5_hat_1_s; RASMC sigma_N_s2, upsilon1_hat_N_s,
        upsilon2_hat_m_s2, upsilon3_hat_Pa_s.
        """
        n = self.traces.shape[-1] if self.traces is not None else 0
        return self._trace_chunk(candidate, instance, 0, n)

    def trace_csv_size(self, candidate: int = 0, instance: int = 0, table=None) -> int:
        """Estimated size [bytes] of :meth:`write_trace_csv` (formats 20 × 100 rows spread
        over the run)."""
        n = self.traces.shape[-1] if self.traces is not None else 0

        def chunk(k0, k1):
            frame = self._trace_chunk(candidate, instance, k0, k1)
            return frame if table is None else table(frame, self.instances, instance, k0)

        header = len(",".join(chunk(0, 0).columns)) + 1
        starts = sorted({int(k) for k in np.linspace(0, max(n - 100, 0), 20)})
        rows = [chunk(k, min(k + 100, n)) for k in starts]
        n_probe = sum(len(r) for r in rows)
        body = sum(len(r.to_csv(index=False, header=False).encode()) for r in rows)
        return int(header + body / max(n_probe, 1) * n)

    def write_trace_csv(
        self,
        path,
        candidate: int = 0,
        instance: int = 0,
        chunk_rows: int = 65_536,
        table=None,
        preamble: str = "",
    ) -> None:
        """Write :meth:`trace_frame` as CSV chunk by chunk (memory bounded by the chunk,
        not by the run length), atomically: an unwritable path is a one-line OutputError
        and a failed write leaves any previous file intact.  ``preamble``: text written
        first (e.g. the ``# ehfls_tune simulated trace`` comment line)."""
        from ..safe_io import atomic_write_with

        n = self.traces.shape[-1] if self.traces is not None else 0

        def write(tmp):
            with open(tmp, "w", newline="") as fh:
                fh.write(preamble)
                for k0 in range(0, max(n, 1), chunk_rows):
                    chunk = self._trace_chunk(candidate, instance, k0, min(k0 + chunk_rows, n))
                    if table is not None:  # e.g. the rig-log columns (calibration/log.py)
                        chunk = table(chunk, self.instances, instance, k0)
                    chunk.to_csv(fh, index=False, header=k0 == 0)

        atomic_write_with(path, write, "trace")

    def _trace_chunk(self, candidate: int, instance: int, k0: int, k1: int) -> pd.DataFrame:
        if self.traces is None:
            raise ValueError("simulate(..., traces=True) is needed for time traces")
        return trace_table(
            self.traces[candidate, instance, :, k0:k1], k0, self.sample_period_s, self.controller
        )


def trace_table(tr: np.ndarray, k0: int, sample_period_s: float, controller: str) -> pd.DataFrame:
    """The trace columns (see :meth:`SimulationResult.trace_frame`) of one run's trace
    array ``tr`` (N_TRACE, n) holding the samples k0 … k0 + n − 1 of ``controller``."""
    slots = {"aux": engine.T_AUX, "memory0": engine.T_C0, "memory1": engine.T_C1, "memory2": engine.T_C2}
    own = {col: tr[slots[slot]] for slot, col in CONTROLLER_TRACE_COLUMNS[controller].items()}
    return pd.DataFrame(
        {
            "t_s": np.arange(k0, k0 + tr.shape[1]) * sample_period_s,
            "force_N": tr[engine.T_FORCE],
            "reference_N": tr[engine.T_REF],
            "error_N": tr[engine.T_REF] - tr[engine.T_FORCE],
            "valve_V": tr[engine.T_U],
            "valve_command_V": tr[engine.T_UCMD],
            "velocity_m_s": tr[engine.T_VEL],
            "pressure_Pa": tr[engine.T_PRES],
            "xd_m": tr[engine.T_XD],
            "vd_m_s": tr[engine.T_VD],
            **own,
        }
    )


def simulate_to_csv(
    path,
    controller,
    gains,
    scenario: Scenario | Instances,
    *,
    on_size: Callable[[int], None] | None = None,
    chunk_samples: int = 65_536,
    table: Callable[[pd.DataFrame, Instances, int, int], pd.DataFrame] | None = None,
    preamble: str = "",
    **kwargs,
) -> SimulationResult:
    """Simulate one run and stream its traces to the CSV ``path`` (columns of
    :meth:`SimulationResult.trace_frame`, or ``table(frame, instances, 0, k0)`` of each chunk)
    in time chunks: memory bounded by the chunk, not the run length.  ``on_size(bytes)``
    gets the estimated file size (from the first chunk) before anything is written.
    Atomic: a failed write is a one-line OutputError and leaves any previous file intact.
    ``preamble``: text written first (e.g. the ``# ehfls_tune simulated trace`` comment line)."""
    from ..safe_io import atomic_write_with

    out: dict = {}
    nominal = kwargs.get("nominal", PAPER_PARAMETERS)
    name = controller if isinstance(controller, str) else controller.name
    inst = scenario if isinstance(scenario, Instances) else build_instances([scenario], nominal)

    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            fh.write(preamble)

            def sink(k0, tr):
                frame = trace_table(tr[0, 0], k0, nominal.sample_period_s, name)
                if table is not None:
                    frame = table(frame, inst, 0, k0)
                text = frame.to_csv(index=False, header=k0 == 0)
                if k0 == 0 and on_size is not None:
                    on_size(int(len(text.encode()) * inst.n_samples / max(tr.shape[-1], 1)))
                fh.write(text)

            out["result"] = simulate(
                controller, gains, inst, trace_sink=sink, chunk_samples=chunk_samples, **kwargs
            )

    atomic_write_with(path, write, "trace")
    return out["result"]


def _gain_sets(spec: ControllerSpec, gains) -> list[dict[str, float]] | np.ndarray:
    """``gains`` of :func:`simulate` as resolved gain dicts or a 2-D float array; anything
    else (empty, 3-D, text, a list of neither) → one-line :class:`GainError`."""
    expected = (
        f"expected a gain dict, a non-empty list of them, or an (n_candidates, n_gains) array "
        f"of numbers ({', '.join(spec.gain_names)}, in this order)"
    )
    if isinstance(gains, Mapping):
        gains = [gains]
    if isinstance(gains, (str, bytes)) or not isinstance(gains, (Sequence, np.ndarray)):
        raise GainError(f"gains: {type(gains).__name__}; {expected}")
    if not isinstance(gains, np.ndarray):
        if len(gains) == 0:
            raise GainError(f"gains: an empty list; {expected}")
        if all(isinstance(g, Mapping) for g in gains):
            return [spec.resolve(None, g) for g in gains]
        if any(isinstance(g, Mapping) for g in gains):
            raise GainError(f"gains: a list mixing gain dicts and other values; {expected}")
        try:
            gains = np.asarray(gains, dtype=float)
        except (TypeError, ValueError):
            raise GainError(f"gains: a list that is not a table of numbers; {expected}") from None
    if gains.dtype == object or not (
        np.issubdtype(gains.dtype, np.floating)
        or np.issubdtype(gains.dtype, np.integer)
        or np.issubdtype(gains.dtype, np.bool_)
    ):
        raise GainError(f"gains: array of dtype {gains.dtype}; {expected}")
    if gains.ndim == 1:
        gains = gains[None, :]
    if gains.ndim != 2 or gains.shape[0] == 0:
        raise GainError(f"gains: array of shape {gains.shape}; {expected}")
    return gains.astype(float)


def _check_setup(nominal, n_sub, chunk_samples, scenarios) -> None:
    """The non-gain arguments of :func:`simulate` (one-line :class:`ScenarioError`)."""
    if not isinstance(nominal, PlantParameters):
        raise ScenarioError(
            f"nominal: {nominal!r:.60}; expected a PlantParameters (e.g. model.parameters.PAPER_PARAMETERS "
            "or load_plant_file(path).parameters)"
        )
    for name, value, hi in (("n_sub", n_sub, MAX_N_SUB), ("chunk_samples", chunk_samples, 2**40)):
        integral = isinstance(value, (int, np.integer)) or (
            isinstance(value, (float, np.floating)) and float(value).is_integer()
        )
        if isinstance(value, bool) or not integral or not 1 <= value <= hi:
            raise ScenarioError(f"{name}={value!r:.60}; allowed: integers 1..{hi}")
    if isinstance(scenarios, (Scenario, Instances)):
        return
    if isinstance(scenarios, (str, bytes)) or not isinstance(scenarios, Sequence):
        raise ScenarioError(
            f"scenarios: {type(scenarios).__name__}; expected a Scenario, a non-empty list of them, or Instances"
        )
    bad = next((s for s in scenarios if not isinstance(s, Scenario)), None)
    if bad is not None or not scenarios:
        what = "an empty list" if not scenarios else f"a list holding a {type(bad).__name__}"
        raise ScenarioError(f"scenarios: {what}; expected a Scenario, a non-empty list of them, or Instances")


def with_timing(
    inst: Instances, delay_samples: int | None = None, extra_gain: float | None = None
) -> Instances:
    """``inst`` with every instance's computation delay set to ``delay_samples`` (0..4) and its
    extra loop gain to ``extra_gain`` (finite, > 0); None keeps what ``inst`` holds.  Bad values
    → one-line :class:`ScenarioError`."""
    if delay_samples is None and extra_gain is None:
        return inst
    n = len(inst.labels)
    delay, gain = inst.delay, inst.loop_gain
    if delay_samples is not None:
        delay = np.full(n, check_delay_samples(delay_samples), dtype=np.int64)
    if extra_gain is not None:
        ok = isinstance(extra_gain, (int, float, np.integer, np.floating)) and not isinstance(
            extra_gain, bool
        )
        if not ok or not (math.isfinite(extra_gain) and 1e-6 <= extra_gain <= 1e6):
            raise ScenarioError(
                f"extra_gain={extra_gain!r:.60}; allowed: finite factors 1e-6..1e6 (1 = none)"
            )
        gain = np.full(n, float(extra_gain))
    return replace(inst, delay=delay, loop_gain=gain)


def simulate(
    controller: str | ControllerSpec,
    gains: Mapping[str, float] | Sequence[Mapping[str, float]] | np.ndarray,
    scenarios: Scenario | Sequence[Scenario] | Instances = Scenario(),
    *,
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    n_sub: int = 10,
    traces: bool = False,
    trace_sink: Callable[[int, np.ndarray], None] | None = None,
    chunk_samples: int = 65_536,
    delay_samples: int | None = None,
    extra_gain: float | None = None,
) -> SimulationResult:
    """Simulate candidates × scenario instances in one batched call.

    Parameters
    ----------
    controller : name (``pi``, ``abc``, ``rasmc``) or spec.
    gains : one gain dict, a list of them, or an (n_cand, n_gains) array in the
        controller's gain order.
    scenarios : one scenario, a list (same duration), or prebuilt :class:`Instances`.
    options : controller options (e.g. ``{"scaling": "paper"}`` for ABC).
    nominal : the controller's nominal plant (and the plant when a scenario has no
        uncertainty).
    n_sub : RK4 substeps per 1 ms sample.
    traces : also return time traces (memory n_runs × N_TRACE × N doubles).
    trace_sink : stream the traces instead: the runs are simulated in time chunks of
        ``chunk_samples`` and ``trace_sink(k0, chunk)`` receives each chunk, an array
        (n_cand, n_inst, N_TRACE, k1 − k0) of the samples k0 ≤ k < k1 (memory bounded by
        the chunk); the result then holds no traces.  Metrics are identical either way.
    delay_samples : loop timing of every instance, 0..4 samples of computation delay
        (None: each scenario's own, ``Scenario.delay_samples``).
    extra_gain : extra loop gain at the valve command, a factor > 0 on u_cmd before the
        clip (None: each instance's ``Instances.loop_gain``, 1 unless set) — e.g. the gain
        margin the linear analysis predicts, to see the simulated loop at its limit.
    """
    spec = controller if isinstance(controller, ControllerSpec) else get_controller(controller)
    if options is not None and not isinstance(options, Mapping):
        raise GainError(f"options: {type(options).__name__}; expected a mapping of option names to values")
    gains = _gain_sets(spec, gains)
    _check_setup(nominal, n_sub, chunk_samples, scenarios)
    gmat = np.ascontiguousarray(spec.matrix(gains, options), dtype=float)
    if not np.all(np.isfinite(gmat)) or np.any(gmat < 0):
        bad = np.argwhere(~np.isfinite(gmat) | (gmat < 0))[0]
        raise GainError(
            f"gain {spec.gain_names[bad[1]] if bad[1] < len(spec.gains) else 'option'} "
            f"of candidate {bad[0]} is {float(gmat[tuple(bad)])!r}; allowed: finite values >= 0"
        )
    if gmat.shape[1] > engine.N_GAINS_MAX:
        raise GainError(
            f"controller {spec.name}: engine gain vector has {gmat.shape[1]} entries; "
            f"the engine holds at most {engine.N_GAINS_MAX}"
        )
    if isinstance(scenarios, Scenario):
        scenarios = [scenarios]
    inst = scenarios if isinstance(scenarios, Instances) else build_instances(list(scenarios), nominal)
    inst = with_timing(inst, delay_samples, extra_gain)
    n_c, n_i, n_t = gmat.shape[0], len(inst.labels), inst.n_samples
    run_cand = np.repeat(np.arange(n_c), n_i).astype(np.int64)
    run_inst = np.tile(np.arange(n_i), n_c).astype(np.int64)
    thresh = 10.0 * np.abs(inst.reference[:, 0, :]).max(axis=1)
    metrics = np.zeros((n_c * n_i, engine.N_METRICS))
    state = np.zeros(((n_c * n_i + engine.LANES - 1) // engine.LANES, engine.N_WORK * engine.LANES))
    chunk = max(int(chunk_samples), 1) if trace_sink is not None else max(n_t, 1)
    kernel = engine.kernel_for(spec)
    for k0 in range(0, max(n_t, 1), chunk):
        k1 = min(k0 + chunk, n_t)
        want = bool(traces) or trace_sink is not None
        trace = np.zeros((n_c * n_i if want else 0, engine.N_TRACE, k1 - k0))
        kernel(
            gmat,
            run_cand,
            run_inst,
            nominal.vector(),
            inst.true_params,
            inst.reference,
            inst.disturbance,
            inst.noise,
            inst.quant_step,
            inst.delay,
            inst.loop_gain,
            thresh,
            int(n_sub),
            want,
            metrics,
            trace,
            state,
            k0,
            k1,
        )
        if trace_sink is not None:
            trace_sink(k0, trace.reshape(n_c, n_i, engine.N_TRACE, k1 - k0))
            del trace  # the chunk is freed before the next one is allocated
    traces = traces and trace_sink is None
    m = metrics.reshape(n_c, n_i, engine.N_METRICS)
    ts = nominal.sample_period_s
    divk = m[..., engine.M_DIVERGED_K]
    return SimulationResult(
        controller=spec.name,
        instances=inst,
        rmse_N=np.sqrt(m[..., engine.M_SSE] / n_t),
        peak_error_N=m[..., engine.M_PEAK].copy(),
        chattering_energy_V2=m[..., engine.M_CHATTER].copy(),
        saturation_fraction=m[..., engine.M_SAT] / n_t,
        diverged=m[..., engine.M_DIVERGED] > 0.5,
        diverged_at_s=np.where(divk >= 0, divk * ts, np.nan),
        traces=trace.reshape(n_c, n_i, engine.N_TRACE, n_t) if traces else None,
        sample_period_s=ts,
    )
