"""Imports run one way: no module of a lower layer imports a higher one (design.md, "Library architecture").

Every ``pptutor`` module is parsed (``ast``, imports inside functions
included) and each import of another ``pptutor`` package is checked against
:data:`LAYERS`, bottom first. A package may import its own layer and any
layer below. Known violations that their owners are moving are listed in
:data:`KNOWN`; the test fails on any new violation and on a listed one that
has gone (so the list only shrinks).
"""
from __future__ import annotations

import ast
from pathlib import Path

import pptutor

PACKAGE = Path(pptutor.__file__).resolve().parent

#: bottom first; a row may import its own row and the rows before it
LAYERS: list[set[str]] = [
    {"checks", "paths", "stats", "progress"},
    {"geometry"},
    {"objects"},
    {"rl"},
    {"sim"},
    {"hsa"},
    {"grasping"},
    {"perception"},
    {"planning"},
    {"tasks"},
    {"envs"},
    {"agents"},
    {"experiments"},
    {"viz", "grading", "book", "__init__", "__main__", "_graded"},  # _graded: made by the grading sandbox
]

#: (importing package, imported package) pairs waiting for their owners to move code; see each comment
KNOWN: dict[tuple[str, str], str] = {}


def layer_of(package: str) -> int:
    for k, names in enumerate(LAYERS):
        if package in names:
            return k
    raise KeyError(package)


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1] if len(parts) > 1 else parts
    return ".".join(parts)


def imported_packages(path: Path) -> set[str]:
    """The first component after ``pptutor.`` of every import in the file (``pptutor.sim.camera`` -> sim)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + ([f"{node.module}.{a.name}" for a in node.names] if node.module == "pptutor" else [])
        for name in names:
            parts = name.split(".")
            if parts[0] == "pptutor" and len(parts) > 1:
                out.add(parts[1])
    return out


def own_package(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def violations() -> set[tuple[str, str, str]]:
    """(module, its package, imported package) for every upward import."""
    found = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        own = own_package(path)
        for pkg in imported_packages(path):
            if pkg == own:
                continue
            if layer_of(pkg) > layer_of(own):
                found.add((module_name(path), own, pkg))
    return found


def test_every_package_has_a_layer():
    packages = {own_package(p) for p in PACKAGE.rglob("*.py")}
    missing = [p for p in packages if not any(p in row for row in LAYERS)]
    assert not missing, f"packages without a layer in tests/test_layers.py: {missing}"


def test_no_lower_layer_imports_a_higher_one():
    found = violations()
    new = sorted(v for v in found if (v[1], v[2]) not in KNOWN)
    assert not new, "lower layer imports a higher one: " + "; ".join(f"{m} imports pptutor.{p}" for m, _, p in new)
    gone = sorted(set(KNOWN) - {(own, pkg) for _, own, pkg in found})
    assert not gone, f"fixed, remove from KNOWN: {gone}"


def test_the_checker_sees_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from pptutor.viz import ur5_plots\n    import pptutor.agents.base\n")
    assert imported_packages(bad) == {"viz", "agents"}
    assert layer_of("viz") > layer_of("geometry") and layer_of("checks") == 0
