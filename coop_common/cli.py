"""Shared CLI machinery: lazily imported subcommand modules, one-line errors."""

from __future__ import annotations

import argparse
import importlib
import json
import re
import sys
from collections.abc import Sequence

#: a value that starts with a minus sign: -0.1, -0.1,0, -8,0,0@2+0.1, -1:1
_MINUS_VALUE = re.compile(r"^-\.?\d")


def join_minus_values(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``--flag -x...`` -> ``--flag=-x...`` for every option of ``parser`` that takes one value
    (exact spelling or a unique prefix), so that vectors such as ``--vref -0.1,0`` or
    ``--push -8,0,0@2+0.1`` are read as values, not as options."""
    one = [s for a in parser._actions if a.option_strings and a.nargs is None
           for s in a.option_strings]
    longs = [s for a in parser._actions for s in a.option_strings if s.startswith("--")]

    def takes_one(tok: str) -> bool:
        if tok in one:
            return True
        hits = [s for s in longs if s.startswith(tok)] if tok.startswith("--") else []
        return len(hits) == 1 and hits[0] in one

    out: list[str] = []
    i, argv = 0, list(argv)
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            out += argv[i:]
            break
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if (nxt is not None and "=" not in tok and _MINUS_VALUE.match(nxt)
                and takes_one(tok)):
            out.append(f"{tok}={nxt}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


class _Parser(argparse.ArgumentParser):
    """argparse with exit code 2 and a one-line message for usage errors.

    Values such as ``-12,3,-1``, ``-0.1,0,0`` or ``-8,0,0@2+0.1`` are read as values, not
    options (:func:`join_minus_values`).
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")

    def parse_known_args(self, args=None, namespace=None):
        argv = sys.argv[1:] if args is None else list(args)
        return super().parse_known_args(join_minus_values(self, argv), namespace)

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Epilog as written; the commands' help one column wide enough for every name (argparse
    measures the subcommands without their indent and wraps the longest ones)."""

    def __init__(self, prog: str) -> None:
        super().__init__(prog)
        self._action_max_length = 16


def single_threaded_blas() -> None:
    """One OpenBLAS thread for this process unless the user set ``OPENBLAS_NUM_THREADS``.

    The controllers' matrices are small (tens to hundreds of rows): a second BLAS thread buys
    nothing there, and on a loaded machine its spin-waits made a dense product 5x slower
    (227 vs 44 us for 120x120 by 120x60 at load 4.5). Effective only before numpy is imported.
    """
    import os

    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def run_cli(
    prog: str,
    description: str,
    commands: dict[str, tuple[str, str]],
    error_types: tuple[type[BaseException], ...],
    argv: Sequence[str] | None = None,
    examples: Sequence[str] = (),
) -> int:
    """Build the parser from ``commands`` ({name: (module, help)}) and dispatch.

    ``description`` and ``commands``' help are plain text, one line each; ``examples`` are
    command lines shown in the epilog of ``--help``.

    Each command module defines ``configure(parser)`` (argparse only, no heavy imports) and
    ``run(args) -> int`` (imports what it needs). Errors of ``error_types`` become one line on
    stderr and their ``exit_code`` (default 2).
    """
    single_threaded_blas()
    epilog = ("examples:\n" + "\n".join(f"  {e}" for e in examples)) if examples else None
    parser = _Parser(prog=prog, description=description, epilog=epilog,
                     formatter_class=_HelpFormatter)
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
