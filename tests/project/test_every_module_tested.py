"""Every module is imported by a test (issue 25 item 6): each non-package module of ehfls_tune
(not an ``__init__.py``, not a ``__main__.py``) is imported directly by at least one test file,
so every module has a test that reads it, not only the CLI or a registry reaching it.

A module counts as imported when a file under tests/ says ``import ehfls_tune.x.y``,
``from ehfls_tune.x.y import ...`` or ``from ehfls_tune.x import y`` (``y`` a module).  Both
trees are read with ``ast``; nothing is imported.
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGE = "ehfls_tune"


def package_modules(package_dir: Path) -> set[str]:
    """Dotted names of the non-package modules under ``package_dir`` (no __init__, no __main__)."""
    root = package_dir.parent
    return {
        ".".join(p.relative_to(root).with_suffix("").parts)
        for p in package_dir.rglob("*.py")
        if p.name not in ("__init__.py", "__main__.py")
    }


def imported_by(tests_dir: Path, modules: set[str]) -> set[str]:
    """The names in ``modules`` that some file under ``tests_dir`` imports."""
    found: set[str] = set()
    for path in tests_dir.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names)
    return found & modules


def untested_modules(package_dir: Path, tests_dir: Path) -> list[str]:
    modules = package_modules(package_dir)
    return sorted(modules - imported_by(tests_dir, modules))


def test_every_module_is_imported_by_a_test():
    missing = untested_modules(REPO / PACKAGE, REPO / "tests")
    assert not missing, (
        f"{len(missing)} module(s) of {PACKAGE} no test file imports (add a test under "
        f"tests/<package>/ that imports the module itself): {', '.join(missing)}"
    )


def write(path: Path, text: str = "") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


def test_checker_names_the_module_no_test_imports(tmp_path):
    pkg = tmp_path / "pkg"
    for f in ("__init__.py", "__main__.py", "sub/__init__.py"):
        write(pkg / f)
    for f in ("a.py", "b.py", "c.py", "sub/d.py", "sub/e.py"):
        write(pkg / f, "X = 1\n")
    tests = tmp_path / "tests"
    write(
        tests / "test_x.py",
        "import pkg.a\nfrom pkg.b import X\nfrom pkg.sub import d\ndef test_f():\n    from pkg import sub\n",
    )
    assert package_modules(pkg) == {"pkg.a", "pkg.b", "pkg.c", "pkg.sub.d", "pkg.sub.e"}
    # pkg.sub (a package) imported does not cover its modules; c and sub.e are named
    assert untested_modules(pkg, tests) == ["pkg.c", "pkg.sub.e"]
    write(tests / "sub/test_y.py", "def test_g():\n    import pkg.c\n    from pkg.sub.e import X\n")
    assert untested_modules(pkg, tests) == []
