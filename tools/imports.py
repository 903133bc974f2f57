"""The import graph of ``decart_kin`` and ``app``, read statically (``ast``); fails on what breaks the layering.

Run ``python -m tools.imports`` from the repository root. It lists every module
with the modules of this repository it imports, then the counts of what must be 0
(the exit status is 1 when one is not):

- import cycles;
- ``decart_kin -> app`` imports (the library never imports the app);
- public names importable from two places: a name a public module exports (its ``__all__``, else the
  names it defines) that another public module exports too, re-exported from where it is defined
  (a package's face re-exports from private ``_modules`` only; a private module is one with a ``_``
  part in its dotted name);
- panel imports: a module of one tab of the scene (``app.scene.<tab>``, a package with a ``panel``
  module) or of its shared views (``app.scene.views``) importing a module of another tab;
- app imports of ``decart_kin.commands`` (the CLI's commands are not a library for the app).

 Every ``import`` statement counts, also those inside functions (a
lazy import is still a dependency); imports under ``if TYPE_CHECKING:`` do not
(they never run). Importing ``a.b.c`` is an edge to ``a.b.c`` in the listing; the cycles
also follow the parent packages' ``__init__`` modules that Python runs first.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

#: Top-level packages whose graph is checked.
PACKAGES = ("decart_kin", "app")
#: The package of the scene's tabs (one sub-package per tab, each with a ``panel`` module) and of their shared views.
SCENE, VIEWS = "app.scene", "app.scene.views"
#: The CLI's command modules: the app must not import them.
COMMANDS = "decart_kin.commands"
ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class ImportGraph:
    """Modules (dotted names) and, for each, the repository modules it imports."""

    edges: dict[str, set[str]]
    #: For each module, its exported names (``__all__``, else the public names it defines) and where each
    #: was imported from (None: defined here).
    exports: dict[str, dict[str, tuple[str, str] | None]] = field(default_factory=dict)

    def run_edges(self) -> dict[str, set[str]]:
        """The edges plus the packages Python runs first: ``import a.b.c`` also runs ``a`` and ``a.b``.

        A module's own packages are left out (they are running already when it is imported).
        """
        out = {a: set(bs) for a, bs in self.edges.items()}
        for a, bs in self.edges.items():
            for b in bs:
                parts = b.split(".")
                for k in range(1, len(parts)):
                    parent = ".".join(parts[:k])
                    if parent in self.edges and parent != a and not a.startswith(parent + "."):
                        out[a].add(parent)
        return out

    def cycles(self) -> list[list[str]]:
        """The strongly connected components with more than one module, or with a self-import (Tarjan).

        Over :meth:`run_edges`: a cycle through a package's ``__init__`` (``a.x -> b.y``, ``b``'s
        ``__init__`` importing ``b.z -> a.x``) fails at import time like any other.
        """
        edges = self.run_edges()
        index: dict[str, int] = {}
        low: dict[str, int] = {}
        stack: list[str] = []
        on: set[str] = set()
        out: list[list[str]] = []
        counter = [0]

        def visit(v: str) -> None:
            index[v] = low[v] = counter[0]
            counter[0] += 1
            stack.append(v)
            on.add(v)
            for w in sorted(edges.get(v, ())):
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
                if len(comp) > 1 or v in edges.get(v, ()):
                    out.append(sorted(comp))

        sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))
        for v in sorted(edges):
            if v not in index:
                visit(v)
        return out

    def upward(self, lower: str = "decart_kin", upper: str = "app") -> list[tuple[str, str]]:
        """Imports from package ``lower`` into package ``upper`` (the library must not import the app)."""
        return sorted((a, b) for a, bs in self.edges.items() for b in bs if _top(a) == lower and _top(b) == upper)


    def two_paths(self) -> list[tuple[str, list[str]]]:
        """Public names exported by more than one public module: (``origin:name``, the public modules)."""
        where: dict[tuple[str, str], list[str]] = {}
        for module in sorted(self.exports):
            if not _public(module):
                continue
            for name in self.exports[module]:
                where.setdefault(self._origin(module, name), []).append(module)
        return sorted((f"{m}:{n}", mods) for (m, n), mods in where.items() if len(mods) > 1)

    def _origin(self, module: str, name: str) -> tuple[str, str]:
        """Where ``module``'s ``name`` is defined, following re-exports through the repository's modules."""
        seen: set[tuple[str, str]] = set()
        while (module, name) not in seen:
            seen.add((module, name))
            src = self.exports.get(module, {}).get(name)
            if src is None:
                src = self._imported.get(module, {}).get(name)
            if src is None or src[0] not in self.edges:
                return module, name
            module, name = src
        return module, name

    @property
    def _imported(self) -> dict[str, dict[str, tuple[str, str]]]:
        return self.__dict__.setdefault("_imports_cache", {})

    def panel_imports(self) -> list[tuple[str, str]]:
        """Imports from a tab's module (or a shared view) into another tab's module."""
        tabs = {m.rsplit(".", 1)[0] for m in self.edges if m.startswith(SCENE + ".") and m.endswith(".panel")}
        tabs = {t for t in tabs if t.count(".") == SCENE.count(".") + 1}

        def tab_of(m: str) -> str | None:
            return next((t for t in tabs if m == t or m.startswith(t + ".")), None)

        out: list[tuple[str, str]] = []
        for a, bs in self.edges.items():
            home = tab_of(a)
            if home is None and not (a == VIEWS or a.startswith(VIEWS + ".")):
                continue
            out.extend((a, b) for b in bs if tab_of(b) not in (None, home))
        return sorted(out)

    def command_imports(self) -> list[tuple[str, str]]:
        """Imports of the CLI's command modules from the app."""
        return sorted((a, b) for a, bs in self.edges.items() for b in bs
                      if _top(a) == "app" and (b == COMMANDS or b.startswith(COMMANDS + ".")))


