"""Rewrite a file's imports after modules and names moved (``tools/renames.txt``), without touching other code.

Usage: ``python -m tools.rewrite_imports [--map FILE] [--root DIR] [--check] [--docs] PATH...`` (files or
folders; run it from the repository root, after the moves are merged).

The map has one move a line: ``old.module new.module`` (a module moved), ``old.module:Name new.module:Name``
(a public name is imported from somewhere else now; a name line wins over a module line) or
``old.module new.module face`` (the file moved into the package that took its old name, whose face it is
now: only its names move, by their name lines). ``#`` starts a comment.

The tool parses each file (``ast``, no regular expressions) and rewrites only the import statements whose
module or names moved, keeping their form: a relative import stays relative (computed from the file's own
place below ``--root``; a file that moved has its old relative imports read from its old place), a
statement whose names now come from several modules is split into one statement per module, a name
imported under another name keeps its local name (``as``). String literals that spell a moved module or
``module.attribute`` (``monkeypatch.setattr("a.b.c", ...)``) are rewritten too; with ``--docs`` every
dotted name in docstrings, comments and ``.md`` files as well. Every other byte of the file is kept.
Running it twice changes nothing the second time. ``--check`` only lists the files it would change (exit
status 1 when there are any).
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_MAP = ROOT / "tools" / "renames.txt"


@dataclass(frozen=True)
class Renames:
    """Module moves (old dotted name -> new) and name moves ((old module, name) -> (new module, name))."""

    modules: dict[str, str]
    names: dict[tuple[str, str], tuple[str, str]]
    #: Files that moved into a package of their old name (``old new face`` lines): the old dotted name is the
    #: package's face now, so only its names move (name lines); relative imports of the file read from here.
    files: dict[str, str] = dataclasses.field(default_factory=dict)

    @classmethod
    def parse(cls, text: str) -> Renames:
        """Read the map's lines (``old new``, ``old:Name new:Name``; ``#`` comments and blank lines skipped)."""
        modules: dict[str, str] = {}
        names: dict[tuple[str, str], tuple[str, str]] = {}
        files: dict[str, str] = {}
        for n, raw in enumerate(text.splitlines(), 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            parts = line.split()
            if len(parts) == 3 and parts[2] == "face":
                files[parts[0]] = parts[1]
                continue
            if len(parts) != 2:
                raise ValueError(f"line {n}: expected 'old new', got {raw!r}")
            old, new = parts
            if (":" in old) != (":" in new):
                raise ValueError(f"line {n}: both sides name a module, or both 'module:Name': {raw!r}")
            if ":" in old:
                om, on = old.split(":", 1)
                nm, nn = new.split(":", 1)
                names[(om, on)] = (nm, nn)
            else:
                modules[old] = new
        return cls(modules, names, files)

    def module(self, name: str) -> str:
        """The new dotted name of module ``name`` (itself when it did not move)."""
        return self.modules.get(name, name)

    def name(self, module: str, name: str) -> tuple[str, str]:
        """Where ``from module import name`` finds ``name`` now: (module, name)."""
        if (module, name) in self.names:
            return self.names[(module, name)]
        full = f"{module}.{name}"
        moved = self.files.get(full) or self.module(full)
        if moved != full:  # a submodule imported from its package: ``from pkg import mod``
            head, _, tail = moved.rpartition(".")
            return head, tail
        new_module = self.module(module)
        if (new_module, name) in self.names:
            return self.names[(new_module, name)]
        return new_module, name


def module_of(path: Path, root: Path) -> tuple[str, bool]:
    """(dotted module name, is a package ``__init__``) of a file below ``root``."""
    parts = list(path.resolve().relative_to(root.resolve()).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    if is_package:
        parts.pop()
    return ".".join(parts), is_package


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _relative(target: str, module: str, is_package: bool) -> str:
    """``target`` written relative to ``module`` (``.x``, ``..y.z``), as a ``from`` statement needs it."""
    here = module.split(".") if is_package else module.split(".")[:-1]
    there = target.split(".")
    common = 0
    while common < min(len(here), len(there)) and here[common] == there[common]:
        common += 1
    if common == 0:
        return target
    level = len(here) - common + 1
    return "." * level + ".".join(there[common:])


def _col(line: str, byte_col: int) -> int:
    """A character column from ``ast``'s UTF-8 byte column."""
    return len(line.encode("utf-8")[:byte_col].decode("utf-8", errors="replace"))


@dataclass(frozen=True)
class _Edit:
    start: tuple[int, int]  # (line index from 0, character column)
    end: tuple[int, int]
    text: str


def _alias_text(name: str, asname: str | None, local: str) -> str:
    return name if (asname is None and name == local) else f"{name} as {local}"


def _from_statement(module: str, aliases: list[str], indent: str, width: int = 120) -> str:
    one = f"from {module} import {', '.join(aliases)}"
    if len(indent) + len(one) <= width:
        return one
    inner = "".join(f"{indent}    {a},\n" for a in aliases)
    return f"from {module} import (\n{inner}{indent})"


def rewrite_source(text: str, module: str, is_package: bool, renames: Renames,
                   exists: Callable[[str], bool] | None = None) -> str:
    """``text`` (a Python module named ``module``) with its moved imports and module strings rewritten.

    ``exists(dotted)`` says whether a module is in the tree; it lets a file that moved keep relative imports
    written for its old place: such an import is read from the old place (``renames`` inverted) when it
    names no module from the new one.
    """
    tree = ast.parse(text)
    old = {new: old for old, new in [*renames.modules.items(), *renames.files.items()]}.get(module)
    ctx = _Context(module, is_package, old, exists or (lambda name: True))
    lines = text.splitlines(keepends=True)
    edits: list[_Edit] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            edits.extend(_from_edits(node, lines, ctx, renames))
        elif isinstance(node, ast.Import):
            edits.extend(_import_edits(node, lines, renames))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            edit = _string_edit(node, lines, renames, ctx.exists)
            if edit is not None:
                edits.append(edit)
    if not edits:
        return text
    for e in sorted(edits, key=lambda e: e.start, reverse=True):
        (l0, c0), (l1, c1) = e.start, e.end
        head, tail = lines[l0][:c0], lines[l1][c1:]
        lines[l0 : l1 + 1] = [head + e.text + tail]
    return "".join(lines)


def _span(node: ast.AST, lines: list[str]) -> tuple[tuple[int, int], tuple[int, int]]:
    l0, l1 = node.lineno - 1, (node.end_lineno or node.lineno) - 1  # type: ignore[attr-defined]
    return (l0, _col(lines[l0], node.col_offset)), (l1, _col(lines[l1], node.end_col_offset or 0))  # type: ignore[attr-defined]


@dataclass(frozen=True)
class _Context:
    module: str  # the file's dotted name (where it is now)
    is_package: bool
    old: str | None  # where it was, when it moved
    exists: Callable[[str], bool]

    def base(self, node: ast.ImportFrom) -> str:
        """The absolute module of ``node``; a moved file's relative import is read from its old place if need be."""
        here = _absolute(node, self.module, self.is_package)
        if not node.level or self.old is None:
            return here
        ok = self.exists(here) and (node.module is not None or all(
            self.exists(f"{here}.{a.name}") or self.exists(f"{here}:{a.name}") for a in node.names))
        return here if ok else _absolute(node, self.old, self.is_package)


def _from_edits(node: ast.ImportFrom, lines: list[str], ctx: _Context, renames: Renames) -> list[_Edit]:
    module, is_package = ctx.module, ctx.is_package
    base = ctx.base(node)
    groups: dict[str, list[str]] = {}
    changed = node.level > 0 and _relative(base, module, is_package) != "." * node.level + (node.module or "")
    for alias in node.names:
        if alias.name == "*":
            new_mod, new_name = renames.module(base), "*"
        else:
            new_mod, new_name = renames.name(base, alias.name)
            if new_name == alias.name and (new_mod == ctx.module or ctx.module.startswith(new_mod + ".")):
                # a package's own modules import from each other, never from the package's face
                new_mod, new_name = renames.module(base), alias.name
        local = alias.asname or alias.name
        changed |= new_mod != base or new_name != alias.name
        text = "*" if new_name == "*" else _alias_text(new_name, alias.asname, local)
        groups.setdefault(new_mod, []).append(text)
    if not changed:
        return []

    def spelled(target: str) -> str:
        return _relative(target, module, is_package) if node.level else target

    start, end = _span(node, lines)
    if len(groups) == 1 and all(t.split(" as ")[0] == a.name for t, a in zip(next(iter(groups.values())), node.names,
                                                                            strict=True)):
        # Only the module moved: swap the module text between ``from`` and ``import``, keep the rest.
        (target,) = groups
        l0, c0 = start
        line = lines[l0]
        at = line.index("from", c0) + len("from")
        stop = line.index(" import", at)
        return [_Edit((l0, at), (l0, stop), " " + spelled(target))]
    indent = " " * start[1]
    text = f"\n{indent}".join(_from_statement(spelled(m), names, indent) for m, names in groups.items())
    return [_Edit(start, end, text)]


def _import_edits(node: ast.Import, lines: list[str], renames: Renames) -> list[_Edit]:
    parts = []
    changed = False
    for alias in node.names:
        new = renames.files.get(alias.name) or renames.module(alias.name)
        if new != alias.name:
            changed = True
            # ``import a.b`` binds ``a``; the moved module keeps its old local name only through ``as``.
            local = alias.asname or (alias.name if "." not in alias.name else None)
            parts.append(f"{new} as {local}" if local and local != new else new)
        else:
            parts.append(alias.name if alias.asname is None else f"{alias.name} as {alias.asname}")
    if not changed:
        return []
    start, end = _span(node, lines)
    return [_Edit(start, end, "import " + ", ".join(parts))]


def _string_edit(node: ast.Constant, lines: list[str], renames: Renames,
                 exists: Callable[[str], bool] | None = None) -> _Edit | None:
    value = node.value
    if not isinstance(value, str) or not value or " " in value or "\n" in value or "." not in value:
        return None
    if not value.replace(".", "").replace("_", "").isalnum():
        return None
    new = _moved_dotted(value, renames, exists)
    if new == value:
        return None
    start, end = _span(node, lines)
    if start[0] != end[0]:
        return None
    old_text = lines[start[0]][start[1] : end[1]]
    if value not in old_text:
        return None
    return _Edit(start, end, old_text.replace(value, new, 1))


def _moved_dotted(value: str, renames: Renames, exists: Callable[[str], bool] | None = None) -> str:
    """A dotted ``module[.attribute...]`` string with the moves applied (itself when nothing moved).

    The longest head that names a module decides: a module that exists and did not move (``exists``)
    keeps the string as it is.
    """
    parts = value.split(".")
    if parts[0] not in {m.split(".", 1)[0] for m in renames.modules} | {m.split(".", 1)[0] for m, _ in renames.names}:
        return value
    for k in range(len(parts), 0, -1):
        head, rest = ".".join(parts[:k]), parts[k:]
        if rest and (head, rest[0]) in renames.names:
            nm, nn = renames.names[(head, rest[0])]
            return ".".join([nm, nn, *rest[1:]])
        face_name = rest and exists is not None and exists(f"{head}:{rest[0]}")
        moved = renames.files.get(head) if rest and not face_name else None
        moved = moved or renames.module(head)
        if moved != head:
            return ".".join([moved, *rest])
        if exists is not None and exists(head):
            return value
    return value


def _exists(root: Path, dotted: str) -> bool:
    """Whether module ``a.b`` is a file below ``root``; ``a.b:name``: whether that module binds ``name``."""
    dotted, _, name = dotted.partition(":")
    path = root.joinpath(*dotted.split("."))
    for file in (path.with_suffix(".py"), path / "__init__.py"):
        if file.is_file():
            return not name or name in _top_level_names(file)
    return False


@functools.cache
def _top_level_names(file: Path) -> frozenset[str]:
    names: set[str] = set()
    for node in ast.parse(file.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(t.id for t in targets if isinstance(t, ast.Name))
    return frozenset(names)


def rewrite_text(text: str, renames: Renames, exists: Callable[[str], bool] | None = None) -> str:
    """Every dotted name in ``text`` (docstrings, comments, Markdown) that spells a moved module or name, rewritten.

    A dotted name is a maximal run of letters, digits, ``_`` and ``.`` that holds a ``.``; one pass, no regex.
    """
    out: list[str] = []
    i, n = 0, len(text)
    while i < n:
        if text[i].isalnum() or text[i] == "_":
            j = i
            while j < n and (text[j].isalnum() or text[j] in "_."):
                j += 1
            token = text[i:j]
            core = token.rstrip(".")
            moved = _moved_dotted(core, renames, exists) if "." in core and (i == 0 or text[i - 1] != ".") else core
            out.append(moved + token[len(core):])
            i = j
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def _files(paths: Iterable[str]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        out.extend(sorted([*p.rglob("*.py"), *p.rglob("*.md")]) if p.is_dir() else [p])
    return out


def main(argv: list[str] | None = None) -> int:
    """Rewrite the given files (or list them with ``--check``)."""
    parser = argparse.ArgumentParser(prog="python -m tools.rewrite_imports", description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", help="Python files or folders")
    parser.add_argument("--map", type=Path, default=DEFAULT_MAP, help="the renames file (default tools/renames.txt)")
    parser.add_argument("--root", type=Path, default=Path.cwd(), help="the repository root (for relative imports)")
    parser.add_argument("--check", action="store_true", help="only list the files that would change")
    parser.add_argument("--docs", action="store_true",
                        help="also rewrite dotted names in docstrings, comments and Markdown files (.md)")
    args = parser.parse_args(argv)
    renames = Renames.parse(args.map.read_text(encoding="utf-8"))
    changed = []
    for path in _files(args.paths):
        text = path.read_text(encoding="utf-8")
        if path.suffix != ".py":
            new = rewrite_text(text, renames, lambda name: _exists(args.root, name)) if args.docs else text
            if new != text:
                changed.append(path)
                if not args.check:
                    path.write_text(new, encoding="utf-8")
            continue
        try:
            module, is_package = module_of(path, args.root)
        except ValueError:
            module, is_package = path.stem, False
        new = rewrite_source(text, module, is_package, renames, lambda name: _exists(args.root, name))
        if args.docs:
            new = rewrite_text(new, renames, lambda name: _exists(args.root, name))
        if new != text:
            changed.append(path)
            if not args.check:
                path.write_text(new, encoding="utf-8")
    for path in changed:
        print(path)
    return 1 if (args.check and changed) else 0


if __name__ == "__main__":
    sys.exit(main())
