"""One writer per study: a claim kept in the study's own storage (not a PID file).

A run (or worker) claims the study before it writes anything — no trial, no attribute — in
one row of Optuna's ``study_system_attributes`` table (key :data:`LOCK_KEY`), written by a
single compare-and-set statement (``INSERT`` when there is no claim, else ``UPDATE … WHERE
value_json = <the value read>``), so of two processes claiming together exactly one wins,
on SQLite and PostgreSQL alike.  The row holds the mode and, per holder, its host, pid,
command and last heartbeat (Unix time of the database server on PostgreSQL, so that
workers on machines with skewed clocks agree).

* **exclusive** — ``run`` (one process; ipop-cmaes, scipy-de and every single-process
  search) and every writer on SQLite: any other live claim refuses it, and it refuses
  every later ``run`` or ``worker`` of the study with one line (:class:`StudyBusy`, exit 2).
* **shared** — ``worker`` and ``run --workers N`` on PostgreSQL: they join each other
  (the budget claims of :mod:`.budget` keep the total exact), but an exclusive claim
  refuses them and they refuse it.  A ``run --workers N`` parent of a study with
  ``optimizer.local`` claims with ``unique``: a second such parent is refused (the local
  phase runs once per study, in the parent that holds the claim); workers still join.

Holders renew their heartbeat from a background thread every sixth of the expiry and
before each batch they write when the last renewal is older than half the expiry.  A
claim whose heartbeat is older than :func:`expiry_s` (``EHFLS_LOCK_EXPIRY_S``, default
60 s) is dead — its process was killed — and is taken over; a holder that finds its claim
taken over stops before writing again (:class:`StudyBusy`).  The claim is removed when
the run ends (normally, by an error or by Ctrl-C).
"""

from __future__ import annotations

import json
import os
import socket
import threading
import time
import uuid

import optuna

from . import optuna_backend
from .storage import StorageError, with_retries

__all__ = [
    "LOCK_KEY",
    "StudyBusy",
    "expiry_s",
    "lock_mode",
    "StudyLock",
    "claim_study",
    "check_claim",
    "release_study",
]

#: key of the claim in the study's system attributes
LOCK_KEY = "ehfls_writer"
EXCLUSIVE, SHARED = "exclusive", "shared"


class StudyBusy(StorageError):
    """Another live run or worker holds the study (one line, exit 2)."""


def expiry_s() -> float:
    """Heartbeat age after which a claim is dead [s] (``EHFLS_LOCK_EXPIRY_S``, default 60)."""
    try:
        v = float(os.environ.get("EHFLS_LOCK_EXPIRY_S", "60"))
    except ValueError:
        raise StorageError(
            f"EHFLS_LOCK_EXPIRY_S={os.environ.get('EHFLS_LOCK_EXPIRY_S')!r} is not a number; "
            "allowed: 1..86400 seconds"
        ) from None
    if not 1 <= v <= 86400:
        raise StorageError(f"EHFLS_LOCK_EXPIRY_S={v:g} is out of range; allowed: 1..86400 seconds")
    return v


def lock_mode(url: str, shared: bool) -> str:
    """The claim a writer takes: shared only for workers meant to share a server database."""
    return SHARED if shared and not url.startswith("sqlite") else EXCLUSIVE


def _describe(holders: dict, now: float) -> str:
    parts = []
    for h in list(holders.values())[:3]:
        parts.append(
            f"{h.get('command', '?')} pid {h.get('pid', '?')} on {h.get('host', '?')}, "
            f"heartbeat {max(now - float(h.get('beat', now)), 0):.0f} s ago"
        )
    more = f" and {len(holders) - 3} more" if len(holders) > 3 else ""
    return "; ".join(parts) + more


