"""Storage URLs: validation, time limits, and which database errors are worth a retry.

* Only ``sqlite:///FILE`` and ``postgresql://…`` (psycopg) are accepted; anything else is
  one line naming the URL (no traceback from SQLAlchemy's URL parser or a missing driver).
* PostgreSQL connections get a connect timeout and a statement timeout, so a server that
  accepts connections but never answers ends in a storage error instead of a hang:
  ``EHFLS_DB_CONNECT_TIMEOUT_S`` (default 10 s) and ``EHFLS_DB_STATEMENT_TIMEOUT_S``
  (default 120 s).
* Errors that cannot go away by waiting (unwritable or missing folder, a file that is
  not a database, authentication, unknown database) are reported at once with their
  cause; only transient ones (locked database, lost connection, timeout) are retried.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from .folder import safe_url

ALLOWED = "sqlite:///FILE.db or postgresql://USER@HOST/DB"

#: causes that waiting does not cure (lower-case substrings of the driver's message)
PERMANENT = ("unable to open database file", "readonly database", "read-only", "file is not a database",
             "database disk image is malformed", "no such table", "not authorized", "authentication failed",
             "password authentication", "does not exist", "permission denied", "no password supplied",
             "could not translate host name", "invalid dsn", "invalid connection option", "disk i/o error")


class StorageError(RuntimeError):
    """A storage URL that cannot be used, or a database that failed for good (one line)."""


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
            raise StorageError(f"storage {safe_url(url)!r}: an in-memory SQLite database keeps nothing; "
                               f"allowed: {ALLOWED}")
        folder = Path(u.database).parent
        if not folder.is_dir():
            raise StorageError(f"storage {safe_url(url)!r}: folder {str(folder)!r} does not exist")
        if not os.access(folder, os.W_OK):
            raise StorageError(f"storage {safe_url(url)!r}: folder {str(folder)!r} is not writable")
        return url
    if backend == "postgresql":
        driver = u.get_driver_name()
        if driver not in ("psycopg", "psycopg2"):
            raise StorageError(f"storage {safe_url(url)!r}: driver {driver!r} is not supported; allowed: "
                               "postgresql:// or postgresql+psycopg://")
        if not _has(driver):
            raise StorageError(f"storage {safe_url(url)!r}: the PostgreSQL driver {driver} is not installed "
                               "(pip install 'psycopg[binary]')")
        return url
    raise StorageError(f"storage {safe_url(url)!r}: database {backend!r} is not supported; allowed: {ALLOWED}")


def _has(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def engine_kwargs(url: str) -> dict:
    """SQLAlchemy engine options: time limits for PostgreSQL (SQLite: none needed)."""
    if url.startswith("sqlite"):
        return {}
    return {"pool_pre_ping": True,
            "connect_args": {"connect_timeout": connect_timeout_s(),
                             "options": f"-c statement_timeout={1000 * statement_timeout_s()}"}}


def cause_of(exc: BaseException) -> str:
    """The driver's first message line, without SQL, parameters or passwords."""
    orig = getattr(exc, "orig", None) or exc
    text = str(orig).strip().splitlines()[0] if str(orig).strip() else type(orig).__name__
    text = re.sub(r"\s*\[SQL:.*$", "", text)
    return safe_url(text)[:300]


def is_permanent(exc: BaseException) -> bool:
    msg = str(getattr(exc, "orig", None) or exc).lower()
    return any(p in msg for p in PERMANENT)
