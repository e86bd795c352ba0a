"""The import graph follows the data flow of the README (docs/architecture.md).

Packages are layered; a package may import only packages of lower layers (data flows one way:
perception inputs -> safety supervisor -> behaviors -> task generators -> kinematic control ->
robot, the loop composing them, the simulation and the tools on top). Imports inside
functions count too, so a function-local import cannot hide a cycle. What the one-loop
refactor has not removed yet is listed in ``KNOWN_LAYER_DEBT`` / ``KNOWN_CYCLES`` with the
reason; the test fails on any new violation, and also when a listed one is gone (so the lists
stay true).
"""

import ast
import pathlib

import coexistence

ROOT = pathlib.Path(coexistence.__file__).parent

LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"errors", "data"}),
    frozenset({"world"}),
    frozenset({"gait"}),
    frozenset({"robots"}),
    frozenset({"safety"}),
    frozenset({"perception"}),
    frozenset({"behaviors"}),
    frozenset({"manipulation"}),
    frozenset({"control"}),
    frozenset({"framework"}),
    frozenset({"plants"}),
    frozenset({"viz"}),
    frozenset({"sim"}),
    frozenset({"export", "campaigns"}),
    frozenset({"cli", "__init__"}),
)

KNOWN_LAYER_DEBT: frozenset[tuple[str, str]] = frozenset()

KNOWN_CYCLES: frozenset[frozenset[str]] = frozenset()


def _modules() -> dict[str, pathlib.Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        if rel.parts[0] == "data":
            continue  # package data (shipped benchmark scripts), not library code
        parts = rel.parts[:-1] if rel.parts[-1] == "__init__" else rel.parts
        out[".".join(parts) or "__init__"] = path
    return out


def _imports(path: pathlib.Path) -> set[str]:
    """Every coexistence module ``path`` imports, at any depth (functions included)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module.startswith("coexistence."):
                found.add(node.module.removeprefix("coexistence."))
        elif isinstance(node, ast.Import):
            found |= {
                a.name.removeprefix("coexistence.")
                for a in node.names
                if a.name.startswith("coexistence.")
            }
    return found


def _layer(package: str) -> int:
    for i, layer in enumerate(LAYERS):
        if package in layer:
            return i
    raise AssertionError(f"package {package!r} has no layer in LAYERS: add it")


def test_every_package_has_a_layer():
    packages = {name.split(".")[0] for name in _modules()}
    for package in packages:
        _layer(package)


def test_no_package_imports_a_downstream_one():
    found = set()
    for name, path in _modules().items():
        here = name.split(".")[0]
        for target in _imports(path):
            there = target.split(".")[0]
            if there != here and _layer(there) > _layer(here):
                found.add((here, there))
    new = found - KNOWN_LAYER_DEBT
    assert not new, f"imports against the data flow: {sorted(new)}"
    gone = KNOWN_LAYER_DEBT - found
    assert not gone, f"fixed, remove from KNOWN_LAYER_DEBT: {sorted(gone)}"


def _cycles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[frozenset[str]] = []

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
            component = set()
            while True:
                w = stack.pop()
                on.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        targets = set()
        for target in _imports(path):
            # "from coexistence.x import y" may name a submodule x.y or a name in x
            targets.add(target if target in modules else target.rsplit(".", 1)[0])
        graph[name] = {t for t in targets if t in modules and t != name}
    cycles = set(_cycles(graph))
    new = cycles - KNOWN_CYCLES
    assert not new, f"import cycles: {[sorted(c) for c in new]}"
    gone = KNOWN_CYCLES - cycles
    assert not gone, f"fixed, remove from KNOWN_CYCLES: {[sorted(c) for c in gone]}"


def test_the_cycle_detector_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset({"a", "b", "c"})]
