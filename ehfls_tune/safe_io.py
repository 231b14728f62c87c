"""Safe file output: atomic writes (temp file + rename) with one-line errors.

Every writer of the toolkit goes through these functions, so that a crash or a full disk
mid-write leaves the previous file intact, and an unwritable destination (missing folder,
a folder, read-only place, ``/dev/full``) becomes one :class:`OutputError` line naming the
path instead of a traceback.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from .errors import BadInput

__all__ = [
    "OutputError",
    "check_writable_target",
    "atomic_path",
    "written_together",
    "atomic_write_text",
    "atomic_write_bytes",
    "atomic_write_with",
    "RESULT_FILES",
    "is_result_file",
    "TEXT_MARKERS",
    "FIGURE_MARK",
    "FIGURE_FORMATS",
    "has_text_marker",
    "check_extension",
    "figure_format",
    "figure_metadata",
    "is_own_figure",
    "own_text",
    "guard_output",
    "guard_figure",
    "MAX_INPUT_BYTES",
    "MAX_TABLE_BYTES",
    "InputError",
    "check_regular_file",
    "read_bytes_file",
    "read_text_file",
    "read_csv_file",
    "load_yaml_text",
    "load_yaml_file",
]


class OutputError(BadInput):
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
    staged = False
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
        group = _group()
        if group is not None:  # renamed with the others at the end of written_together()
            group.staged.append((tmp, p, what))
            staged = True
        else:
            os.replace(tmp, p)
    except OSError as exc:
        raise OutputError(f"cannot write {what} {str(p)!r}: {_cause(exc)}") from None
    finally:
        if not staged:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()


class _Group:
    def __init__(self):
        self.staged: list[tuple[Path, Path, str]] = []
        self.committed = False  # every staged file renamed onto its target


_GROUPS: dict[int, _Group] = {}  # thread id → the open written_together() of that thread


def _group() -> _Group | None:
    import threading

    return _GROUPS.get(threading.get_ident())


@contextlib.contextmanager
def written_together() -> Iterator[_Group]:
    """Atomic writes inside the block are renamed onto their targets **together** at its
    end: an exception or an interrupt (Ctrl-C, SIGTERM) inside the block removes their temp
    files and leaves every target as it was; on success the renames run with SIGINT and
    SIGTERM held back (a signal that arrives then is delivered right after them), so a set of
    files — a results folder — is either written completely or left as before.  The yielded
    object's ``committed`` says which happened."""
    import signal
    import threading

    tid = threading.get_ident()
    if tid in _GROUPS:  # nested: the outer block commits
        yield _GROUPS[tid]
        return
    group = _GROUPS[tid] = _Group()
    try:
        try:
            yield group
        finally:
            del _GROUPS[tid]
        # the renames run with SIGINT/SIGTERM held back by Python-level handlers (a signal
        # mask would hold back only this thread's share: the kernel hands a process signal to
        # any thread that does not block it, e.g. a storage heartbeat thread)
        pending: list[int] = []
        old = {}
        try:
            if threading.current_thread() is threading.main_thread():
                for sig in (signal.SIGINT, signal.SIGTERM):
                    with contextlib.suppress(ValueError, OSError):
                        old[sig] = signal.signal(sig, lambda signum, _frame: pending.append(signum))
            for tmp, p, what in group.staged:
                try:
                    os.replace(tmp, p)
                except OSError as exc:
                    raise OutputError(f"cannot write {what} {str(p)!r}: {_cause(exc)}") from None
            group.committed = True
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)
            if pending:
                signal.raise_signal(pending[0])  # delivered now, to the command's own handler
    finally:
        for tmp, _p, _what in group.staged:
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


def atomic_write_with(path: str | Path, writer: Callable[[Path], object], what: str = "output") -> Path:
    """Call ``writer(tmp_path)`` (e.g. ``df.to_csv`` or ``fig.savefig``) and rename atomically."""
    with atomic_path(path, what) as tmp:
        writer(tmp)
    return Path(path)


# ----------------------------------------------------------------------------- output guard
# One rule for every file the toolkit writes (docs/design.md, "Outputs"): a writer never
# replaces a file it did not write itself (recognised by a marker), nor a file of a results
# folder, nor a file named as an input of the same command; ``--force`` only lets it replace
# its own earlier output of the same kind.

