"""The study storage: URLs and their validation, opening, time limits, retries, heartbeats.

* Only ``sqlite:///FILE`` and ``postgresql://…`` (psycopg) are accepted; anything else is
  one line naming the URL (no traceback from SQLAlchemy's URL parser or a missing driver).
* PostgreSQL connections get a connect timeout and a statement timeout, so a server that
  accepts connections but never answers ends in a storage error instead of a hang:
  ``EHFLS_DB_CONNECT_TIMEOUT_S`` (default 10 s) and ``EHFLS_DB_STATEMENT_TIMEOUT_S``
  (default 120 s).
* Errors that cannot go away by waiting (unwritable or missing folder, a file that is
  not a database, authentication, unknown database) are reported at once with their
  cause; only transient ones (locked database, lost connection, timeout) are retried
  (:func:`with_retries`).  The driver's code decides (PostgreSQL's SQLSTATE, SQLite's
  result code: :func:`classify`); message substrings only where the driver gives no code.
* Running trials get a heartbeat from a background thread (:class:`Heartbeat`); trials
  whose worker is silent for ``EHFLS_GRACE_S`` count as dead.
"""

from __future__ import annotations

import os
import re
import threading
import time
from pathlib import Path

import optuna

from ...errors import StorageFailure
from . import optuna_backend

__all__ = [
    "ALLOWED",
    "safe_url",
    "HEARTBEAT_S",
    "GRACE_S",
    "PERMANENT",
    "PG_PERMANENT_CLASSES",
    "SQLITE_PERMANENT",
    "StorageError",
    "StorageLost",
    "connect_timeout_s",
    "statement_timeout_s",
    "check_storage_url",
    "engine_kwargs",
    "cause_of",
    "driver_error",
    "driver_codes",
    "error_code",
    "classify",
    "PG_CREATION_RACE",
    "SQLITE_CREATION_RACE",
    "CREATION_RACE",
    "is_creation_race",
    "is_permanent",
    "missing_sqlite_file",
    "default_storage",
    "make_storage",
    "with_retries",
    "Heartbeat",
]


def safe_url(url: str) -> str:
    """A storage URL without its password."""
    return re.sub(r"(://[^:/@]+):[^@/]*@", r"\1:***@", url)


ALLOWED = "sqlite:///FILE.db or postgresql://USER@HOST/DB"

#: heartbeat of running trials and the silence after which they count as dead [s]
HEARTBEAT_S = int(os.environ.get("EHFLS_HEARTBEAT_S", "5"))
GRACE_S = int(os.environ.get("EHFLS_GRACE_S", "20"))

#: PostgreSQL SQLSTATE classes (the code's first two characters) waiting does not cure:
#: 22 data exception, 28 invalid authorisation, 3D unknown database, 3F unknown schema,
#: 42 syntax error or access rule (undefined table, insufficient privilege), 0A feature not
#: supported, 58 system error (I/O), XX internal error (corrupted data or index).  Every other
#: class is retried: 08 connection, 40 serialisation failure or deadlock, 53 insufficient
#: resources, 55 lock not available, 57 operator intervention (statement timeout, shutdown),
#: 23 integrity (two writers racing for the same new row).
PG_PERMANENT_CLASSES = frozenset({"22", "28", "3D", "3F", "42", "0A", "58", "XX"})

#: SQLite primary result codes (``sqlite3.Error.sqlite_errorcode & 0xff``) waiting does not
#: cure: SQLITE_ERROR (no such table, SQL error), SQLITE_PERM, SQLITE_READONLY, SQLITE_IOERR,
#: SQLITE_CORRUPT, SQLITE_CANTOPEN, SQLITE_MISUSE, SQLITE_AUTH, SQLITE_NOTADB.  Retried:
#: SQLITE_BUSY and SQLITE_LOCKED (another writer), SQLITE_FULL, SQLITE_PROTOCOL,
#: SQLITE_SCHEMA, SQLITE_CONSTRAINT and every other code.
SQLITE_PERMANENT = frozenset({1, 3, 8, 10, 11, 14, 21, 23, 26})

#: the fallback for an error without a code (PostgreSQL refusing a connection: libpq has no
#: SQLSTATE before the session exists; another driver): lower-case substrings of the driver's
#: message that waiting does not cure
PERMANENT = (
    "unable to open database file",
    "readonly database",
    "read-only",
    "file is not a database",
    "database disk image is malformed",
    "no such table",
    "not authorized",
    "authentication failed",
    "password authentication",
    "does not exist",
    "permission denied",
    "no password supplied",
    "could not translate host name",
    "failed to resolve host",
    "invalid dsn",
    "invalid connection option",
    "disk i/o error",
)


