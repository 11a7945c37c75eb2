"""The package's layering, read from its source (ast, nothing imported):
no import cycle between modules, synth/ never imports calib/, the model
classes import no file format, and the facts written once live in one module
each (rotations, atomic writers, shape checks)."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set

import pytest

import conica

PACKAGE = Path(conica.__file__).parent


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, name: str) -> Set[str]:
    """The conica modules that ``path`` (module ``name``) imports at module level
    or inside functions; ``from .x import y`` names module ``x.y`` where that is a module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: Set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("conica"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("conica"):
                continue
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names)
    return out


@pytest.fixture(scope="module")
def graph() -> Dict[str, Set[str]]:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: {m for m in _imports(path, name) if m in modules and m != name} for name, path in modules.items()}


def _cycle(graph: Dict[str, Set[str]]) -> List[str]:
    """One import cycle between modules (a package importing its own
    submodules, as __init__ files do, is not one), or []."""
    state: Dict[str, int] = {}
    stack: List[str] = []

    def visit(m: str) -> List[str]:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if m.startswith(n + "."):  # a submodule's import of its own package runs the package's __init__ first
                continue
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return []

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return []


def test_there_is_no_import_cycle(graph):
    assert _cycle(graph) == []


def test_the_cycle_finder_finds_one():
    assert _cycle({"conica.a": {"conica.b"}, "conica.b": {"conica.c"}, "conica.c": {"conica.a"}}) == [
        "conica.a", "conica.b", "conica.c", "conica.a"]


def test_synth_does_not_import_calib(graph):
    bad = {m: sorted(n for n in deps if n.startswith("conica.calib")) for m, deps in graph.items()
           if m.startswith("conica.synth")}
    assert {m: d for m, d in bad.items() if d} == {}


def test_models_import_no_file_format(graph):
    formats = ("conica.camera_file", "conica.calib", "conica.formats", "conica.synth.truth")
    assert sorted(n for n in graph["conica.models"] if n.startswith(formats)) == []


def _defined_functions() -> Dict[str, List[str]]:
    out: Dict[str, List[str]] = {}
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef):
                out.setdefault(node.name, []).append(_module_name(path))
    return out


@pytest.mark.parametrize("name, home", [
    ("skew", "conica.transforms"), ("rotation_from_rotvec", "conica.transforms"),
    ("rotation_from_quaternion", "conica.transforms"), ("quaternion_from_rotation", "conica.transforms"),
    ("write_bytes_atomic", "conica.atomic"), ("replaced_folder", "conica.atomic"), ("as_batch", "conica.arrays"),
])
def test_each_shared_fact_is_written_once(name, home):
    assert _defined_functions().get(name) == [home]


def test_only_the_atomic_module_renames_into_place():
    """Files and folders reach their final names only through conica.atomic."""
    users = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Attribute) and node.attr in ("replace", "rename", "mkstemp", "mkdtemp")
                    and isinstance(node.value, ast.Name) and node.value.id in ("os", "tempfile")):
                users.append(_module_name(path))
    assert sorted(set(users)) == ["conica.atomic"]