#: files a study run writes (and therefore may replace) in its results folder
RESULT_FILES = (
    "study.json",
    "trials.csv",
    "pareto.csv",
    "best.yaml",
    "summary.md",
    "convergence.png",
    "pareto.png",
    "best_traces.png",
    "local_runs.csv",
    "scipy_de.json",
    "comparison.csv",
    "comparison.md",
    "study.db",
    "study.db-wal",
    "study.db-shm",
    "study.db-journal",
)


def is_result_file(path: str | Path) -> bool:
    """Whether ``path`` is one of the files a study run manages in a results folder
    (a folder holding ``study.json``, ``trials.csv`` or ``comparison.csv``)."""
    p = Path(path)
    folder = p.parent
    holds = any((folder / f).exists() for f in ("study.json", "trials.csv", "comparison.csv"))
    if not holds:
        return False
    return p.name in RESULT_FILES or (p.name.startswith("traces_") and p.suffix == ".png")


#: first-line markers of the toolkit's text outputs, by kind (a hand-written file lacks them)
TEXT_MARKERS = {
    "plant file": ("# ehfls_tune plant file",),
    "trace": ("# ehfls_tune simulated trace",),
    "report": ('<meta name="generator" content="ehfls_tune',),
    "generated code": (" * Generated by ehfls_tune",),
}

#: the mark written into the metadata of every figure (PNG Software, PDF/SVG Creator)
FIGURE_MARK = "ehfls_tune figure"

#: figure formats the toolkit writes (the extension decides) and how their mark reads back
FIGURE_FORMATS = {
    "png": ("Software", b"Software\x00" + FIGURE_MARK.encode()),
    "pdf": ("Creator", b"/Creator (" + FIGURE_MARK.encode()),
    "svg": ("Creator", b"<dc:title>" + FIGURE_MARK.encode()),
}


def _head_tail(path: Path, n: int = 65536) -> bytes:
    if not Path(path).is_file():  # never open a FIFO (it blocks) or a device
        return b""
    try:
        with open(path, "rb") as fh:
            head = fh.read(n)
            size = os.fstat(fh.fileno()).st_size
            if size > 2 * n:
                fh.seek(size - n)
                head += fh.read(n)
            elif size > n:
                head += fh.read()
    except OSError:
        return b""
    return head


def has_text_marker(path: str | Path, markers: tuple[str, ...], lines: int = 3) -> bool:
    """Whether one of ``markers`` is in the first ``lines`` lines of ``path`` (a regular
    file: a FIFO or a device is never opened, and is nobody's marked file)."""
    if not Path(path).is_file():
        return False
    try:
        with open(path, "rb") as fh:
            first = fh.read(4096).split(b"\n")[:lines]
    except OSError:
        return False
    text = b"\n".join(first).decode("utf-8", "replace")
    return any(m in text for m in markers)


def check_extension(
    path: str | Path, option: str, allowed: tuple[str, ...], note: str = "the extension decides the format"
) -> str:
    """The suffix of ``path`` (lower case, without the dot) if it is one of ``allowed``;
    else one-line :class:`OutputError` with the allowed list (and ``note`` in brackets).
    A device or FIFO (``/dev/null``: nothing is stored) takes the first allowed format."""
    p = Path(path)
    if p.exists() and not p.is_file() and not p.is_dir():
        return allowed[0]
    ext = p.suffix.lstrip(".").lower()
    if ext not in allowed:
        got = f"extension '.{ext}' not allowed" if ext else "no extension"
        raise OutputError(
            f"{option} {str(path)!r}: {got}; allowed: {', '.join('.' + a for a in allowed)} ({note})"
        )
    return ext


def figure_format(path: str | Path, option: str = "figure") -> str:
    """The figure format of ``path`` from its extension (png, pdf, svg); another → OutputError."""
    return check_extension(path, option, tuple(FIGURE_FORMATS))


def figure_metadata(fmt: str) -> dict:
    """``savefig(metadata=...)`` marking a figure of format ``fmt`` as the toolkit's own."""
    return {FIGURE_FORMATS[fmt][0]: FIGURE_MARK}


def is_own_figure(path: str | Path) -> bool:
    """Whether ``path`` is a figure the toolkit wrote (its metadata carries :data:`FIGURE_MARK`)."""
    ext = Path(path).suffix.lstrip(".").lower()
    return ext in FIGURE_FORMATS and FIGURE_FORMATS[ext][1] in _head_tail(Path(path))