def driver_error(exc: BaseException) -> BaseException:
    """The DB-API driver's exception under ``exc`` (SQLAlchemy's ``.orig``, the cause of
    Optuna's ``StorageInternalError``), else ``exc`` itself."""
    if isinstance(exc, optuna.exceptions.StorageInternalError) and exc.__cause__ is not None:
        exc = exc.__cause__
    return getattr(exc, "orig", None) or exc


def driver_codes(exc: BaseException) -> tuple[str | None, int | None]:
    """(PostgreSQL SQLSTATE, SQLite result code) of ``exc``'s driver error, None where the
    driver gives none: psycopg 3 ``sqlstate`` or psycopg2 ``pgcode``; ``sqlite_errorcode``
    (Python >= 3.11)."""
    orig = driver_error(exc)
    state = getattr(orig, "sqlstate", None) or getattr(orig, "pgcode", None)
    code = getattr(orig, "sqlite_errorcode", None)
    return (state if isinstance(state, str) and state else None), (code if isinstance(code, int) else None)


def error_code(exc: BaseException) -> str | None:
    """The driver's code of ``exc`` as text (``SQLSTATE 57014``, ``SQLITE_BUSY (5)``), None
    without one."""
    state, code = driver_codes(exc)
    if state is not None:
        return f"SQLSTATE {state}"
    if code is not None:
        return f"{getattr(driver_error(exc), 'sqlite_errorname', 'SQLITE')} ({code})"
    return None


def classify(exc: BaseException) -> tuple[bool, str]:
    """(permanent, on what grounds) for a storage error: the driver's SQLSTATE or SQLite
    result code where it gives one (:data:`PG_PERMANENT_CLASSES`, :data:`SQLITE_PERMANENT`),
    else the documented message fallback (:data:`PERMANENT`)."""
    state, code = driver_codes(exc)
    if state is not None:
        return state[:2] in PG_PERMANENT_CLASSES, f"SQLSTATE {state}"
    if code is not None:
        return code & 0xFF in SQLITE_PERMANENT, error_code(exc) or str(code)
    msg = str(driver_error(exc)).lower()
    hit = next((p for p in PERMANENT if p in msg), None)
    return hit is not None, f"message {hit!r}" if hit else "message (no code, no known cause)"


class StorageError(StorageFailure):
    """A storage URL that cannot be used, or a database that failed for good (one line)."""


class StorageLost(StorageFailure):
    """The storage stayed unreachable through every retry."""


def connect_timeout_s() -> int:
    return int(os.environ.get("EHFLS_DB_CONNECT_TIMEOUT_S", "10"))


def statement_timeout_s() -> int:
    return int(os.environ.get("EHFLS_DB_STATEMENT_TIMEOUT_S", "120"))


def check_storage_url(url: str) -> str:
    """Validate a storage URL (scheme, driver, SQLite folder); returns it unchanged."""
    if not isinstance(url, str) or not url.strip():
        raise StorageError(f"--storage {url!r} is empty; allowed: {ALLOWED}")
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError

    try:
        u = make_url(url)
    except (ArgumentError, ValueError):
        raise StorageError(f"storage {safe_url(url)!r} is not a database URL; allowed: {ALLOWED}") from None
    backend = u.get_backend_name()
    if backend == "sqlite":
        if not u.database:
            raise StorageError(
                f"storage {safe_url(url)!r}: an in-memory SQLite database keeps nothing; allowed: {ALLOWED}"
            )
        folder = Path(u.database).parent
        if not folder.is_dir():
            raise StorageError(f"storage {safe_url(url)!r}: folder {str(folder)!r} does not exist")
        if not os.access(folder, os.W_OK):
            raise StorageError(f"storage {safe_url(url)!r}: folder {str(folder)!r} is not writable")
        return url
    if backend == "postgresql":
        driver = u.get_driver_name()
        if driver not in ("psycopg", "psycopg2"):
            raise StorageError(
                f"storage {safe_url(url)!r}: driver {driver!r} is not supported; allowed: "
                "postgresql:// or postgresql+psycopg://"
            )
        if not _has(driver):
            raise StorageError(
                f"storage {safe_url(url)!r}: the PostgreSQL driver {driver} is not installed "
                "(pip install 'psycopg[binary]')"
            )
        return url
    raise StorageError(
        f"storage {safe_url(url)!r}: database {backend!r} is not supported; allowed: {ALLOWED}"
    )


