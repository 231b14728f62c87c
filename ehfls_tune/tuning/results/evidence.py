"""A results folder's evidence is re-derived, never trusted.

Every command that reads a results folder (``export``, ``report``, ``show``, the API)
checks, before it uses a number of ``trials.csv``:

* **inputs**: the study's plant file and recorded signal files are still there and still
  hold what the study was scored on (sha256, as ``run`` checks them; the folder's
  ``problem_hash`` covers both);
* **the folder's own files agree**: ``summary.md``'s trial counts, ``best.yaml``'s trial and
  objective values, ``pareto.csv``'s front and — when the folder holds its storage
  (``study.db``) — every stored trial's gains, objectives and constraints are those of
  ``trials.csv`` (a truncated, reordered or edited table is refused, not summarised);
* **the chosen trial** (the exported one, the report's best): with the storage at hand its
  values were compared above; without it (committed results ship without ``study.db``) it
  is re-simulated on the study's scenarios and its objectives, constraints and
  per-scenario metrics must reproduce within :data:`REPRODUCE_RTOL`.

A failure is one :class:`EvidenceError` line naming the file, the trial and the column.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from ...errors import CertificateFailure

__all__ = [
    "REPRODUCE_RTOL",
    "EvidenceError",
    "check_inputs",
    "check_summary",
    "check_best_yaml",
    "check_pareto",
    "check_storage_sound",
    "check_storage",
    "check_folder",
    "has_storage",
    "compare_evaluation",
    "verify_trial",
    "check_before_seeding",
]

#: relative tolerance for "the recorded values still reproduce" (also ``check``'s)
REPRODUCE_RTOL = 1e-6
_ABS_TOL = 1e-12
#: how exactly a file of the folder must repeat a trials.csv value (both written from one table)
_COPY_RTOL = 1e-12

_NOT_TRUSTED = "the folder's evidence is not trusted — restore the files or re-run the study"


class EvidenceError(CertificateFailure):
    """A results folder whose files disagree with each other or with the study's inputs (one line)."""


def _close(a, b, rtol: float) -> bool:
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return False
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return math.isclose(a, b, rel_tol=rtol, abs_tol=_ABS_TOL)


# ------------------------------------------------------------------ the study's inputs


def check_inputs(d: Path, meta: dict, spec, base: Path) -> None:
    """The plant file and signal files of the study still hold what it was scored on."""
    from ..spec.checks import changed_files, file_digests

    meta_p = d / "study.json"
    if spec.plant is not None:
        from ...calibration.plantfile import PlantFileError, load_plant_file

        p = Path(base) / spec.plant
        if not p.is_file():
            raise EvidenceError(
                f"{meta_p}: plant file {str(p)!r} of the study is missing (moved or deleted since the "
                "study ran); put it back at that path — the study's trials were scored on it"
            )
        try:
            sha = load_plant_file(p).sha256
        except PlantFileError as exc:
            raise EvidenceError(f"{meta_p}: plant file of the study no longer loads: {exc}") from None
        recorded = meta.get("plant_sha256")
        if isinstance(recorded, str) and recorded != sha:
            raise EvidenceError(
                f"{meta_p}: plant file {str(p)!r} changed since the study ran (sha256 {sha[:16]}…, "
                f"recorded {recorded[:16]}…); {_NOT_TRUSTED}"
            )
    now = file_digests(spec, base)
    for key, digest in now.items():
        if digest == "missing":
            i, field = key.split(".", 1)
            v = getattr(spec.scenarios[int(i)], field)
            raise EvidenceError(
                f"{meta_p}: scenarios.{i}.{field} {str(Path(base) / v)!r} is missing (moved or deleted "
                "since the study ran); put it back at that path"
            )
    recorded_files = meta.get("file_sha256")
    if isinstance(recorded_files, dict):
        changed = changed_files(spec, recorded_files, now)
        if changed:
            raise EvidenceError(f"{meta_p}: {changed} changed since the study ran; {_NOT_TRUSTED}")
    recorded_hash = meta.get("problem_hash")
    if isinstance(recorded_hash, str):
        try:
            h = spec.problem_hash(base)
        except ValueError as exc:
            raise EvidenceError(f"{meta_p}: {exc}") from None
        if h != recorded_hash:
            signals_same = not now or isinstance(recorded_files, dict)  # compared just above
            if spec.plant is not None and signals_same:
                what = f"the plant file {str(Path(base) / spec.plant)!r}"
            elif spec.plant is not None:
                what = "the plant file or a signal file"
            else:
                what = "a signal file or the study definition"
            raise EvidenceError(
                f"{meta_p}: problem hash now {h}, recorded {recorded_hash}: {what} changed since the "
                f"study ran; {_NOT_TRUSTED}"
            )