def own_text(kind: str) -> Callable[[Path], bool]:
    """Recogniser of the toolkit's own text output of ``kind`` (see :data:`TEXT_MARKERS`)."""
    return lambda p: has_text_marker(p, TEXT_MARKERS[kind])


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except OSError:
        return False


def guard_output(
    path: str | Path,
    option: str,
    *,
    own: Callable[[Path], bool],
    what: str = "output",
    writer: str = "ehfls_tune",
    force: bool = False,
    inputs=(),
    extensions: tuple[str, ...] | None = None,
    note: str = "the extension decides the format",
) -> Path:
    """The one check every writer calls before writing ``path`` (given as ``option``).

    Refused with a one-line :class:`OutputError` naming ``option`` and the path:
    a missing folder or a folder as target; any file
    named in ``inputs`` (the command's own inputs, compared as files: symlinks and hard
    links included); any file of a results folder (:func:`is_result_file`); an existing file
    that ``own`` does not recognise as the toolkit's (never replaced, also not with
    ``force``); an earlier output of the toolkit without ``force``; an extension not in
    ``extensions`` (the extension decides the format; ``note`` says how, in the message).  Devices and FIFOs
    (``/dev/null``) are written through, nothing is replaced there.
    """
    p = check_writable_target(path, f"{option}")
    for inp in inputs:
        label, q = inp if isinstance(inp, tuple) else ("an input", inp)
        if q is not None and _same_file(p, Path(q)):
            raise OutputError(
                f"{option} {str(p)!r} is {label} of this command; an input is never replaced "
                f"(also not with --force) — choose another {option}"
            )
    target = p.resolve() if p.is_symlink() and is_result_file(p.resolve()) else p
    if is_result_file(target):
        link = f" (a link to {str(target)!r})" if target is not p else ""
        raise OutputError(
            f"{option} {str(p)!r}{link} is a file of the results folder {str(target.parent)!r}; a "
            f"study's own files are never replaced (also not with --force) — choose another {option}"
        )
    if p.is_file():
        if not own(p):
            raise OutputError(
                f"{option} {str(p)!r} exists and is not a {what} written by {writer}; not replaced "
                f"(also not with --force) — choose another {option} or remove it yourself"
            )
        if not force:
            raise OutputError(
                f"{option} {str(p)!r} exists (an earlier {what} of {writer}); give --force to "
                f"replace it, or choose another {option}"
            )
    if extensions is not None:
        check_extension(p, option, extensions, note)
    return p


def guard_figure(path: str | Path, option: str = "--plot", *, force: bool = False, inputs=()) -> Path:
    """:func:`guard_output` for a figure (PNG, PDF or SVG by its extension; the toolkit's own
    figures are recognised by their metadata)."""
    return guard_output(
        path,
        option,
        own=is_own_figure,
        what="figure",
        force=force,
        inputs=inputs,
        extensions=tuple(FIGURE_FORMATS),
    )


# ----------------------------------------------------------------------------- input

MAX_INPUT_BYTES = 16 * 1024 * 1024  # study, gain and plant files are small; refuse anything huge
#: tables the toolkit wrote (trials.csv, comparison.csv, local_runs.csv)
MAX_TABLE_BYTES = 512 * 1024 * 1024


class InputError(BadInput):
    """An input file could not be read; the message is one line naming the file and the cause."""


