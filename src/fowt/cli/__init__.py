"""The ``fowt`` command: a thin shell over the library.

Each subcommand lives in its own module in this package and exposes ``register(subparsers)``, which adds its
parser and sets ``func`` (called with the parsed namespace, returning an exit code). Modules are discovered
automatically, so adding a command is adding a file. Angles are degrees and speeds rpm on the command line;
the library gets radians and rad/s.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import re
import sys
from typing import Any

from fowt import __version__
from fowt.errors import FowtError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fowt",
        description="Coupled aero-hydro-servo-elastic simulation of floating offshore wind turbines.",
    )
    parser.add_argument("--version", action="version", version=f"fowt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
    _accept_negative_numbers(parser)
    return parser


#: arguments such as "-20,0,0,0,0,0", "-5:30:1", "-2.5e-3" are values, not options (argparse's default matcher
#: takes only plain negative integers and decimals)
_NEGATIVE_NUMBER = re.compile(r"^-\.?\d[\d.:,eE+-]*$")


def _accept_negative_numbers(parser: argparse.ArgumentParser) -> None:
    """Let every (sub)parser take negative-number lists and ranges as option values."""
    parser._negative_number_matcher = _NEGATIVE_NUMBER  # noqa: SLF001 - the one argparse hook for this
    for action in parser._actions:  # noqa: SLF001
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            for child in set(action.choices.values()):
                _accept_negative_numbers(child)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    if not argv:  # the bare command runs the built-in default case
        argv = ["run"] if "run" in _commands(parser) else ["--help"]
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except FowtError as exc:
        print(f"fowt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        # a file the command had to read or write: name it and the reason, no traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"fowt {args.command}: error: {where}{exc.strerror or exc}; expected a path fowt can "
              f"{'read' if isinstance(exc, FileNotFoundError) else 'read and write'}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"fowt {args.command}: interrupted", file=sys.stderr)
        return 130


def _commands(parser: argparse.ArgumentParser) -> dict:
    for action in parser._actions:  # noqa: SLF001 - argparse keeps subparsers here
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            return action.choices
    return {}


def print_json(obj: Any) -> None:
    """Print a result as strict JSON: numpy scalars and arrays converted, NaN and infinities as null (JSON
    has no NaN; ``json.dumps`` would otherwise write the invalid token ``NaN``)."""
    print(json.dumps(_to_builtin(obj), indent=2, allow_nan=False))


def _to_builtin(obj: Any) -> Any:
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {k: _to_builtin(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_to_builtin(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _to_builtin(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def parse_range(text: str, field: str) -> "list[float]":
    """Parse ``start:stop:step`` (inclusive stop) or a comma list or a single number."""
    import numpy as np

    from fowt.errors import InputError

    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) == 2:
                parts.append(1.0)
            start, stop, step = parts
            if step <= 0 or stop < start:
                raise ValueError
            n = int(np.floor((stop - start) / step + 1e-9)) + 1
            return [start + i * step for i in range(n)]
        return [float(p) for p in text.split(",")]
    except ValueError:
        raise InputError(field, text, "a number, a comma list, or start:stop[:step] with step > 0") from None


def parse_point(text: str | None, field: str) -> "list[float] | None":
    """``x,y,z`` in m (None stays None): three numbers, else an InputError naming the option."""
    from fowt.errors import InputError

    if text is None:
        return None
    point = parse_range(text, field)
    if len(point) != 3:
        raise InputError(field, text, "three numbers x,y,z in m")
    return point
