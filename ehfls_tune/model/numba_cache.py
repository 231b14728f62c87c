"""Where numba caches the toolkit's compiled functions, without touching ``numba.config``.

numba's on-disk cache is keyed by the file of the *calling* function only, so an edit of
an equation in another module would silently reuse stale machine code.  The toolkit's
functions (files under the ``ehfls_tune`` package, nothing else) are therefore cached
in a folder named by a hash of every compiled module's source:
``$EHFLS_TUNE_CACHE_DIR/numba/<hash>/`` (default ``~/.cache/ehfls_tune``).  The locator
below claims those files only; other packages' numba functions keep numba's own rules
(``NUMBA_CACHE_DIR``, ``__pycache__``).

Inside that folder an entry is named by the module's path *within the package* and
stamped with the hash of its source, not with its absolute path and modification time as
numba does: a second clone (or a reinstall) of the same version at another path reuses
the machine code instead of compiling it again.  For closures (the engine's and the
certificate's per-controller kernels) numba keys an entry by the pickled closure
variables, which hold the absolute paths of the package and of numba itself;
:class:`ToolkitFunctionCache` hashes them with those paths replaced by placeholders.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import pickletools
import subprocess
import sys
from pathlib import Path

import numba
from numba.core import caching
from numba.core.serialize import dumps

__all__ = [
    "PACKAGE_ROOT",
    "COMPILED_SUBPACKAGES",
    "cache_dir",
    "ToolkitCacheLocator",
    "ToolkitFunctionCache",
    "use_toolkit_cache",
    "register",
    "compile_in_background",
    "wait_for_background_compile",
]

#: the ehfls_tune package folder
PACKAGE_ROOT = Path(__file__).resolve().parents[1]

#: subpackages whose sources key the cache folder (every module the kernels call into)
COMPILED_SUBPACKAGES = ("model", "control", "sim")


@functools.lru_cache(maxsize=1)
def cache_dir() -> str:
    """The per-source-hash folder the toolkit's compiled functions are cached in."""
    digest = hashlib.sha256()
    for sub in COMPILED_SUBPACKAGES:
        for f in sorted((PACKAGE_ROOT / sub).glob("*.py")):
            digest.update(f.read_bytes())
    base = os.environ.get("EHFLS_TUNE_CACHE_DIR", str(Path.home() / ".cache" / "ehfls_tune"))
    return str(Path(base) / "numba" / digest.hexdigest()[:16])