# ------------------------------------------------------------------ the folder's own files

_SUMMARY_COUNTS = re.compile(r"^\* trials: (\d+) \((\d+) complete, (\d+) feasible\)", re.M)


def check_summary(d: Path, df) -> None:
    """summary.md's trial counts are trials.csv's."""
    p = d / "summary.md"
    if not p.is_file():
        return
    from ...safe_io import InputError, read_text_file

    try:
        m = _SUMMARY_COUNTS.search(read_text_file(p, "summary.md", max_bytes=16 * 1024 * 1024))
    except InputError:
        return
    if m is None:
        return
    n, n_complete, n_feasible = (int(x) for x in m.groups())
    got = (len(df), int((df.state == "COMPLETE").sum()), int(df.feasible.sum()))
    if got != (n, n_complete, n_feasible):
        raise EvidenceError(
            f"{d / 'trials.csv'}: holds {got[0]} trials ({got[1]} complete, {got[2]} feasible); "
            f"{p.name} records {n} ({n_complete} complete, {n_feasible} feasible) — truncated or "
            f"edited; {_NOT_TRUSTED}"
        )


def _row(d: Path, df, number: int, where: str):
    rows = df[df.number == number]
    if rows.empty:
        raise EvidenceError(
            f"{d / 'trials.csv'}: has no trial {number}, which {where} holds — truncated or edited; {_NOT_TRUSTED}"
        )
    if len(rows) > 1:
        raise EvidenceError(f"{d / 'trials.csv'}: trial {number} listed {len(rows)} times; {_NOT_TRUSTED}")
    return rows.iloc[0]


def _same(d: Path, row, col: str, recorded, where: str, rtol: float = _COPY_RTOL) -> None:
    if col not in row.index:
        raise EvidenceError(f"{d / 'trials.csv'}: no column {col} (in {where}); {_NOT_TRUSTED}")
    if not _close(row[col], recorded, rtol):
        raise EvidenceError(
            f"{d / 'trials.csv'}: trial {int(row['number'])} column {col} = {float(row[col])!r}, but "
            f"{where} holds {recorded!r}; {_NOT_TRUSTED}"
        )


def check_best_yaml(d: Path, spec, df) -> None:
    """best.yaml's trial is trials.csv's best (or knee), with the same values."""
    p = d / "best.yaml"
    if not p.is_file():
        return
    from ...safe_io import InputError, load_yaml_file
    from .trials import best_trial_number

    try:
        doc = load_yaml_file(p, "best.yaml")
    except InputError as exc:
        raise EvidenceError(str(exc)) from None
    prov = doc.get("provenance") if isinstance(doc, dict) else None
    if not isinstance(prov, dict) or not isinstance(prov.get("trial"), int):
        raise EvidenceError(
            f"{p}: no provenance.trial — not a best.yaml written by the study; {_NOT_TRUSTED}"
        )
    trial = prov["trial"]
    row = _row(d, df, trial, p.name)
    gains = doc.get("gains")
    if isinstance(gains, dict):  # normalised forms (eps1_n …) are not in best.yaml: skipped
        for col in spec.tune:
            q = gains.get(col)
            if isinstance(q, dict) and "value" in q:
                _same(d, row, col, q["value"], f"{p.name} gains")
    for block in ("objectives", "per_scenario"):
        values = prov.get(block)
        if isinstance(values, dict):
            for col, v in values.items():
                _same(d, row, col, v, f"{p.name} provenance.{block}")
    best = best_trial_number(df, [o.label for o in spec.objectives])
    if best != trial:
        raise EvidenceError(
            f"{d / 'trials.csv'}: its best trial is {best}, but {p.name} holds trial {trial} — "
            f"trials.csv was edited or truncated; {_NOT_TRUSTED}"
        )