class StudyLock:
    """The claim of one process on one study (a no-op for storages other than RDB)."""

    def __init__(self, study: optuna.Study, mode: str, command: str, url: str = "", unique: bool = False):
        self.study, self.mode, self.command = study, mode, command
        self.unique = unique  # no other live holder may run the same command (one local phase)
        self.name = study.study_name
        self.url = url
        self.backend = optuna_backend.rdb_backend(study)
        self.me = uuid.uuid4().hex
        self.expiry = expiry_s()
        self._value: str | None = None  # the row as this process last wrote it
        self._last_ok = 0.0
        self._lost: str | None = None
        self._mutex = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # ---------------------------------------------------------------- the row
    def _table(self):
        models = optuna_backend.rdb_models()

        return models.StudySystemAttributeModel.__table__

    def _read(self) -> tuple[str | None, float]:
        """The claim row and the time now [Unix s] — the database server's clock on
        PostgreSQL, so that workers on machines with skewed clocks agree on heartbeat ages."""
        from sqlalchemy import select, text

        t = self._table()
        with self.backend.engine.begin() as c:
            row = c.execute(
                select(t.c.value_json).where(
                    t.c.study_id == optuna_backend.study_id(self.study), t.c.key == LOCK_KEY
                )
            ).first()
            if c.dialect.name == "postgresql":
                now = float(c.execute(text("SELECT EXTRACT(EPOCH FROM clock_timestamp())")).scalar())
            else:
                now = time.time()
        return (row[0] if row is not None else None), now

    def _swap(self, old: str | None, new: str | None) -> bool:
        """Compare-and-set the claim row in one statement; False when someone else changed it."""
        from sqlalchemy import delete, insert, update
        from sqlalchemy.exc import IntegrityError

        t = self._table()
        sid = optuna_backend.study_id(self.study)
        where = (t.c.study_id == sid, t.c.key == LOCK_KEY, t.c.value_json == old)
        try:
            with self.backend.engine.begin() as c:
                if old is None:
                    c.execute(insert(t).values(study_id=sid, key=LOCK_KEY, value_json=new))
                    return True
                if new is None:
                    return c.execute(delete(t).where(*where)).rowcount == 1
                return c.execute(update(t).where(*where).values(value_json=new)).rowcount == 1
        except IntegrityError:  # another process inserted the first claim just now
            return False

    @staticmethod
    def _parse(value: str | None) -> dict:
        try:
            state = json.loads(value) if value else {}
        except ValueError:
            state = {}
        if not isinstance(state, dict) or not isinstance(state.get("holders"), dict):
            state = {"mode": EXCLUSIVE, "holders": {}}
        return state

    def _entry(self, now: float) -> dict:
        return {"host": socket.gethostname(), "pid": os.getpid(), "command": self.command, "beat": now}

    def _busy(self, state: dict, live: dict, now: float) -> StudyBusy:
        where = f" in {self.url}" if self.url else ""
        return StudyBusy(
            f"study {self.name!r}{where} is being written by another process ({_describe(live, now)}; "
            f"{state.get('mode', EXCLUSIVE)}); refused, nothing written — wait for it to finish, or, "
            f"if it was killed, rerun once its heartbeat is {self.expiry:g} s old (EHFLS_LOCK_EXPIRY_S)"
        )

    # ---------------------------------------------------------------- claim, renew, release
    def acquire(self) -> StudyLock:
        if self.backend is None:
            return self
        for _ in range(200):
            old, now = with_retries(self._read, "read the study's claim")
            state = self._parse(old)
            live = {
                k: v
                for k, v in state["holders"].items()
                if isinstance(v, dict) and now - float(v.get("beat", 0)) < self.expiry
            }
            if live and (self.mode == EXCLUSIVE or state.get("mode") != SHARED):
                raise self._busy(state, live, now)
            same = {k: v for k, v in live.items() if v.get("command") == self.command}
            if self.unique and same:
                where = f" in {self.url}" if self.url else ""
                raise StudyBusy(
                    f"study {self.name!r}{where} already has a `{self.command} --workers` parent "
                    f"({_describe(same, now)}) and the study file names optimizer.local: its local "
                    "phase runs once per study, in that parent; refused, nothing written — add "
                    "processes with `ehfls-tune worker` instead, or rerun once it has finished"
                )
            new = json.dumps(
                {"mode": self.mode, "holders": {**live, self.me: self._entry(now)}}, sort_keys=True
            )
            if with_retries(lambda old=old, new=new: self._swap(old, new), "claim the study"):
                self._value, self._last_ok = new, time.monotonic()
                self._thread = threading.Thread(target=self._beat_loop, daemon=True)
                self._thread.start()
                return self
        raise StorageError(f"study {self.name!r}: could not claim the study (its claim kept changing)")

    def renew(self) -> None:
        """Renew this process's heartbeat; marks the claim lost if another process took it."""
        with self._mutex:
            for _ in range(200):
                if self._lost:
                    return
                old, now = self._read()
                state = self._parse(old)
                if self.me not in state["holders"]:
                    self._lost = "its heartbeat expired and another process took the study over"
                    return
                state["holders"][self.me] = self._entry(now)
                new = json.dumps(state, sort_keys=True)
                if self._swap(old, new):
                    self._value, self._last_ok = new, time.monotonic()
                    return

    def _beat_loop(self) -> None:
        interval = self.expiry / 6  # the heartbeat: six renewals per expiry
        while not self._stop.wait(interval):
            try:
                self.renew()
            except Exception:  # noqa: BLE001 - a missed beat is retried next interval
                pass
            if self._lost:
                return

    def check(self) -> None:
        """Raise :class:`StudyBusy` unless this process still holds the study (call before a write)."""
        if self.backend is None:
            return
        if not self._lost and time.monotonic() - self._last_ok > self.expiry / 2:
            with_retries(self.renew, "renew the study's claim")
        if self._lost:
            raise StudyBusy(
                f"study {self.name!r}: this run lost its claim on the study ({self._lost}); stopped "
                "before writing more — finished trials are safe; rerun to continue"
            )

    def release(self) -> None:
        if self.backend is None or self._value is None:
            return
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self._mutex:
            for _ in range(200):
                try:
                    old, _ = self._read()
                    state = self._parse(old)
                    if self.me not in state["holders"]:
                        break
                    del state["holders"][self.me]
                    new = json.dumps(state, sort_keys=True) if state["holders"] else None
                    if self._swap(old, new):
                        break
                except Exception:  # noqa: BLE001 - storage gone: the claim expires on its own
                    break
        self._value = None


#: attribute of an optuna.Study holding this process's claim
_ATTR = "_ehfls_writer_lock"


def claim_study(
    study: optuna.Study, mode: str, command: str, url: str = "", unique: bool = False
) -> StudyLock:
    """Claim ``study`` for this process (raises :class:`StudyBusy`) and remember the claim on it;
    ``unique``: refuse also when another live holder runs the same ``command``."""
    lock = StudyLock(study, mode, command, url, unique).acquire()
    setattr(study, _ATTR, lock)
    return lock


def check_claim(study: optuna.Study) -> None:
    """Before writing trials: raise :class:`StudyBusy` if this process lost its claim."""
    lock = getattr(study, _ATTR, None)
    if lock is not None:
        lock.check()


def release_study(study: optuna.Study) -> None:
    lock = getattr(study, _ATTR, None)
    if lock is not None:
        lock.release()
        setattr(study, _ATTR, None)
