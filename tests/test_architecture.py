"""Architecture rules over the import graph (module-level and function-level imports alike).

* no import cycles between modules;
* no module imports another module's private (``_x``) name;
* ``coop_common`` imports neither robot package; ``uav_ugv`` imports nothing from ``aslb_coop``
  and ``aslb_coop`` nothing from ``uav_ugv`` except in its CLI (the demo glue);
* ``--help`` of both CLIs loads neither Pinocchio nor CasADi.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("coop_common", "aslb_coop", "uav_ugv")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _owner(name: str) -> str:
    """The module ``name`` lives in (``name`` may be ``module.attribute``)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name


def _imports(module: str) -> list[tuple[str, str]]:
    """(imported module, imported name or "") of every import statement of ``module``."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            if base.split(".")[0] in PACKAGES:
                out += [(base, a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            out += [(a.name, "") for a in node.names if a.name.split(".")[0] in PACKAGES]
    return out


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        for base, name in _imports(m):
            target = f"{base}.{name}" if f"{base}.{name}" in MODULES else _owner(base)
            if target and target != m:
                graph[m].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_graph_sees_function_level_imports():
    # the walk command imports the planner inside ``run``: the graph must see it
    assert "aslb_coop.walking.walk" in _graph()["aslb_coop.cli.walk"]


def test_no_import_cycles():
    assert _cycles(_graph()) == []


def test_a_cycle_is_detected():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_private_names_across_modules():
    bad = [(m, base, name) for m in MODULES for base, name in _imports(m)
           if name.startswith("_") and not name.startswith("__")
           and f"{base}.{name}" not in MODULES and _owner(base) != m]
    assert bad == []


def test_no_private_attributes_of_imported_modules():
    """``kin._x`` where ``kin`` is an imported project module (or a name imported from one)."""
    bad = []
    for m, path in MODULES.items():
        tree = ast.parse(path.read_text())
        aliases = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in PACKAGES:
                aliases |= {a.asname or a.name for a in node.names}
            elif isinstance(node, ast.Import):
                aliases |= {(a.asname or a.name).split(".")[0] for a in node.names
                            if a.name.split(".")[0] in PACKAGES}
        bad += [(m, node.value.id, node.attr) for node in ast.walk(tree)
                if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")]
    assert bad == []


def test_package_boundaries():
    graph = _graph()
    bad = []
    for m, targets in graph.items():
        for t in targets:
            if m.startswith("coop_common") and not t.startswith("coop_common"):
                bad.append((m, t))
            if m.startswith("uav_ugv") and t.startswith("aslb_coop"):
                bad.append((m, t))
            if (m.startswith("aslb_coop") and t.startswith("uav_ugv")
                    and not m.startswith("aslb_coop.cli")):
                bad.append((m, t))
    assert bad == []


@pytest.mark.slow
@pytest.mark.parametrize("package", ["aslb_coop", "uav_ugv"])
def test_help_loads_no_heavy_library(package):
    code = (f"import sys\nfrom {package}.__main__ import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('pinocchio', 'casadi', 'proxsuite') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "[]"
