"""The ``smmp`` command line: one sub-command per module in :mod:`smmp.commands`."""

from __future__ import annotations

import argparse
import importlib
import sys

from smmp import __version__
from smmp.errors import SmmpError

#: Sub-command modules, in the order ``smmp --help`` lists them. Each defines
#: ``register(subparsers)`` which adds its parser and sets ``func(args) -> int``.
COMMANDS = ("compare", "export", "generate", "plan", "plugins", "show", "task", "task_bench")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="smmp",
        description="Sequential Mobile Manipulation Planning on Augmented Kinematic Representations.",
    )
    parser.add_argument("--version", action="version", version=f"smmp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"smmp.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except SmmpError as exc:
        print(f"smmp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("smmp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`smmp plugins | head`): stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
