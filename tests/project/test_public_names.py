"""Public names across modules (docs/design.md, "Public names"): a module of ehfls_tune uses
another module's names only if they are public — no ``from .x import _y`` and no
``x._y`` on a module or object imported from another ehfls_tune module.

Every module is read with ``ast`` (nothing is imported); module-level and function-level
imports, relative and absolute.  Third-party privates (Optuna, numba, cmaes) are not this
test's business.  ``self._y`` and a module's own private names are fine.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = "ehfls_tune"
ROOT = Path(__file__).resolve().parents[2] / PACKAGE


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def is_ours(module: str) -> bool:
    return module == PACKAGE or module.startswith(PACKAGE + ".")


def imported_module(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """Absolute dotted name of the module a ``from ... import`` reads."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def private_uses(path: Path) -> list[str]:
    """``file:line: what`` for every private name of another ehfls_tune module used in ``path``."""
    module = module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    where = path.relative_to(ROOT.parent)
    found: list[str] = []
    ours: set[str] = set()  # local names bound to an ehfls_tune module or one of its names
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            source = imported_module(node, module, path.name == "__init__.py")
            if not is_ours(source):
                continue
            for alias in node.names:
                if is_private(alias.name) and source != module:
                    found.append(f"{where}:{node.lineno}: from {source} import {alias.name}")
                ours.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if is_ours(alias.name):
                    ours.add(alias.asname or alias.name.split(".")[0])
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and is_private(node.attr):
            base, chain = node.value, []
            while isinstance(base, ast.Attribute):
                chain.append(base.attr)
                base = base.value
            if isinstance(base, ast.Name) and base.id in ours:
                dotted = ".".join([base.id, *reversed(chain), node.attr])
                found.append(f"{where}:{node.lineno}: {dotted}")
    return found


def all_private_uses() -> list[str]:
    return [hit for path in sorted(ROOT.rglob("*.py")) for hit in private_uses(path)]


def test_no_private_names_across_modules():
    hits = all_private_uses()
    assert not hits, "private names used across ehfls_tune modules (make them public):\n" + "\n".join(hits)


def test_the_check_sees_both_kinds(tmp_path, monkeypatch):
    """The walker flags ``from .x import _y`` and ``mod._y`` (and ignores own privates, self)."""
    pkg = tmp_path / PACKAGE / "sub"
    pkg.mkdir(parents=True)
    (tmp_path / PACKAGE / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    probe = pkg / "probe.py"
    probe.write_text(
        "from .other import _hidden, shown\n"
        "from ..sub import other\n"
        "import numpy as np\n"
        "def _mine(self):\n"
        "    return other._peek, self._x, np._NoValue, _mine, shown._y\n"
    )
    monkeypatch.setitem(globals(), "ROOT", tmp_path / PACKAGE)
    hits = private_uses(probe)
    assert hits == [
        "ehfls_tune/sub/probe.py:1: from ehfls_tune.sub.other import _hidden",
        "ehfls_tune/sub/probe.py:5: other._peek",
        "ehfls_tune/sub/probe.py:5: shown._y",
    ]


def bound_names(tree: ast.Module) -> set[str]:
    """Names bound at module level: definitions, assignments, imports (also inside a
    top-level ``if``/``try``)."""
    out: set[str] = set()

    def visit(statements: list[ast.stmt]) -> None:
        for s in statements:
            if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                out.add(s.name)
            elif isinstance(s, ast.Assign):
                out.update(n.id for t in s.targets for n in ast.walk(t) if isinstance(n, ast.Name))
            elif isinstance(s, (ast.AnnAssign, ast.AugAssign)) and isinstance(s.target, ast.Name):
                out.add(s.target.id)
            elif isinstance(s, (ast.Import, ast.ImportFrom)):
                out.update((a.asname or a.name).split(".")[0] for a in s.names)
            elif isinstance(s, (ast.If, ast.Try, ast.With)):
                visit(s.body)
                visit(getattr(s, "orelse", []))
                for handler in getattr(s, "handlers", []):
                    visit(handler.body)
                visit(getattr(s, "finalbody", []))

    visit(tree.body)
    return out


def declared_all(tree: ast.Module) -> list[str] | None:
    """The literal ``__all__`` list of a module (None if it has none)."""
    for s in tree.body:
        targets = (
            s.targets if isinstance(s, ast.Assign) else [s.target] if isinstance(s, ast.AnnAssign) else []
        )
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return list(ast.literal_eval(s.value))
    return None


def all_problems(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    where = path.relative_to(ROOT.parent)
    names = declared_all(tree)
    if names is None:
        return [f"{where}: no __all__"]
    bound = bound_names(tree)
    problems = [
        f"{where}: __all__ lists {n!r}, which the module does not define" for n in names if n not in bound
    ]
    problems += [
        f"{where}: __all__ lists {n!r} twice" for n in sorted({n for n in names if names.count(n) > 1})
    ]
    problems += [f"{where}: __all__ lists the private {n!r}" for n in names if is_private(n)]
    return problems


def test_every_module_lists_its_public_names():
    problems = [p for path in sorted(ROOT.rglob("*.py")) for p in all_problems(path)]
    assert not problems, "\n".join(problems)


def test_the_all_check_sees_missing_and_wrong_names(tmp_path, monkeypatch):
    monkeypatch.setitem(globals(), "ROOT", tmp_path / PACKAGE)
    (tmp_path / PACKAGE).mkdir()
    bare = tmp_path / PACKAGE / "bare.py"
    bare.write_text("def f():\n    pass\n")
    wrong = tmp_path / PACKAGE / "wrong.py"
    wrong.write_text(
        "from math import pi\n__all__ = ['pi', 'f', 'gone', 'f', '_g']\ndef f(): pass\ndef _g(): pass\n"
    )
    assert all_problems(bare) == ["ehfls_tune/bare.py: no __all__"]
    assert all_problems(wrong) == [
        "ehfls_tune/wrong.py: __all__ lists 'gone', which the module does not define",
        "ehfls_tune/wrong.py: __all__ lists 'f' twice",
        "ehfls_tune/wrong.py: __all__ lists the private '_g'",
    ]