def _in_package(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(PACKAGE_ROOT)
    except (OSError, ValueError):
        return False


class ToolkitCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for functions defined in ``ehfls_tune`` source files: the
    layout of numba's ``UserProvidedCacheLocator`` under :func:`cache_dir`."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = os.path.join(cache_dir(), self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        """The module source's hash (numba: mtime and size, which a fresh clone changes)."""
        return hashlib.sha256(Path(self._py_file).read_bytes()).hexdigest()

    @classmethod
    def get_suitable_cache_subpath(cls, py_file):
        """The module's folder relative to the package (numba: a hash of its absolute path)."""
        rel = Path(py_file).resolve().parent.relative_to(PACKAGE_ROOT)
        return "_".join(("ehfls_tune", *rel.parts))

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_package(py_file):
            return None  # not ours: numba's next locator decides
        return super().from_function(py_func, py_file)


def _path_prefixes() -> list[tuple[str, str]]:
    """(absolute folder, placeholder) pairs a pickled closure variable may name: the
    package's parent and numba's site-packages, as given and resolved; longest first."""
    folders = {"<package parent>": PACKAGE_ROOT.parent, "<numba parent>": Path(numba.__file__).parents[1]}
    pairs = {(str(f), label) for label, f in folders.items()}
    pairs |= {(str(f.resolve()), label) for label, f in folders.items()}
    return sorted(pairs, key=lambda pair: len(pair[0]), reverse=True)


def _path_free_hash(pickled: bytes) -> str:
    """sha256 over a pickle's opcodes with the folders of :func:`_path_prefixes` in its
    strings replaced by placeholders (op by op: a string's length prefix and the frame
    sizes change with the path, so the bytes cannot simply be substituted)."""
    prefixes = _path_prefixes()
    digest = hashlib.sha256()
    for op, arg, _pos in pickletools.genops(pickled):
        if op.name == "FRAME":
            continue
        if isinstance(arg, str):
            for prefix, label in prefixes:
                arg = arg.replace(prefix, label)
            digest.update(b"str:")  # SHORT_BINUNICODE or BINUNICODE by length: the same string
        else:
            digest.update(op.name.encode() + b":")
        digest.update(repr(arg).encode() + b"\n")
    return digest.hexdigest()


class ToolkitFunctionCache(caching.FunctionCache):
    """numba's function cache with a path-independent index key for closures: the hash of
    the pickled closure variables is taken with the absolute folders of
    :func:`_path_prefixes` replaced by placeholders (numba hashes them as they are, so a
    second clone at another path would compile every closure kernel again)."""

    def _index_key(self, sig, codegen):
        key = super()._index_key(sig, codegen)
        if self._py_func.__closure__ is None:
            return key
        cvarbytes = dumps(tuple(c.cell_contents for c in self._py_func.__closure__))
        return (key[0], key[1], (key[2][0], _path_free_hash(cvarbytes)))


def use_toolkit_cache(dispatcher):
    """Give a ``cache=True`` dispatcher of a toolkit function :class:`ToolkitFunctionCache`
    (returns it; a dispatcher without caching or outside the package is left alone)."""
    cache = getattr(dispatcher, "_cache", None)
    if isinstance(cache, caching.FunctionCache) and _in_package(dispatcher.py_func.__code__.co_filename):
        dispatcher._cache = ToolkitFunctionCache(dispatcher.py_func)
    return dispatcher


def set_stable_uuid(dispatcher, name: str) -> None:
    """Give ``dispatcher`` the uuid derived from ``name`` (numba's private ``_set_uuid``:
    a dispatcher pickles with its uuid, which is random per process otherwise)."""
    import uuid

    dispatcher._set_uuid(str(uuid.uuid5(uuid.NAMESPACE_URL, "ehfls_tune:" + name)))


def cached_for_this_closure(kernel) -> bool | None:
    """Whether the on-disk index of ``kernel`` (a dispatcher with the toolkit's cache) holds an
    entry for its present closure variables; None when numba's cache internals
    (``_cache``, ``_index_key``, ``_cache_file._load_index``) are not what this expects."""
    try:
        cache = kernel._cache
        mine = cache._index_key(None, kernel.targetctx.codegen())[1:]
        return any(key[1:] == mine for key in cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - numba internals changed
        return None


#: numba's private names this module relies on, for the contract test: (object, attribute)
PRIVATE_API = (
    ("numba.core.caching", "_CacheLocator"),
    ("numba.core.caching", "_SourceFileBackedLocatorMixin"),
    ("numba.core.caching.FunctionCache", "_index_key"),
    ("numba.core.caching.Cache", "_cache_file"),
    ("numba.core.caching.IndexDataCacheFile", "_load_index"),
    ("numba.core.dispatcher.Dispatcher", "_set_uuid"),
    ("numba.core.dispatcher.Dispatcher", "_cache"),
)


def register() -> None:
    """Put :class:`ToolkitCacheLocator` first in numba's locator list (once); must run
    before the first ``cache=True`` function of the package is decorated."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # older numba: _CacheImpl
    locators = impl._locator_classes
    if not any(c.__name__ == ToolkitCacheLocator.__name__ and c.__module__ == __name__ for c in locators):
        locators.insert(0, ToolkitCacheLocator)


register()


# -- the first run's compile on two cores -------------------------------------------------
# numba compiles one function at a time per process.  On the first run the toolkit starts a
# second Python process that compiles a given set of kernels into the shared cache folder
# while this one compiles the others; code that calls one of the background kernels first
# calls :func:`wait_for_background_compile`, then loads it from the cache.

_BACKGROUND: subprocess.Popen | None = None


def compile_in_background(target: str) -> None:
    """Start ``python -c "from MODULE import FUNC; FUNC()"`` (``target`` = ``MODULE:FUNC``)
    in a child process with this process's cache folder and package path; it compiles
    into the cache.  Its failure costs nothing: the kernels then compile here."""
    global _BACKGROUND
    if _BACKGROUND is not None:
        return
    module, func = target.split(":")
    env = {**os.environ, "EHFLS_TUNE_CACHE_DIR": str(Path(cache_dir()).parents[1])}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(PACKAGE_ROOT.parent), env.get("PYTHONPATH")) if p)
    _BACKGROUND = subprocess.Popen(
        [sys.executable, "-c", f"from {module} import {func}; {func}()"],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    atexit.register(_stop_background)


def wait_for_background_compile() -> None:
    """Wait until the background compile (if any) has ended; a no-op otherwise."""
    global _BACKGROUND
    if _BACKGROUND is not None:
        while _BACKGROUND.poll() is None:  # slices: Ctrl-C stays responsive
            try:
                _BACKGROUND.wait(0.1)
            except subprocess.TimeoutExpired:
                pass
        _BACKGROUND = None


def _stop_background() -> None:
    """At exit (e.g. Ctrl-C while compiling): end a background compile still running."""
    if _BACKGROUND is not None and _BACKGROUND.poll() is None:
        _BACKGROUND.kill()