def check_pareto(d: Path, spec, df) -> None:
    """pareto.csv is the feasible front of trials.csv, with the same values."""
    p = d / "pareto.csv"
    names = [o.label for o in spec.objectives]
    if not p.is_file() or len(names) < 2:
        return
    from ..store.trials_csv import read_trials_csv
    from .trials import pareto_mask

    try:
        front = read_trials_csv(p)
    except Exception as exc:  # noqa: BLE001 — InputError/ValueError: one line
        raise EvidenceError(str(exc).replace("trials.csv", "pareto.csv")) from None
    for _, rec in front.iterrows():
        row = _row(d, df, int(rec["number"]), p.name)
        for col in names:
            if col in rec.index:
                _same(d, row, col, float(rec[col]), p.name)
    feas = df[df.feasible]
    now = set(feas.number[pareto_mask(feas[names].to_numpy(float))]) if len(feas) else set()
    if now != set(front.number):
        extra = sorted(now - set(front.number))[:3] or sorted(set(front.number) - now)[:3]
        raise EvidenceError(
            f"{d / 'trials.csv'}: its feasible Pareto front ({len(now)} trials) is not {p.name}'s "
            f"({len(front)}; differs at trial {', '.join(map(str, extra))}); {_NOT_TRUSTED}"
        )


def _connect_ro(db: Path):
    """``db`` opened read-only (immutable unless a killed run left a write-ahead log)."""
    import sqlite3

    wal = db.with_name(db.name + "-wal")
    pending = wal.is_file() and wal.stat().st_size > 0  # a killed run's log: read it too
    uri = f"file:{db.resolve().as_posix()}?mode=ro" + ("" if pending else "&immutable=1")
    return sqlite3.connect(uri, uri=True)


def _stored_counts(db: Path, study_name: str):
    """:class:`.integrity.TrialCounts` of ``study_name`` in ``db`` (None: no such study)."""
    from ..store.integrity import trial_counts

    con = _connect_ro(db)
    try:

        def fetch(sql, params):
            return con.execute(sql, params).fetchall()

        row = fetch("SELECT study_id FROM studies WHERE study_name = :n", {"n": study_name})
        return trial_counts(fetch, int(row[0][0])) if row else None
    finally:
        con.close()


