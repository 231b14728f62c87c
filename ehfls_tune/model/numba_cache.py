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
the machine code of module-level functions instead of compiling them again (the engine's
per-controller closure kernels still compile again: their index key differs between clones).
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

from numba.core import caching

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


def register() -> None:
    """Put :class:`ToolkitCacheLocator` first in numba's locator list (once); must run
    before the first ``cache=True`` function of the package is decorated."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # older numba: _CacheImpl
    locators = impl._locator_classes
    if not any(c.__name__ == ToolkitCacheLocator.__name__ and c.__module__ == __name__ for c in locators):
        locators.insert(0, ToolkitCacheLocator)


register()
