"""The import layers of ehfls_tune (docs/design.md, "Layers"): a module imports only from its
own layer or lower ones, never upward; peers of one layer never import each other in a circle.

Every module is read with ``ast`` (nothing is imported): module-level and function-level
imports, relative and absolute.  A new top-level module or subpackage must be placed in
:data:`LAYERS` first, a new module or subpackage of tuning in :data:`ROOMS`.  No package or
subpackage holds an import cycle: its modules and subpackages never import each other in a
circle (:func:`package_cycles`).
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

PACKAGE = "ehfls_tune"
ROOT = Path(__file__).resolve().parents[2] / PACKAGE

#: low → high; the units of one layer are peers.  A unit is a top-level module or
#: subpackage of ehfls_tune ("__init__": the package itself, i.e. ``__version__``)
LAYERS: list[tuple[str, ...]] = [
    ("__init__", "errors", "registry", "safe_io", "schema"),  # base utilities usable by everyone
    ("model",),  # parameters, plant equations, scenarios, paper data
    ("control",),  # gain spaces and controller laws
    ("sim",),  # the batched engine, simulate()
    ("stability", "calibration", "codegen"),  # certificates; plant identification; C code of a law
    ("tuning",),  # study files, problem, searches, reading results, choosing a trial
    ("rig", "report"),  # gain files, export, check; figures, paper comparison
    ("api", "app", "cli", "__main__"),  # public API; writing results, HTML report, commands
]
RANK = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}

#: the rooms of a package, low → high (docs/design.md, "Rooms of tuning"): a room — a module
#: or subpackage of the package — imports only from its own room or lower ones
ROOMS: dict[str, list[tuple[str, ...]]] = {
    "ehfls_tune.tuning": [
        ("__init__", "search_registry"),  # the registered searches (names the study file may use)
        ("spec",),  # the study file: models, checks, labels, names
        ("problem",),  # search space, constraints, the batched problem, the Dask cluster
        ("store",),  # the Optuna storage, trial records, writer lock, the folder as evidence
        ("results",),  # reading, choosing, showing; the evidence checked
        ("search",),  # the searches, the study opened with its sampler, the runner
    ],
}


@cache
def module_names() -> frozenset[str]:
    """Dotted names of every module and package of ehfls_tune."""
    return frozenset(module_name(p) for p in ROOT.rglob("*.py"))


def module_name(path: Path) -> str:
    """Dotted name of a source file of the package (``ehfls_tune.tuning.results``)."""
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def unit_of(module: str) -> str:
    """The layer unit of a dotted module name of the package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def imported_modules(
    path: Path, module: str | None = None, within: str | None = PACKAGE
) -> list[tuple[int, str, str]]:
    """(line, imported module, import statement) of every import in ``path`` of a module of
    ``within`` (None: of any package) (``module``: the file's dotted name, by default from its
    place in the package)."""
    source = path.read_text(encoding="utf-8")
    tree = ast.parse(source, str(path))
    here = (module or module_name(path)).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                base_name = ".".join(base + ([node.module] if node.module else []))
            else:
                base_name = node.module or ""
            # ``from . import x`` / ``from ..store import x``: x may itself be a module
            targets = [
                f"{base_name}.{a.name}"
                if not node.module or f"{base_name}.{a.name}" in module_names()
                else base_name
                for a in node.names
            ]
        else:
            continue
        text = ast.get_source_segment(source, node) or ast.dump(node)
        out += [
            (node.lineno, t, " ".join(text.split()))
            for t in targets
            if within is None or t == within or t.startswith(within + ".")
        ]
    return out


@cache
def top_level_units() -> frozenset[str]:
    """Top-level modules and subpackages (folders holding Python files) of the package."""
    units = {p.stem for p in ROOT.glob("*.py")}
    units |= {p.name for p in ROOT.iterdir() if p.is_dir() and any(p.rglob("*.py"))}
    return frozenset(units)


def resolve_unit(target: str) -> str:
    """The unit an imported name belongs to; ``ehfls_tune.__version__`` is the package itself."""
    unit = unit_of(target)
    return unit if unit in top_level_units() else "__init__"