def _stored(db: Path, study_name: str) -> dict[int, tuple] | None:
    """number → (state, params, values, constraints, per-scenario metrics) of ``study_name`` in an Optuna SQLite
    file, read through SQLite's read-only immutable mode: nothing is created or changed
    (no -wal/-shm, no schema check), unlike opening it as an Optuna storage.  None: the
    file holds no such study."""
    con = _connect_ro(db)
    try:
        row = con.execute("SELECT study_id FROM studies WHERE study_name = ?", (study_name,)).fetchone()
        if row is None:
            return None
        sid = row[0]
        trials = {
            tid: [num, state, {}, {}, None, {}]
            for tid, num, state in con.execute(
                "SELECT trial_id, number, state FROM trials WHERE study_id = ?", (sid,)
            )
        }
        for tid, name, value in con.execute(
            "SELECT p.trial_id, p.param_name, p.param_value FROM trial_params p "
            "JOIN trials t ON t.trial_id = p.trial_id WHERE t.study_id = ?",
            (sid,),
        ):
            trials[tid][2][name] = value
        inf = {"INF_POS": math.inf, "INF_NEG": -math.inf}
        for tid, obj, value, kind in con.execute(
            "SELECT v.trial_id, v.objective, v.value, v.value_type FROM trial_values v "
            "JOIN trials t ON t.trial_id = v.trial_id WHERE t.study_id = ?",
            (sid,),
        ):
            trials[tid][3][obj] = inf.get(kind, value)
        for tid, value in con.execute(
            "SELECT a.trial_id, a.value_json FROM trial_system_attributes a "
            "JOIN trials t ON t.trial_id = a.trial_id WHERE t.study_id = ? AND a.key = 'constraints'",
            (sid,),
        ):
            trials[tid][4] = json.loads(value)
        for tid, value in con.execute(
            "SELECT a.trial_id, a.value_json FROM trial_user_attributes a "
            "JOIN trials t ON t.trial_id = a.trial_id WHERE t.study_id = ? AND a.key = 'ehfls'",
            (sid,),
        ):
            rec = json.loads(value)
            per = rec.get("per_scenario") if isinstance(rec, dict) else None
            trials[tid][5] = per if isinstance(per, dict) else {}
            if trials[tid][4] is None and isinstance(rec, dict) and isinstance(rec.get("constraints"), list):
                trials[tid][4] = rec["constraints"]  # studies before 0.2 kept them in the record
    finally:
        con.close()
    out = {}
    for num, state, params, values, cons, per in trials.values():
        vals = [values[k] for k in sorted(values)] if values else None
        out[int(num)] = (state, params, vals, cons, per)
    return out


def check_storage_sound(d: Path, meta: dict, spec) -> None:
    """The folder's own storage holds no duplicate trial numbers and no more trials than the
    recorded budget (:mod:`.integrity`; counted with SQL: Optuna's reader, and so trials.csv,
    fold rows that share a number)."""
    import sqlite3

    from ..store.integrity import corruption

    db = d / "study.db"
    if not db.is_file():
        return
    name = str(meta.get("study_name") or d.name)
    try:
        counts = _stored_counts(db, name)
    except (sqlite3.Error, ValueError, OSError) as exc:  # a damaged database: one line
        raise EvidenceError(f"{db}: cannot read the study storage ({exc})") from None
    what = corruption(counts, None, check_budget=spec.optimizer.type != "scipy-de") if counts else None
    if what:
        raise EvidenceError(
            f"{db}: study {name!r} {what}; its trials are not evidence — rerun the study with "
            "--overwrite to start it again"
        )


def check_storage(d: Path, meta: dict, spec, df) -> bool:
    """trials.csv against the folder's own storage (``study.db``): the same trial numbers,
    and every trial's gains, objectives, constraints and per-scenario metrics; False when
    there is none."""
    import sqlite3

    db = d / "study.db"
    if not db.is_file():
        return False
    name = str(meta.get("study_name") or d.name)
    try:
        trials = _stored(db, name)
    except (sqlite3.Error, ValueError, OSError) as exc:  # a damaged database: one line
        raise EvidenceError(f"{db}: cannot read the study storage ({exc})") from None
    if trials is None:
        return False  # another study's database: nothing to compare with
    csv_p = d / "trials.csv"
    if len(trials) != len(df) or set(trials) != set(df.number):
        raise EvidenceError(
            f"{csv_p}: holds {len(df)} trials, its storage {db.name} {len(trials)} — trials.csv "
            f"is truncated, edited or stale; {_NOT_TRUSTED}"
        )
    names = [o.label for o in spec.objectives]
    rows = {int(n): i for i, n in enumerate(df.number)}
    gcols = [c for c in df.columns if c.startswith("g_")]
    pcols = [c for c in df.columns if "@" in str(c)]
    cols = {c: df[c].to_numpy() for c in [*names, *spec.tune, *gcols, *pcols] if c in df.columns}
    for number, (_state, params, values, cons, per) in sorted(trials.items()):
        i = rows[number]
        checks = [(n, v) for n, v in params.items() if n in cols]
        if values is not None:
            checks += list(zip(names, values))
            if cons is not None:
                checks += list(zip(gcols, cons))
            checks += [(c, v) for c, v in per.items() if c in cols and v is not None]
        for col, v in checks:
            if not _close(cols[col][i], v, _COPY_RTOL):
                raise EvidenceError(
                    f"{csv_p}: trial {number} column {col} = {float(cols[col][i])!r}, but the storage "
                    f"{db.name} holds {float(v)!r}; {_NOT_TRUSTED}"
                )
    return True


