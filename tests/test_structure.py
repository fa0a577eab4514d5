"""The package's shape (docs/architecture.md): small modules and functions, imports that only run
down the layers and never in a circle, and private names that stay in their module."""

from __future__ import annotations

import ast
import os

import pytest

PACKAGE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "mtlstudio")

#: the floors, lowest first: a module may import its own floor and the ones below it, never above
LAYERS = ("samples", "version", "errors", "kinds", "previewsurface", "resources", "mtl", "fileio", "geometry", "images", "preview", "usd",
          "optionkit", "options", "batch", "app",
          "docgen", "api", "cli", "__main__")
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80


def _modules() -> dict[str, str]:
    """Dotted module name -> file, for every Python file of the package."""
    out = {}
    for dirpath, _, names in os.walk(PACKAGE):
        for n in names:
            if n.endswith(".py"):
                path = os.path.join(dirpath, n)
                rel = os.path.relpath(path, os.path.dirname(PACKAGE))[:-3].replace(os.sep, ".")
                out[rel[: -len(".__init__")] if rel.endswith(".__init__") else rel] = path
    return out


MODULES = _modules()
#: the C extensions (built from ``*.c`` beside the Python modules): imported like modules
NATIVE = {os.path.relpath(os.path.join(d, n), os.path.dirname(PACKAGE))[:-2].replace(os.sep, ".")
          for d, _, names in os.walk(PACKAGE) for n in names if n.endswith(".c")}
TREES = {name: ast.parse(open(path, encoding="utf-8").read()) for name, path in MODULES.items()}


def _imports(name: str, tree) -> set[str]:
    """The package modules a module imports, anywhere in it (in functions too)."""
    pkg = name if MODULES[name].endswith("__init__.py") else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([base] if base else []))
            subs = {f"{base}.{a.name}" for a in node.names} & (MODULES.keys() | NATIVE)
            found |= subs if len(subs) == len(node.names) else subs | {base}
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _imports(name, tree) for name, tree in TREES.items()}


def _floor(module: str) -> int:
    parts = module.split(".")
    if module == "mtlstudio.__main__":
        return len(LAYERS)
    if len(parts) == 1:
        return len(LAYERS)  # the package's __init__: the public API, above everything
    return LAYERS.index(parts[1])


def test_every_module_is_on_a_floor():
    assert sorted(m for m in MODULES if len(m.split(".")) > 1 and m.split(".")[1] not in LAYERS) == []


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_is_small(name):
    with open(MODULES[name], encoding="utf-8") as f:
        n = sum(1 for _ in f)
    assert n <= MAX_MODULE_LINES, f"{name}: {n} lines"


def test_functions_are_short():
    long = [f"{name}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1} lines)"
            for name, tree in TREES.items() for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long


def test_imports_run_down_the_floors():
    up = [f"{a} -> {b}" for a, bs in GRAPH.items() for b in bs
          if _floor(b) > _floor(a) or (b != a and a.startswith(b + "."))]  # a floor above, or its own package
    assert not up


def test_no_import_circles():
    state: dict[str, int] = {}
    cycles = []

    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])
    assert not cycles


def _defined_private(tree) -> set[str]:
    """The private names a module defines: functions, classes, assignments and attributes of its own."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            out.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            out.add(node.attr)
        elif isinstance(node, ast.arg):
            out.add(node.arg)
        elif isinstance(node, ast.alias):
            out.add(node.asname or node.name.split(".")[0])
    return {n for n in out if n.startswith("_") and not n.startswith("__")}


def test_private_names_stay_in_their_module():
    bad = []
    for name, tree in TREES.items():
        own = _defined_private(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                bad += [f"{name}:{node.lineno} imports {a.name}" for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")]
            elif isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
                if node.attr not in own:
                    bad.append(f"{name}:{node.lineno} uses {ast.unparse(node)}")
    assert not bad


def test_the_preview_never_imports_pxr():
    """The USD side reads USD (usd/surface_network.py) and hands the preview plain data."""
    found = {name for name, tree in TREES.items() if name.startswith("mtlstudio.preview")
             for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
             and any((a.name if isinstance(node, ast.Import) else node.module or "").startswith("pxr")
                     for a in node.names)}
    assert found == set()