def _has(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def engine_kwargs(url: str) -> dict:
    """SQLAlchemy engine options: time limits for PostgreSQL (SQLite: none needed)."""
    if url.startswith("sqlite"):
        return {}
    return {
        "pool_pre_ping": True,
        "connect_args": {
            "connect_timeout": connect_timeout_s(),
            "options": f"-c statement_timeout={1000 * statement_timeout_s()}",
        },
    }


def cause_of(exc: BaseException) -> str:
    """The driver's first message line, without SQL, parameters or passwords."""
    orig = getattr(exc, "orig", None) or exc
    text = str(orig).strip().splitlines()[0] if str(orig).strip() else type(orig).__name__
    text = re.sub(r"\s*\[SQL:.*$", "", text)
    return safe_url(text)[:300]


def is_permanent(exc: BaseException) -> bool:
    """True for a storage error that waiting does not cure (:func:`classify`)."""
    return classify(exc)[0]


#: SQLSTATEs of two processes creating the same new database's tables: duplicate table,
#: unique violation (PostgreSQL's catalogue), duplicate object
PG_CREATION_RACE = frozenset({"42P07", "23505", "42710"})
#: SQLite codes of the same race: SQLITE_BUSY, SQLITE_LOCKED, SQLITE_CONSTRAINT
SQLITE_CREATION_RACE = frozenset({5, 6, 19})
#: the message fallback: without a code, and for SQLITE_ERROR "table … already exists"
#: (SQLite has no code of its own for it)
CREATION_RACE = ("already exists", "database is locked", "unique constraint")


def is_creation_race(exc: BaseException) -> bool:
    """True for an error of two processes creating the same new database at once (retried
    by :func:`make_storage`)."""
    state, code = driver_codes(exc)
    if state is not None:
        return state in PG_CREATION_RACE
    if code is not None and code & 0xFF != 1:
        return code & 0xFF in SQLITE_CREATION_RACE
    return any(m in str(driver_error(exc)).lower() for m in CREATION_RACE)


def missing_sqlite_file(url: str) -> bool:
    """True for an SQLite URL whose database file does not exist (opening it would create it)."""
    if not url.startswith("sqlite"):
        return False
    from sqlalchemy.engine import make_url

    db = make_url(url).database
    return not db or not Path(db).is_file()


def default_storage(results_dir: Path) -> str:
    return f"sqlite:///{results_dir / 'study.db'}"


def make_storage(url: str) -> optuna.storages.BaseStorage:
    """Optuna RDB storage for ``url``.  SQLite files run in WAL mode with
    ``synchronous=NORMAL``: durable across a killed process (not across power loss) and
    several times faster per trial than the default rollback journal."""
    from sqlalchemy.exc import SQLAlchemyError

    check_storage_url(url)
    for attempt in range(4):
        try:
            storage = optuna.storages.RDBStorage(
                url, heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S, engine_kwargs=engine_kwargs(url)
            )
            break
        except (SQLAlchemyError, optuna.exceptions.StorageInternalError) as exc:
            cause = driver_error(exc)
            if attempt < 3 and is_creation_race(cause):
                time.sleep(0.2 * (attempt + 1))  # two processes creating the same new database
                continue
            raise StorageError(f"cannot open the study storage {safe_url(url)}: {cause_of(cause)}") from None
    if url.startswith("sqlite"):
        from sqlalchemy import event

        def _pragmas(dbapi_conn, _record):
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        event.listen(storage.engine, "connect", _pragmas)
        storage.engine.dispose()
    return storage


def with_retries(fn, what: str, retries: int | None = None, first_wait_s: float = 0.5):
    """Call ``fn``; on a database connection error retry with exponential back-off, then
    raise :class:`StorageLost` (one clear message; nothing half-written: every Optuna
    storage call is one transaction)."""
    from sqlalchemy.exc import DBAPIError, OperationalError

    n = retries if retries is not None else int(os.environ.get("EHFLS_DB_RETRIES", "6"))
    wait = first_wait_s
    for attempt in range(n + 1):
        try:
            return fn()
        except (OperationalError, DBAPIError, optuna.exceptions.StorageInternalError) as exc:
            exc = driver_error(exc)
            if is_permanent(exc):
                raise StorageLost(
                    f"study storage failed while trying to {what}: {cause_of(exc)} — not retried "
                    "(waiting cannot fix this); finished trials are safe"
                ) from None
            if attempt == n:
                msg = cause_of(exc)
                raise StorageLost(
                    f"lost the study storage while trying to {what} ({msg}); gave up after "
                    f"{n} retries — finished trials are safe, this batch's trials will be "
                    "failed by the heartbeat; rerun to continue"
                ) from None
            time.sleep(wait)
            wait = min(2 * wait, 30.0)


class Heartbeat:
    """Record heartbeats for a batch of running trials from a background thread."""

    def __init__(self, study: optuna.Study, trial_ids: list[int]):
        self.storage = optuna_backend.storage(study)
        self.ids = trial_ids
        interval = getattr(self.storage, "get_heartbeat_interval", lambda: None)()
        self.interval = interval
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._beat, daemon=True) if interval else None

    def _beat(self):
        while not self.stop.is_set():
            for tid in self.ids:
                try:
                    self.storage.record_heartbeat(tid)
                except Exception:  # noqa: BLE001 - a missed beat is retried next interval
                    pass
            self.stop.wait(self.interval)

    def __enter__(self):
        if self.thread:
            self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        if self.thread:
            self.thread.join()