def check_folder(d: Path, spec, base: Path, df) -> None:
    """Inputs and the folder's own files (not the re-simulation: :func:`verify_trial`)."""
    from ...safe_io import InputError, read_text_file

    try:
        meta = json.loads(read_text_file(d / "study.json", "study.json"))
    except (InputError, ValueError):
        meta = {}
    meta = meta if isinstance(meta, dict) else {}
    check_inputs(d, meta, spec, base)
    check_storage_sound(d, meta, spec)
    check_summary(d, df)
    check_best_yaml(d, spec, df)
    check_pareto(d, spec, df)
    check_storage(d, meta, spec, df)


def has_storage(d: Path) -> bool:
    """Whether the folder holds its storage (its trials were compared with it)."""
    return (Path(d) / "study.db").is_file()


# ------------------------------------------------------------------ the chosen trial


def compare_evaluation(d: Path, problem, row, ev, i: int = 0) -> None:
    """Candidate ``i`` of evaluation ``ev`` against its trials.csv ``row`` (objectives,
    constraints, per-scenario metrics) within :data:`REPRODUCE_RTOL`."""
    where = f"{Path(d) / 'trials.csv'}: trial {int(row['number'])}"
    now = {n: float(ev.F[i, j]) for j, n in enumerate(problem.objective_names)}
    now.update({f"g_{c}": float(ev.G[i, j]) for j, c in enumerate(problem.constraint_names)})
    now.update(ev.per_scenario(i))
    for col, v in now.items():
        if col not in row.index:
            continue
        rec = row[col]
        try:
            rec_f = float(rec)
        except (TypeError, ValueError):
            rec_f = math.nan
        if not np.isfinite(rec_f) and not np.isfinite(v):
            continue
        if not _close(rec_f, v, REPRODUCE_RTOL):
            raise EvidenceError(
                f"{where} column {col} = {rec_f!r} does not reproduce (re-simulated {v!r}); "
                f"trials.csv was edited or the study's inputs changed; {_NOT_TRUSTED}"
            )


def verify_trial(d: Path, problem, row, traces: bool = False):
    """Re-simulate a trials.csv row and compare (see :func:`compare_evaluation`); returns
    the evaluation (with traces when asked, for the report's figure)."""
    ev = problem.evaluate([{n: float(row[n]) for n in problem.names}], traces=traces)
    if str(row.get("state", "COMPLETE")) == "COMPLETE":  # a failed trial recorded no values
        compare_evaluation(d, problem, row, ev)
    return ev


def check_before_seeding(out: Path, problem) -> None:
    """A run that rebuilds its storage from the folder's ``trials.csv`` (committed results,
    no ``study.db``) imports it only when ``summary.md``, ``best.yaml`` and ``pareto.csv``
    agree with it and ``best.yaml``'s trial reproduces — an edited table would otherwise
    become the storage's evidence.  Raises :class:`~ehfls_tune.tuning.spec.names.FolderError`
    (one line) before anything is created."""
    from ..spec.names import FolderError
    from ..store.trials_csv import read_trials_csv

    out = Path(out)
    try:
        df = read_trials_csv(out / "trials.csv")
        spec = problem.spec
        check_summary(out, df)
        check_best_yaml(out, spec, df)
        check_pareto(out, spec, df)
        if (out / "best.yaml").is_file():
            from ...safe_io import load_yaml_file

            trial = load_yaml_file(out / "best.yaml", "best.yaml")["provenance"]["trial"]
            verify_trial(out, problem, df[df.number == trial].iloc[0])
    except EvidenceError as exc:
        raise FolderError(f"{exc}; nothing imported into the storage") from None
