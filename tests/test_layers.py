"""The house in layers: every import inside the package points down (or within its unit).

The layers, bottom to top, are listed in :data:`LAYERS` (``docs/architecture.md`` draws
them, ``docs/scripts/architecture_picture.py`` from this very table). Every ``import`` and
``from ... import`` in ``python/pgcad`` is read from the source (those inside functions
too; only ``if TYPE_CHECKING:`` blocks are left out) and must go to a module of the same
layer or one below. Between units (top-level modules and subpackages) there is no loop,
whatever the layers. No ``_private`` name is imported from another module.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "pgcad"

#: Bottom to top: (layer name, the units in it). A unit is a module or subpackage
#: path below ``pgcad``; the longest matching prefix decides a module's layer.
LAYERS: list[tuple[str, list[str]]] = [
    (
        "primitives",
        [
            "errors",
            "shapetype",
            "vector",
            "transform",
            "colors",
            "_arrays",
            "_core",
            "data",
            "heap",
            "blas",
        ],
    ),
    ("storage", ["labels", "material", "model"]),
    (
        "array services",
        [
            "geometry",
            "shell_edges",
            "validation",
            "validation_batch",
            "measure",
            "mesh",
            "scope",
            "spatial",
            "crs",
            "uvs",
            "textures",
            "instancing",
        ],
    ),
    ("handles", ["topology", "shapelist", "query"]),
    ("construction", ["build", "copying", "ops", "roofs", "assets", "grammar"]),
    ("interchange", ["io"]),
    ("applications", ["city", "viewer", "testing", "scale"]),
    ("cli", ["cli", "__main__"]),
]


class Import(NamedTuple):
    source: str  # importing module, dotted below pgcad ("io.osm")
    target: str  # imported module or name, dotted below pgcad
    names: tuple[str, ...]  # names taken by ``from target import ...``
    line: int


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(p for p in parts if p != "__init__")


def layer_of(module: str) -> int | None:
    """Index into :data:`LAYERS` of a dotted module path (``None``: the package facade)."""
    parts = module.split(".")
    best: tuple[int, int] | None = None
    for i, (_, units) in enumerate(LAYERS):
        for unit in units:
            u = unit.split(".")
            if parts[: len(u)] == u and (best is None or len(u) > best[1]):
                best = (i, len(u))
    return None if best is None else best[0]


def unit_of(module: str) -> str:
    return module.split(".")[0]


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    return skip


def package_imports() -> Iterator[Import]:
    """Every pgcad-internal import of the package, lazy ones included."""
    for path in sorted(PACKAGE.rglob("*.py")):
        source = module_name(path)
        if not source:
            continue  # the facade pgcad/__init__.py re-exports every layer
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _type_checking_nodes(tree)
        package = source if path.name == "__init__.py" else source.rpartition(".")[0]
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".") if package else []
                    base = base[: len(base) - node.level + 1]
                    target = ".".join([*base, *([node.module] if node.module else [])])
                elif node.module == "pgcad":
                    for a in node.names:
                        yield Import(source, a.name, (), node.lineno)
                    continue
                elif node.module and node.module.startswith("pgcad."):
                    target = node.module[len("pgcad.") :]
                else:
                    continue
                yield Import(source, target, tuple(a.name for a in node.names), node.lineno)
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("pgcad."):
                        yield Import(source, a.name[len("pgcad.") :], (), node.lineno)


def upward_imports() -> list[str]:
    bad = []
    for imp in package_imports():
        lo, lt = layer_of(imp.source), layer_of(imp.target)
        if lo is not None and lt is not None and lt > lo:
            bad.append(
                f"pgcad.{imp.source} ({LAYERS[lo][0]}) imports pgcad.{imp.target} "
                f"({LAYERS[lt][0]}), line {imp.line}"
            )
    return bad


def unit_graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for imp in package_imports():
        a, b = unit_of(imp.source), unit_of(imp.target)
        if a != b:
            graph.setdefault(a, set()).add(b)
    return graph


def unit_cycles() -> list[list[str]]:
    """Strongly connected groups of more than one unit (Tarjan)."""
    graph = unit_graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_layer() -> None:
    missing = sorted(
        {module_name(p) for p in PACKAGE.rglob("*.py")}
        - {""}
        - {m for m in (module_name(p) for p in PACKAGE.rglob("*.py")) if layer_of(m) is not None}
    )
    assert not missing, f"modules in no layer (add them to LAYERS): {missing}"


def test_imports_point_down() -> None:
    bad = upward_imports()
    assert not bad, "imports pointing up a layer:\n" + "\n".join(bad)


def test_no_loop_between_units() -> None:
    cycles = unit_cycles()
    assert not cycles, f"import loops between units: {cycles}"


def test_no_private_name_crosses_modules() -> None:
    bad = [
        f"pgcad.{imp.source} imports {name} from pgcad.{imp.target}, line {imp.line}"
        for imp in package_imports()
        for name in imp.names
        if name.startswith("_") and not name.startswith("__") and imp.target != "_core"
    ]
    assert not bad, "private names imported across modules:\n" + "\n".join(bad)


def test_modules_stay_small() -> None:
    big = [
        f"{p.relative_to(PACKAGE)}: {n} lines"
        for p in sorted(PACKAGE.rglob("*.py"))
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > 800
    ]
    assert not big, "modules over 800 lines:\n" + "\n".join(big)
