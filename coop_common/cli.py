"""Shared CLI machinery: lazily imported subcommand modules, one-line errors."""

from __future__ import annotations

import argparse
import importlib
import json
import re
import sys
from collections.abc import Sequence


class _Parser(argparse.ArgumentParser):
    """argparse with exit code 2 and a one-line message for usage errors.

    Values such as ``-12,3,-1`` or ``-0.1,0,0`` are read as values, not options.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def run_cli(
    prog: str,
    description: str,
    commands: dict[str, tuple[str, str]],
    error_types: tuple[type[BaseException], ...],
    argv: Sequence[str] | None = None,
) -> int:
    """Build the parser from ``commands`` ({name: (module, help)}) and dispatch.

    Each command module defines ``configure(parser)`` (argparse only, no heavy imports) and
    ``run(args) -> int`` (imports what it needs). Errors of ``error_types`` become one line on
    stderr and their ``exit_code`` (default 2).
    """
    parser = _Parser(prog=prog, description=description)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    modules = {}
    for name, (modname, help_) in commands.items():
        mod = importlib.import_module(modname)
        p = sub.add_parser(name, help=help_, description=help_)
        mod.configure(p)
        modules[name] = mod
    args = parser.parse_args(argv)
    try:
        return int(modules[args.command].run(args) or 0)
    except error_types as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return int(getattr(err, "exit_code", 2))
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into ``head``
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def add_force_argument(p: argparse.ArgumentParser) -> None:
    """``--force``: write into a non-empty ``--out`` folder this toolkit did not write."""
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out folder this toolkit did not write "
                        "(its other files are kept)")


def parse_json(text: str) -> dict | None:
    """The first JSON object printed in ``text`` (pretty-printed or one line), else None."""
    dec = json.JSONDecoder()
    for i, ch in enumerate(text):
        if ch == "{":
            try:
                obj, _ = dec.raw_decode(text[i:])
            except json.JSONDecodeError:
                continue
            if isinstance(obj, dict):
                return obj
    return None