def _public(module: str) -> bool:
    return not any(part.startswith("_") for part in module.split("."))


def _top(module: str) -> str:
    return module.split(".", 1)[0]


def module_name(path: Path, root: Path) -> str:
    """The dotted module name of a source file below ``root`` (``pkg/__init__.py`` -> ``pkg``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement, skipping the bodies of ``if TYPE_CHECKING:``."""
    todo: list[ast.AST] = [tree]
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            todo.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        todo.extend(ast.iter_child_nodes(node))


def _resolve(node: ast.Import | ast.ImportFrom, module: str, is_package: bool, known: set[str]) -> set[str]:
    """The repository modules an import statement of ``module`` refers to.

    ``import a.b`` is an edge to ``a.b``; ``from p import n`` to ``p.n`` when that is a module, else to
    ``p``. A module that is not in the tree (an optional one, guarded by ``except ImportError``) is no edge.
    """
    targets: set[str] = set()
    if isinstance(node, ast.Import):
        return {alias.name for alias in node.names if alias.name in known}
    prefix = _base(node, module, is_package)
    for alias in node.names:
        sub = f"{prefix}.{alias.name}"
        if sub in known:
            targets.add(sub)
        elif prefix in known:
            targets.add(prefix)
    return targets


def _base(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The absolute module a ``from ... import`` statement of ``module`` reads from."""
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def build_graph(root: Path = ROOT, packages: Iterable[str] = PACKAGES) -> ImportGraph:
    """The static import graph of ``packages`` below ``root`` (edges only between their modules)."""
    files = {module_name(p, root): p for pkg in packages for p in sorted((root / pkg).rglob("*.py"))}
    known = set(files)
    edges: dict[str, set[str]] = {}
    exports: dict[str, dict[str, tuple[str, str] | None]] = {}
    imported: dict[str, dict[str, tuple[str, str]]] = {}
    for name, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        deps: set[str] = set()
        for node in _imports(tree):
            deps |= _resolve(node, name, is_package, known)
        deps.discard(name)
        edges[name] = deps
        imported[name] = _top_level_imports(tree, name, is_package)
        exports[name] = _exports(tree, imported[name])
    graph = ImportGraph(edges, exports)
    graph._imported.update(imported)
    return graph


def _top_level_imports(tree: ast.Module, module: str, is_package: bool) -> dict[str, tuple[str, str]]:
    """The names a module binds by ``from x import name`` at its top level: local name -> (x, name)."""
    out: dict[str, tuple[str, str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            base = _base(node, module, is_package)
            for alias in node.names:
                out[alias.asname or alias.name] = (base, alias.name)
    return out


def _exports(tree: ast.Module, imported: dict[str, tuple[str, str]]) -> dict[str, tuple[str, str] | None]:
    """A module's exports: its literal ``__all__`` (each name's source; None: defined here), else what it defines."""
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            try:
                names = ast.literal_eval(node.value)
            except ValueError:
                break
            return {n: imported.get(n) for n in names if isinstance(n, str)}
    defined: dict[str, tuple[str, str] | None] = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defined[node.name] = None
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            defined.update({t.id: None for t in targets if isinstance(t, ast.Name)})
    return {n: v for n, v in defined.items() if not n.startswith("_")}


def main(argv: list[str] | None = None) -> int:
    """Print the graph and the counts; exit status 1 when any count that must be 0 is not."""
    parser = argparse.ArgumentParser(prog="python -m tools.imports", description=__doc__.splitlines()[0])
    parser.add_argument("-q", "--quiet", action="store_true", help="print only the counts")
    parser.add_argument(
        "--only", metavar="PKG", help="count only the cycles that hold a module of package PKG (the graph is whole)"
    )
    args = parser.parse_args(argv)
    graph = build_graph()
    if not args.quiet:
        for name in sorted(graph.edges):
            deps = sorted(graph.edges[name])
            print(f"{name} -> {', '.join(deps) if deps else '(none)'}")
    cycles = [c for c in graph.cycles() if args.only is None or any(_top(m) == args.only for m in c)]
    upward = graph.upward()
    two = graph.two_paths()
    panels = graph.panel_imports()
    commands = graph.command_imports()
    n_edges = sum(len(v) for v in graph.edges.values())
    print(f"modules: {len(graph.edges)}, imports: {n_edges}")
    for comp in cycles:
        print(f"cycle: {' <-> '.join(comp)}")
    for a, b in upward:
        print(f"upward import: {a} -> {b}")
    for name, mods in two:
        print(f"two import paths: {name} from {', '.join(mods)}")
    for a, b in panels:
        print(f"panel import: {a} -> {b}")
    for a, b in commands:
        print(f"command import: {a} -> {b}")
    print(f"cycles: {len(cycles)}")
    print(f"decart_kin -> app imports: {len(upward)}")
    print(f"names with two import paths: {len(two)}")
    print(f"panel imports: {len(panels)}")
    print(f"app -> decart_kin.commands imports: {len(commands)}")
    return 1 if cycles or upward or two or panels or commands else 0


if __name__ == "__main__":
    sys.exit(main())