def check_regular_file(path: str | Path, what: str = "file") -> int:
    """Size [bytes] of ``path`` if it is a regular file; a folder, FIFO, device or socket (or a
    missing file) → one-line :class:`InputError`, checked with ``os.stat`` before anything
    opens it (opening a FIFO blocks; a device such as ``/dev/zero`` never ends)."""
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputError(f"{what} {str(p)!r} does not exist") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} {str(p)!r}: {_cause(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{what} {str(p)!r} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        kind = (
            "a FIFO (named pipe)"
            if stat.S_ISFIFO(st.st_mode)
            else "a socket"
            if stat.S_ISSOCK(st.st_mode)
            else "a device"
        )
        raise InputError(f"{what} {str(p)!r} is {kind}, not a regular file; allowed: regular files")
    return st.st_size


def read_bytes_file(path: str | Path, what: str = "file", max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """Read a regular file (see :func:`check_regular_file`) of at most ``max_bytes`` bytes;
    never reads more than ``max_bytes + 1`` bytes, even if the file grows meanwhile."""
    p = Path(path)
    size = check_regular_file(p, what)
    if size > max_bytes:
        raise InputError(f"{what} {str(p)!r} is {size} bytes; allowed: at most {max_bytes}")
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except FileNotFoundError:
        raise InputError(f"{what} {str(p)!r} does not exist") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} {str(p)!r}: {_cause(exc)}") from None
    if len(data) > max_bytes:
        raise InputError(f"{what} {str(p)!r} is over {max_bytes} bytes; allowed: at most {max_bytes}")
    return data


def read_text_file(path: str | Path, what: str = "file", max_bytes: int = MAX_INPUT_BYTES) -> str:
    """Read a UTF-8 text file with a size bound; binary, missing, huge or non-regular files
    (FIFOs, devices, sockets) → :class:`InputError`."""
    p = Path(path)
    data = read_bytes_file(p, what, max_bytes)
    if b"\x00" in data:
        raise InputError(f"{what} {str(p)!r} is binary, not a text file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{what} {str(p)!r} is not UTF-8 text (byte {exc.start})") from None


def read_csv_file(path: str | Path, what: str = "file", max_bytes: int = MAX_TABLE_BYTES, **kwargs):
    """``pandas.read_csv`` of a bounded regular text file (see :func:`read_text_file`); a file
    that is not a CSV table → one-line :class:`InputError`."""
    import io

    import pandas as pd

    text = read_text_file(path, what, max_bytes)
    try:
        return pd.read_csv(io.StringIO(text), **kwargs)
    except (ValueError, pd.errors.ParserError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{what} {str(path)!r}: not a CSV table ({first})") from None


def _strict_loader():
    import yaml

    class StrictLoader(yaml.SafeLoader):
        """SafeLoader that refuses aliases/anchors (no alias bombs) and duplicate mapping keys."""

        def compose_node(self, parent, index):  # noqa: D102
            if self.check_event(yaml.AliasEvent):
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, "YAML aliases (*name) are not allowed", event.start_mark
                )
            event = self.peek_event()
            anchor = getattr(event, "anchor", None)
            if anchor is not None:
                raise yaml.composer.ComposerError(
                    None, None, f"YAML anchors (&{anchor}) are not allowed", event.start_mark
                )
            return super().compose_node(parent, index)

        def construct_mapping(self, node, deep=False):  # noqa: D102
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    dup = key in seen
                except TypeError:
                    dup = False
                if dup:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", key_node.start_mark
                    )
                try:
                    seen.add(key)
                except TypeError:
                    pass
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):  # noqa: D102
            try:
                return super().construct_yaml_int(node)
            except ValueError:  # Python's int-string limit (4300 digits): no file needs such an integer
                digits = sum(ch.isdigit() for ch in str(node.value))
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"an integer of {digits} digits is out of range (at most 4300 digits allowed)",
                    node.start_mark,
                ) from None

        def construct_yaml_timestamp(self, node):  # noqa: D102
            try:
                return super().construct_yaml_timestamp(node)
            except (ValueError, OverflowError) as exc:  # 2020-13-45, year 0: datetime refuses it
                raise yaml.constructor.ConstructorError(
                    None, None, f"a date or time out of range ({exc})", node.start_mark
                ) from None

    StrictLoader.add_constructor("tag:yaml.org,2002:int", StrictLoader.construct_yaml_int)
    StrictLoader.add_constructor("tag:yaml.org,2002:timestamp", StrictLoader.construct_yaml_timestamp)
    return StrictLoader


def load_yaml_text(text: str, where: str):
    """Parse YAML strictly (no aliases, no duplicate keys); every error (syntax, an integer of
    more than 4300 digits, a date out of range) → one-line :class:`InputError`."""
    import yaml

    try:
        return yaml.load(text, Loader=_strict_loader())  # noqa: S506 - SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"{where}: not valid YAML{at}: {problem}") from None
    except RecursionError:
        raise InputError(f"{where}: YAML nested too deeply") from None
    except (ValueError, OverflowError) as exc:  # any other value a constructor refuses
        raise InputError(f"{where}: not valid YAML: {exc}") from None


def load_yaml_file(path: str | Path, what: str = "file"):
    """Read and strictly parse a YAML file (see :func:`read_text_file`, :func:`load_yaml_text`)."""
    return load_yaml_text(read_text_file(path, what), str(path))
