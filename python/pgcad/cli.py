"""The ``pgcad`` command line.

Each subcommand is a small function registered in :func:`build_parser`; the
work itself lives in the library so that scripts and the CLI share one code path.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of the ``pgcad`` command.

    Examples
    --------
    >>> build_parser().prog
    'pgcad'
    """
    from pgcad import __version__

    parser = argparse.ArgumentParser(
        prog="pgcad", description="pgcad: procedural geometry modeling and virtual cities."
    )
    parser.add_argument("--version", action="version", version=f"pgcad {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_example(sub)
    return parser


def _add_example(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("example", help="run the paper's modeling example and print each selection")
    p.set_defaults(func=_run_example)


def _run_example(args: argparse.Namespace) -> int:
    from pgcad.examples_runner import run_paper_example

    run_paper_example()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pgcad`` command line and return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
