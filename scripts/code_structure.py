#!/usr/bin/env python3
"""The package's structure, measured from its code: its imports between modules, import cycles, imports that point
up a layer, imports inside functions, and its longest functions.

    python scripts/code_structure.py [--repo DIR] [--longest 10]

Reads the ``lomanip`` package of DIR (default: this checkout) as text (``ast``; nothing is imported or run). The
layers, lowest first, are ``LAYERS`` below (docs/design.md, "Library modules"): a module may import modules of its own
layer or of lower ones, never of a higher one. ``tests/test_structure.py`` asserts that there is no cycle, no upward
import and no function-local import but of the optional dependencies (``OPTIONAL``) and the entry point's
(``DEFERRED``).

Exit status: 0 clean, 1 a cycle, an upward import or a function-local import was found.
"""

from __future__ import annotations

import argparse
import ast
import sys
from dataclasses import dataclass
from pathlib import Path

# lowest first; a module is in the layer of the longest prefix listed ("lomanip.objects.planning" before
# "lomanip.objects")
LAYERS = [
    ("layouts", ["lomanip.layouts"]),
    ("schemas", ["lomanip.config"]),
    ("pure math", ["lomanip.spatial", "lomanip.dynamics", "lomanip.preview", "lomanip.footsteps", "lomanip.profiles",
                   "lomanip.dcm_control", "lomanip.geometry", "lomanip.qp", "lomanip.wrench_distribution",
                   "lomanip.progress", "lomanip.objects.planning", "lomanip.sweep.expressions"]),
    ("data and records", ["lomanip.robot", "lomanip.logs", "lomanip.outputs", "lomanip.overrides",
                          "lomanip.metrics", "lomanip.plots"]),
    ("kinematics and objects", ["lomanip.ik", "lomanip.objects"]),
    ("plans", ["lomanip.posture", "lomanip.plan", "lomanip.resolve"]),
    ("blocks", ["lomanip.systems"]),
    ("builders", ["lomanip.diagram", "lomanip.timing"]),
    ("runs", ["lomanip.runner"]),
    ("studies", ["lomanip.sweep"]),
    ("command line", ["lomanip.cli", "lomanip"]),
]
OPTIONAL = ("dask", "distributed", "pandas", "pyarrow")  # the ``sweep`` extra: imported where it is needed
# the command's entry point imports the command line inside its main, so that a signal during those imports is
# handled (lomanip.entry): the one deferred import of the package's own
DEFERRED = (("lomanip.entry", "lomanip.cli"),)


@dataclass(frozen=True)
class Import:
    module: str  # the importing module
    target: str  # the imported lomanip module, or the top-level name of another package
    line: int
    local: bool  # inside a function


def module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path) -> dict[str, Path]:
    return {module_name(root, p): p for p in sorted((root / "lomanip").rglob("*.py"))}


def _resolve(name: str, known: set[str]) -> str | None:
    """The lomanip module an imported name refers to (a module, or the module that defines the name)."""
    while name:
        if name in known:
            return name
        name = name.rpartition(".")[0]
    return None


def imports(root: Path) -> list[Import]:
    mods = modules(root)
    known = set(mods)
    out = []
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        local_nodes = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                       for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + [base]).strip(".")
                names = [f"{base}.{a.name}" for a in node.names] if base.startswith("lomanip") else [base]
            else:
                continue
            for name in names:
                target = _resolve(name, known) if name.startswith("lomanip") else name.split(".")[0]
                if target and target != mod:
                    out.append(Import(mod, target, node.lineno, id(node) in local_nodes))
    return out


def layer_of(module: str) -> int:
    best, index = -1, len(LAYERS)
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, index = len(p), i
    return index


def cycles(edges: list[Import]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        if e.target.startswith("lomanip"):
            graph.setdefault(e.module, set()).add(e.target)
            graph.setdefault(e.target, set())
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def upward(edges: list[Import]) -> list[Import]:
    return [e for e in edges if e.target.startswith("lomanip") and layer_of(e.target) > layer_of(e.module)]


def function_local(edges: list[Import]) -> list[Import]:
    return [e for e in edges if e.local and e.target not in OPTIONAL and (e.module, e.target) not in DEFERRED]


def longest_functions(root: Path, n: int) -> list[tuple[int, str]]:
    """(lines, module:qualified name) of the ``n`` longest functions and methods of the package."""
    out = []
    for mod, path in modules(root).items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))

        def walk(node, prefix):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    name = f"{prefix}{child.name}"
                    out.append((child.end_lineno - child.lineno + 1, f"{mod}:{name}"))
                    walk(child, f"{name}.")
                elif isinstance(child, ast.ClassDef):
                    walk(child, f"{prefix}{child.name}.")

        walk(tree, "")
    return sorted(out, key=lambda t: (-t[0], t[1]))[:n]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repo", type=Path, default=Path(__file__).resolve().parents[1])
    ap.add_argument("--longest", type=int, default=10)
    args = ap.parse_args(argv)
    if not (args.repo / "lomanip").is_dir():
        print(f"code_structure: error: {args.repo} has no lomanip package", file=sys.stderr)
        return 2
    edges = imports(args.repo)
    found = {"import cycles": [" <-> ".join(c) for c in cycles(edges)],
             "upward imports": [f"{e.module} -> {e.target} (line {e.line}: layer {LAYERS[layer_of(e.module)][0]!r} "
                                f"imports {LAYERS[layer_of(e.target)][0]!r})" for e in upward(edges)],
             "function-local imports": [f"{e.module}:{e.line} {e.target}" for e in function_local(edges)]}
    n_mod = len(modules(args.repo))
    print(f"{n_mod} modules, {sum(e.target.startswith('lomanip') for e in edges)} imports between them")
    for what, items in found.items():
        print(f"{what}: {len(items)}")
        for item in items:
            print(f"  {item}")
    print(f"the {args.longest} longest functions (lines):")
    for lines, name in longest_functions(args.repo, args.longest):
        print(f"  {lines:4d}  {name}")
    return 1 if any(found.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
