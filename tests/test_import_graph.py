"""The import graph (read with ast, imports inside functions included) keeps its layers."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "graspsim"


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in ROOT.rglob("*.py")}
#: the physics engines' own packages: each is imported by one module of its engine only
ENGINE_PACKAGES = ("pybullet", "pybullet_data", "mujoco")
#: the PyBullet engine: its door to pybullet (the only importer) and its World
PYBULLET_ENGINE = {"graspsim.sim.bullet", "graspsim.sim.world"}
#: the PyBullet-only tools (the tiny renderer, the URDF inspector, the friction rig, V-HACD):
#: they call named operations of graspsim.sim.bullet, never the pybullet module itself
PYBULLET_TOOLS = {"graspsim.sim.render", "graspsim.sim.inspect", "graspsim.sim.pinch_rig",
                  "graspsim.sim.decompose"}


def _imports(name: str, path: Path) -> set[str]:
    """Every module name ``name`` imports (resolved to the longest known graspsim module)."""
    out: set[str] = set()
    is_pkg = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = name.split(".") if is_pkg else name.split(".")[:-1]
                pkg = pkg[: len(pkg) - (node.level - 1)]
                base = ".".join(pkg + ([base] if base else []))
            targets = [f"{base}.{a.name}" for a in node.names] + [base]
        for target in targets:
            while target and target not in MODULES and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in MODULES or target.split(".")[0] in ENGINE_PACKAGES:
                out.add(target)
    out.discard(name)
    return out


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _inside(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def test_the_graph_sees_the_whole_package():
    assert len(MODULES) > 60
    assert "graspsim.sim.engine" in GRAPH["graspsim.sim.trial"]


def test_no_import_cycles():
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in GRAPH or _inside(v, w):  # a package's own __init__ is not a cycle
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert cycles == []


def _pybullet_takers() -> set[str]:
    """Modules that take the pybullet module object (or pybullet_data) out of
    graspsim.sim.bullet, by ``from ... import pybullet`` or ``bullet.pybullet``."""
    names = {"pybullet", "pybullet_data"}
    out = set()
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.ImportFrom) and (node.module or "").endswith("bullet")
                    and any(a.name in names for a in node.names)):
                out.add(name)
            elif (isinstance(node, ast.Attribute) and node.attr in names
                  and isinstance(node.value, ast.Name) and node.value.id == "bullet"):
                out.add(name)
    return out


def test_only_the_pybullet_engine_imports_pybullet():
    importers = {m for m, deps in GRAPH.items() if any(d.startswith("pybullet") for d in deps)}
    assert importers == {"graspsim.sim.bullet"}
    takers = {m for m, deps in GRAPH.items() if "graspsim.sim.bullet" in deps}
    assert takers and takers <= PYBULLET_ENGINE | PYBULLET_TOOLS
    # the tools ask the engine's door for named operations; only the World holds the module
    assert _pybullet_takers() == {"graspsim.sim.world"}


def test_only_the_mujoco_engine_imports_mujoco():
    importers = {m for m, deps in GRAPH.items() if any(d.startswith("mujoco") for d in deps)}
    assert importers == {"graspsim.sim.mujoco_world"}


def test_engine_neutral_sim_modules_import_no_engine():
    engines = PYBULLET_ENGINE | PYBULLET_TOOLS | {"graspsim.sim.mujoco_world"}
    neutral = ("graspsim.sim.trial", "graspsim.sim.control", "graspsim.sim.grip",
               "graspsim.sim.disturbance", "graspsim.sim.search", "graspsim.sim.engine")
    assert {(m, d) for m in neutral for d in GRAPH[m] if d in engines} == set()


@pytest.mark.parametrize("package", ["graspsim.model"])
def test_model_imports_nothing_above_it(package):
    allowed = ("graspsim.model", "graspsim.errors", "graspsim.types")
    bad = {(m, d) for m, deps in GRAPH.items() if _inside(m, package)
           for d in deps if d.startswith("graspsim") and not any(_inside(d, a) for a in allowed)}
    assert bad == set()


def test_log_consumes_events_not_the_session():
    bad = {(m, d) for m, deps in GRAPH.items() if _inside(m, "graspsim.log")
           for d in deps if _inside(d, "graspsim.pipeline")}
    assert bad == set()


def _package(module: str) -> str | None:
    """graspsim.X of a module inside a subpackage (None for graspsim's own modules)."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 2 or module in PACKAGES else None


PACKAGES = {m for m in GRAPH if any(o.startswith(m + ".") for o in GRAPH)}


def test_no_import_cycles_between_packages():
    """Data flows one way between packages too (glove -> ... -> log): no package reaches
    itself through another."""
    edges: dict[str, set[str]] = {}
    for m, deps in GRAPH.items():
        a = _package(m)
        for d in deps:
            b = _package(d) if d in GRAPH else None
            if a and b and a != b:
                edges.setdefault(a, set()).add(b)

    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), [start]
        while todo:
            here = todo.pop()
            for nxt in edges.get(here, ()):
                if nxt == goal:
                    return True
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return False

    assert sorted(p for p in edges if reaches(p, p)) == []


def test_nothing_imports_the_cli_but_main():
    bad = {m for m, deps in GRAPH.items()
           if any(_inside(d, "graspsim.cli") for d in deps)
           and not _inside(m, "graspsim.cli") and m != "graspsim.__main__"}
    assert bad == set()


def test_scene_and_hands_never_import_the_simulator():
    bad = {(m, d) for m, deps in GRAPH.items()
           if _inside(m, "graspsim.scene") or _inside(m, "graspsim.hands")
           or _inside(m, "graspsim.model") or _inside(m, "graspsim.mapping")
           for d in deps if _inside(d, "graspsim.sim")}
    assert bad == set()
