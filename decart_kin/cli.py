"""``decart``: the command-line shell over :mod:`decart_kin`.

Each subcommand lives in its own module under :mod:`decart_kin.commands` with a
``register(subparsers)`` function that adds its parser and sets ``func``. Other
packages add subcommands through the ``decart_kin.commands`` entry-point group
(the explorer's ``decart serve`` is registered by ``app``; the library never
imports the app). Errors of the package (:class:`~decart_kin.errors.DecartError`)
print one message on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points

from .errors import DecartError, InvalidDesign

#: Subcommand modules of the library, in ``decart --help`` order.
COMMANDS = ("urdf", "ik", "rods", "convert_serial", "export", "fast", "study", "optimize", "biped", "walk")
#: The entry-point group through which other packages add subcommands (name -> ``register(subparsers)``).
ENTRY_POINT_GROUP = "decart_kin.commands"

#: A subcommand's ``register(subparsers)`` function.
Register = Callable[["argparse._SubParsersAction[argparse.ArgumentParser]"], None]


def plugin_commands() -> dict[str, Callable[[], Register]]:
    """Subcommands other packages register: name -> a loader returning their ``register`` function."""
    return {ep.name: ep.load for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name not in COMMANDS}


def build_parser(only: str | None = None, extra: Mapping[str, Register] | None = None) -> argparse.ArgumentParser:
    """The ``decart`` parser; with ``only``, just that subcommand's module is imported (faster start-up).

    Args:
        only: the one subcommand to register (its module name, ``convert_serial``), or None for all.
        extra: subcommands given directly (name -> ``register``), e.g. by ``python -m app``; they
            take the place of entry points of the same name.
    """
    parser = argparse.ArgumentParser(
        prog="decart",
        description="DecARt leg kinematics, URDF generation, FAST metric and the explorer server.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        if only is None or name == only:
            importlib.import_module(f"decart_kin.commands.{name}").register(sub)
    extra = dict(extra or {})
    for name, load in plugin_commands().items():
        if name not in extra and (only is None or name.replace("-", "_") == only):
            extra[name] = load()
    for name, register in extra.items():
        if only is None or name.replace("-", "_") == only:
            register(sub)
    return parser


def _command_of(argv: list[str], extra: Mapping[str, Register]) -> str | None:
    """The subcommand named by argv (``convert-serial`` -> ``convert_serial``), if it is a known one."""
    first = next((a for a in argv if not a.startswith("-")), None)
    name = first.replace("-", "_") if first else None
    known = {*COMMANDS, *(n.replace("-", "_") for n in extra)}
    if name in known:
        return name
    if name is not None and name in {n.replace("-", "_") for n in plugin_commands()}:
        return name
    return None


#: Longest error line the CLI prints [characters] (a file with hundreds of problems stays readable).
MAX_ERROR_CHARS = 2000


def one_line(exc: DecartError) -> str:
    """An error as one line: every problem joined by '; ', cut at :data:`MAX_ERROR_CHARS`."""
    if isinstance(exc, InvalidDesign):
        text = exc.one_line()
    else:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        items = [ln[2:] if ln.startswith("- ") else ln for ln in lines]
        text = (items[0] + " " + "; ".join(items[1:])) if len(items) > 1 and items[0].endswith(":") else \
            "; ".join(items)
    text = " ".join(text.replace("\r", "\n").split("\n"))  # a problem quoting a line end stays on the line
    return text if len(text) <= MAX_ERROR_CHARS else text[:MAX_ERROR_CHARS] + f"… ({len(text)} characters)"


def main(argv: list[str] | None = None, extra: Mapping[str, Register] | None = None) -> int:
    """Run ``decart`` with ``argv`` (default: the command line); returns the exit status.

    ``extra`` adds subcommands directly (see :func:`build_parser`).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    extra = extra or {}
    parser = build_parser(only=_command_of(argv, extra), extra=extra)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except DecartError as exc:
        print(f"decart {args.command}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - e.g. `decart ... | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
