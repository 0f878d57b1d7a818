"""The `tankcar` command: one entry point, subcommands contributed by every package.

Each package registers its subcommands through the setuptools entry-point group
``tankcar.commands`` (see that package's ``setup.py``). An entry point names a
function ``register(subparsers)`` that adds one sub-parser and sets its ``func``
default to a callable ``func(args) -> int`` (the exit status). This keeps the
dispatcher free of any knowledge of the physics packages, and lets a third-party
package add a subcommand by installing itself.

Only the named subcommand's entry point is loaded (``tankcar bag info BAG`` does not import
the vehicle, numba and scipy, about 2 s of CPU); ``tankcar``, ``tankcar --help`` or an unknown
name load them all, so the help lists every subcommand and argparse names the valid choices.
"""

from __future__ import annotations

import argparse
import sys
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = "tankcar.commands"


def _requested_command(argv: list[str], names: set[str]) -> str | None:
    """The subcommand named by ``argv`` (its first word when that is a registered name; the
    top-level parser has no option taking a value, so no word before it can be one)."""
    for word in argv:
        if word.startswith("-"):
            return None  # --help (or a bad option) before any subcommand: load them all
        return word if word in names else None
    return None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The `tankcar` parser; with ``argv``, only the subcommand it names is registered."""
    parser = argparse.ArgumentParser(
        prog="tankcar",
        description="Running-safety simulator for partially filled railway tank cars.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    entries = sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name)
    requested = _requested_command(argv or [], {entry.name for entry in entries})
    if requested is not None:
        entries = [entry for entry in entries if entry.name == requested]
    for entry in entries:
        try:
            register = entry.load()
        except (ImportError, AttributeError) as error:
            # A package that is not built (or not finished) must not take the
            # other subcommands down with it; say which one is missing and why.
            print(f"tankcar: subcommand '{entry.name}' unavailable ({error})", file=sys.stderr)
            continue
        register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 0 if args.command is None else 2
    try:
        return int(func(args) or 0)
    except KeyboardInterrupt:
        print("tankcar: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`tankcar bag info BAG | head`): stop quietly, like cat does
        sys.stderr.close()
        return 141


if __name__ == "__main__":
    sys.exit(main())
