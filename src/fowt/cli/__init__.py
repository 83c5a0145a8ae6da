"""The ``fowt`` command: a thin shell over the library.

Each subcommand lives in its own module in this package and exposes ``register(subparsers)``, which adds its
parser and sets ``func`` (called with the parsed namespace, returning an exit code). A module whose commands
run no numba kernels sets ``USES_KERNELS = False`` (no numba import just to watch for compilations). Modules
are discovered automatically, so adding a command is adding a file. Angles are degrees and speeds rpm on the command line;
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
    _plain_help(parser)
    return parser


#: reStructuredText inline markup of the module docstrings the subcommands use as their descriptions:
#: ``literal``, :role:`target` (Sphinx roles such as :func:, :mod:, :class:) and `interpreted`
_RST_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`~?([^`]+)`")
_RST_LITERAL = re.compile(r"``([^`]+)``")
_RST_INTERPRETED = re.compile(r"`([^`]+)`")


def plain_text(text: str | None) -> str | None:
    """Help text as plain text: the reStructuredText inline markup of docstrings removed, the words kept
    (``fowt run`` -> fowt run, :func:`fowt.x.f` -> fowt.x.f)."""
    if not text:
        return text
    text = _RST_ROLE.sub(r"\1", text)
    text = _RST_LITERAL.sub(r"\1", text)
    return _RST_INTERPRETED.sub(r"\1", text)


def _plain_help(parser: argparse.ArgumentParser) -> None:
    """Make every (sub)parser's description, epilog and argument help plain text (the terminal shows no
    Sphinx markup)."""
    parser.description = plain_text(parser.description)
    parser.epilog = plain_text(parser.epilog)
    for action in parser._actions:  # noqa: SLF001 - argparse keeps the arguments here
        if isinstance(action.help, str):
            action.help = plain_text(action.help)
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            for choice in action._choices_actions:  # noqa: SLF001 - the per-command one-line help
                choice.help = plain_text(choice.help)
            for child in set(action.choices.values()):
                _plain_help(child)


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
        module = sys.modules.get(getattr(args.func, "__module__", ""), None)
        if getattr(module, "USES_KERNELS", True):
            from fowt._jit import announce_compiles

            with announce_compiles():   # the first run after installing says that it compiles, once
                return int(args.func(args) or 0)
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


def drop_noise(matrix, rtol: float = 1e-6):
    """A copy of a square matrix of coupled DoFs (a 6 x 6 stiffness or restoring matrix) with the entries
    that are round-off set to exactly 0: ``|K_ij| < rtol sqrt(D_i D_j)``, ``D_i`` the largest magnitude in
    row and column i. A central-difference stiffness carries the line solver's relative tolerance divided by the step
    (about 1e-7 of the row scale); a real coupling (e.g. the OC3 surge-pitch term, 0.8 of sqrt(K11 K55)) is
    orders of magnitude above it. Negative zeros become +0."""
    import numpy as np

    K = np.array(matrix, dtype=float)
    d = np.maximum(np.abs(K).max(axis=1), np.abs(K).max(axis=0))
    K[np.abs(K) < rtol * np.sqrt(np.outer(d, d))] = 0.0
    return K + 0.0   # -0.0 -> 0.0


def format_number(x: float, digits: int = 5) -> str:
    """A number with ``digits`` significant digits and no noise: 0 as "0", never "-0"."""
    return "0" if x == 0 else f"{x:.{digits}g}"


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