def package_imports() -> list[tuple[Path, int, str, str, str, str]]:
    """(file, line, statement, importing unit, imported unit, imported module) over the package."""
    rows = []
    for path in sorted(ROOT.rglob("*.py")):
        src = unit_of(module_name(path))
        for line, target, text in imported_modules(path):
            rows.append((path, line, text, src, resolve_unit(target), target))
    return rows


def upward_imports() -> list[str]:
    """One line per import from a higher layer: file:line, the statement, the two layers."""
    bad = []
    for path, line, text, src, dst, target in package_imports():
        if src in RANK and dst in RANK and RANK[dst] > RANK[src]:
            bad.append(
                f"{path.relative_to(ROOT.parent)}:{line}: `{text}` — {src} (layer {RANK[src]}) "
                f"imports {target} ({dst}, layer {RANK[dst]})"
            )
    return bad


def test_every_top_level_unit_has_a_layer():
    unknown = sorted(top_level_units() - set(RANK))
    assert not unknown, (
        f"ehfls_tune/{', ehfls_tune/'.join(unknown)}: not in the layer table; place it in "
        "LAYERS of tests/project/test_layers.py and in docs/design.md (Layers)"
    )
    stale = sorted(set(RANK) - top_level_units() - {"__init__"})
    assert not stale, f"LAYERS names {', '.join(stale)}, which ehfls_tune no longer has"


def test_no_upward_import():
    bad = upward_imports()
    assert not bad, f"{len(bad)} upward import(s):\n" + "\n".join(bad)


def test_no_circle_between_peers():
    """Peers of one layer may import each other, but never both ways round (directly or
    through other peers)."""
    edges: dict[str, set[str]] = {}
    for _, _, _, src, dst, _ in package_imports():
        if src != dst and RANK.get(src) == RANK.get(dst) is not None:
            edges.setdefault(src, set()).add(dst)

    def reaches(a: str, b: str, seen: set[str]) -> bool:
        return any(n == b or (n not in seen and reaches(n, b, seen | {n})) for n in edges.get(a, ()))

    circles = sorted(f"{a} → {b} → … → {a}" for a in edges for b in edges[a] if reaches(b, a, {b}))
    assert not circles, "peers importing each other in a circle: " + "; ".join(circles)


def packages() -> list[str]:
    """ehfls_tune and every subpackage (a folder with ``__init__.py``), dotted."""
    return sorted(module_name(p) for p in ROOT.rglob("__init__.py"))


def children(package: str) -> frozenset[str]:
    """The modules and subpackages directly in ``package`` (not ``__init__``)."""
    folder = ROOT.parent.joinpath(*package.split("."))
    out = {p.stem for p in folder.glob("*.py") if p.stem != "__init__"}
    return frozenset(out | {p.name for p in folder.iterdir() if (p / "__init__.py").is_file()})


def child_of(package: str, module: str) -> str | None:
    """The child of ``package`` that ``module`` is or lies in (``__init__``: the package
    itself, or a name it defines); None for a module outside the package."""
    if module != package and not module.startswith(package + "."):
        return None
    head = module[len(package) + 1 :].split(".")[0]
    return head if head in children(package) else "__init__"


def child_imports(package: str) -> list[tuple[str, str, str]]:
    """(importing child, imported child, ``file:line: statement``) of every import between two
    children of ``package``, module- and function-level."""
    rows = []
    for path in sorted(ROOT.parent.joinpath(*package.split(".")).rglob("*.py")):
        src = child_of(package, module_name(path))
        for line, target, text in imported_modules(path):
            dst = child_of(package, target)
            if src is not None and dst is not None and dst != src:
                rows.append((src, dst, f"{path.relative_to(ROOT.parent)}:{line}: `{text}`"))
    return rows


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(set(edges) | {w for ws in edges.values() for w in ws}):
        if v not in index:
            visit(v)
    return sorted(out)


