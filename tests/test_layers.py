"""Imports point one way (docs/architecture.md is the one statement of the layers; this test reads it).

Every module's imports are read from its source (AST, also imports inside functions); a module must be
listed in the layer table and may import only modules of its own or a lower layer. Modules outside the
Exudyn layer import and work with Exudyn blocked.
"""
import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("wind", "vehicles", "assessment")
EXUDYN_LAYER = 3


def layer_table(text=None):
    """{module name or 'pkg.*' pattern: layer} from the table in docs/architecture.md."""
    text = text if text is not None else (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    table = {}
    for line in text.splitlines():
        m = re.match(r"\|\s*(\d+)\s*\|[^|]*\|(.*)\|\s*$", line)
        if m:
            for name in re.findall(r"`([\w.*]+)`", m.group(2)):
                table[name] = int(m.group(1))
    return table


def layer_of(module, table):
    if module in table:
        return table[module]
    parts = module.split(".")
    for n in range(len(parts) - 1, 0, -1):
        pattern = ".".join(parts[:n]) + ".*"
        if pattern in table:
            return table[pattern]
    return None


def project_modules():
    """{module name: path} of every module of the packages and the script."""
    modules = {"run_cwc": ROOT / "run_cwc.py"}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            name = ".".join(rel.parts)
            modules[name[:-len(".__init__")] if name.endswith(".__init__") else name] = path
    return modules


def imports_of(path, module):
    """Names of the project modules (and 'exudyn') imported anywhere in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative import
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module
            names = [prefix] + [f"{prefix}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top in PACKAGES or top == "run_cwc" or top == "exudyn":
                found.add(name)
    return found


def resolve(name, modules):
    """The project module an imported name refers to (a module, or the module holding the name)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def violations(modules, table):
    out = []
    for module, path in modules.items():
        own = layer_of(module, table)
        if own is None:
            out.append(f"{module}: not listed in the layer table of docs/architecture.md")
            continue
        names = imports_of(path, module)
        if any(n.split(".")[0] == "exudyn" for n in names) and own != EXUDYN_LAYER:
            out.append(f"{module} (layer {own}) imports exudyn; only layer {EXUDYN_LAYER} may")
        targets = {resolve(n, modules) for n in names if n.split(".")[0] != "exudyn"} - {None}
        for target in sorted(targets):
            other = layer_of(target, table)
            if other is not None and other > own:
                out.append(f"{module} (layer {own}) imports {target} (layer {other})")
    return out


def test_every_import_points_down():
    table = layer_table()
    assert len(set(table.values())) == 11
    assert violations(project_modules(), table) == []


def test_a_planted_wrong_way_import_is_found(tmp_path):
    modules = project_modules()
    planted = tmp_path / "unloading.py"
    source = (ROOT / "assessment" / "criterion" / "unloading.py").read_text()
    planted.write_text(source + "\nfrom assessment.runs.cwc import CWCResult\n")
    modules["assessment.criterion.unloading"] = planted
    found = violations(modules, layer_table())
    assert found == ["assessment.criterion.unloading (layer 4) imports assessment.runs.cwc (layer 8)"]


def test_an_unlisted_module_is_found():
    table = layer_table()
    table.pop("vehicles.loading")
    assert "vehicles.loading: not listed in the layer table of docs/architecture.md" in violations(
        project_modules(), table)


def test_exudyn_outside_its_layer_is_found(tmp_path):
    modules = project_modules()
    planted = tmp_path / "search.py"
    planted.write_text("import exudyn\n")
    modules["assessment.search.roots"] = planted
    assert violations(modules, layer_table()) == ["assessment.search.roots (layer 7) imports exudyn; only layer 3 may"]


BLOCKED = """
import sys
sys.modules["exudyn"] = None
import importlib
for name in {names!r}:
    importlib.import_module(name)
import assessment.search.roots
res = assessment.search.roots.critical_wind_speed(lambda u: 0.9 * (u / 33.0) ** 2)
assert res.ok and abs(res.wind_speed_ms - 33.0) < 0.01
try:
    import vehicles.exudyn_case
except ImportError:
    print("blocked-ok")
"""


def test_modules_outside_the_exudyn_layer_import_with_exudyn_blocked():
    table = layer_table()
    names = [m for m in project_modules() if layer_of(m, table) != EXUDYN_LAYER and m != "run_cwc"]
    out = subprocess.run([sys.executable, "-c", BLOCKED.format(names=names)], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "blocked-ok" in out.stdout  # the block is real: the Exudyn layer does fail to import


def import_circles(modules):
    """The groups of project modules that import each other in a circle (strongly connected components of the
    import graph, every import counted: module level, inside functions and under TYPE_CHECKING)."""
    graph = {name: {resolve(i, modules) for i in imports_of(path, name)} - {None, name}
             for name, path in modules.items()}
    order, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):
        order[v] = low[v] = len(order)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in order:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], order[w])
        if low[v] == order[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                circles.append(sorted(group))

    for v in sorted(graph):
        if v not in order:
            visit(v)
    return circles


def test_no_import_circle():
    assert import_circles(project_modules()) == []


def test_a_planted_import_circle_is_found(tmp_path):
    modules = project_modules()
    planted = tmp_path / "filtering.py"
    source = (ROOT / "assessment" / "criterion" / "filtering.py").read_text()
    planted.write_text(source + "\n\ndef _later():\n    from assessment.criterion.unloading import gear_unloading\n")
    modules["assessment.criterion.filtering"] = planted
    unloading = tmp_path / "unloading.py"
    unloading.write_text((ROOT / "assessment" / "criterion" / "unloading.py").read_text()
                         + "\nfrom assessment.criterion.filtering import lowpass\n")
    modules["assessment.criterion.unloading"] = unloading
    assert import_circles(modules) == [["assessment.criterion.filtering", "assessment.criterion.unloading"]]
