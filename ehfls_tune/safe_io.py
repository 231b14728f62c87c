"""Safe file output: atomic writes (temp file + rename) with one-line errors.

Every writer of the toolkit goes through these functions, so that a crash or a full disk
mid-write leaves the previous file intact, and an unwritable destination (missing folder,
a folder, read-only place, ``/dev/full``) becomes one :class:`OutputError` line naming the
path instead of a traceback.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path


class OutputError(ValueError):
    """A file could not be written; the message is one line naming the path and the cause."""


def _cause(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_writable_target(path: str | Path, what: str = "output") -> Path:
    """Resolve ``path`` and check that a file can be created there (folder exists, is not a folder)."""
    p = Path(path)
    if p.exists() and p.is_dir():
        raise OutputError(f"{what} {str(p)!r} is a folder; give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        raise OutputError(f"{what} {str(p)!r}: folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise OutputError(f"{what} {str(p)!r}: {str(parent)!r} is not a folder")
    return p


@contextlib.contextmanager
def atomic_path(path: str | Path, what: str = "output") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is renamed onto ``path``.

    Special files (``/dev/null``, ``/dev/full``, FIFOs) cannot be renamed onto: they are
    written in place and any error is reported as :class:`OutputError`.
    """
    p = check_writable_target(path, what)
    if p.exists() and not p.is_file():  # device or FIFO: write straight through
        try:
            yield p
        except OSError as exc:
            raise OutputError(f"cannot write {what} {str(p)!r}: {_cause(exc)}") from None
        return
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{p.stem}.", suffix=f".tmp{p.suffix}", dir=p.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {what} {str(p)!r}: {_cause(exc)}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        if p.exists():
            with contextlib.suppress(OSError):
                os.chmod(tmp, p.stat().st_mode & 0o7777)
        else:
            with contextlib.suppress(OSError):
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except OSError as exc:
        raise OutputError(f"cannot write {what} {str(p)!r}: {_cause(exc)}") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def atomic_write_text(path: str | Path, text: str, what: str = "output") -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_path(path, what) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno()) if tmp.is_file() else None
    return Path(path)


def atomic_write_bytes(path: str | Path, data: bytes, what: str = "output") -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path, what) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno()) if tmp.is_file() else None
    return Path(path)


def atomic_write_with(path: str | Path, writer: Callable[[Path], None], what: str = "output") -> Path:
    """Call ``writer(tmp_path)`` (e.g. ``df.to_csv`` or ``fig.savefig``) and rename atomically."""
    with atomic_path(path, what) as tmp:
        writer(tmp)
    return Path(path)