def package_cycles(package: str) -> list[str]:
    """One line per import cycle between the children of ``package``, with the imports that
    close it."""
    rows = child_imports(package)
    edges: dict[str, set[str]] = {}
    for src, dst, _ in rows:
        edges.setdefault(src, set()).add(dst)
    out = []
    for component in cycles(edges):
        inside = [where for src, dst, where in rows if src in component and dst in component]
        out.append(
            f"{package}: {', '.join(component)} import each other in a circle:\n  " + "\n  ".join(inside)
        )
    return out


def test_no_import_cycle_inside_any_package():
    """Every package and subpackage: its modules and subpackages never import each other in a
    circle (directly or through others; function-level imports count)."""
    bad = [line for package in packages() for line in package_cycles(package)]
    assert not bad, f"{len(bad)} import cycle(s):\n" + "\n".join(bad)


def test_every_room_is_placed():
    for package, rooms in ROOMS.items():
        placed = {unit for room in rooms for unit in room}
        unknown = sorted(children(package) - placed)
        assert not unknown, (
            f"{package}: {', '.join(unknown)} not in its rooms; place it in ROOMS of "
            "tests/project/test_layers.py and in docs/design.md"
        )
        stale = sorted(placed - children(package) - {"__init__"})
        assert not stale, f"ROOMS of {package} names {', '.join(stale)}, which it no longer has"


def test_no_import_into_a_higher_room():
    bad = []
    for package, rooms in ROOMS.items():
        rank = {unit: i for i, room in enumerate(rooms) for unit in room}
        for src, dst, where in child_imports(package):
            if rank.get(dst, -1) > rank.get(src, len(rooms)):
                bad.append(f"{where} — {src} (room {rank[src]}) imports {dst} (room {rank[dst]})")
    assert not bad, f"{len(bad)} import(s) into a higher room:\n" + "\n".join(bad)


#: the libraries of the trial storage: only the store room imports them (docs/design.md)
STORAGE_LIBRARIES = ("sqlalchemy", "optuna.storages")


def storage_imports_outside_the_store() -> list[str]:
    """``file:line: statement`` of every import of a storage library outside tuning/store."""
    store = ROOT / "tuning" / "store"
    return [
        f"{path.relative_to(ROOT.parent)}:{line}: `{text}`"
        for path in sorted(ROOT.rglob("*.py"))
        if store not in path.parents
        for line, target, text in imported_modules(path, within=None)
        if any(target == lib or target.startswith(lib + ".") for lib in STORAGE_LIBRARIES)
    ]


def test_only_the_store_imports_the_storage_libraries():
    store = ROOT / "tuning" / "store" / "storage.py"
    assert any(
        t.startswith("sqlalchemy") for _, t, _ in imported_modules(store, within=None)
    )  # the walk sees them
    bad = storage_imports_outside_the_store()
    assert not bad, "storage libraries imported outside tuning/store:\n" + "\n".join(bad)


def test_the_cycle_finder_finds_cycles():
    """The finder itself: a circle of three and a two-way import are found, a chain is not."""
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"f"}, "f": {"e"}, "g": {"a"}}
    assert cycles(edges) == [["a", "b", "c"], ["e", "f"]]
    assert cycles({"a": {"b"}, "b": {"c"}}) == []


def test_the_walk_sees_every_kind_of_import(tmp_path):
    """The scanner itself: module- and function-level, relative and absolute imports resolve."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "from ..safe_io import atomic_write_text\n"
        "import ehfls_tune.sim.engine as engine\n"
        "def f():\n"
        "    from .gradient import refine_ipopt\n"
        "    from .. import api, __version__\n"
        "    from ehfls_tune.rig.export import export\n"
        "    from .store import writer_lock\n",
        encoding="utf-8",
    )
    found = {(line, target) for line, target, _ in imported_modules(probe, "ehfls_tune.tuning.probe")}
    assert found == {
        (1, "ehfls_tune.safe_io"),
        (2, "ehfls_tune.sim.engine"),
        (4, "ehfls_tune.tuning.gradient"),
        (5, "ehfls_tune.api"),
        (5, "ehfls_tune.__version__"),
        (6, "ehfls_tune.rig.export"),
        (7, "ehfls_tune.tuning.store.writer_lock"),
    }
    assert [resolve_unit(t) for t in ("ehfls_tune.api", "ehfls_tune.__version__")] == ["api", "__init__"]
