"""Every command's --help is plain text: no reStructuredText/Sphinx markup (``x``, :func:`x`, `x`) reaches
the terminal, and the words inside the markup are kept."""

import argparse
import re

import pytest

from fowt.cli import build_parser, main, plain_text

_MARKUP = re.compile(r"``|`|:(?:func|mod|class|meth|attr|data|obj|ref|py:[a-z]+):")


def _all_parsers(parser, name="fowt"):
    yield name, parser
    for action in parser._actions:  # noqa: SLF001
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            for sub, child in action.choices.items():
                yield from _all_parsers(child, f"{name} {sub}")


_PARSERS = dict(_all_parsers(build_parser()))


def test_every_command_and_action_is_covered():
    # the walk reaches the subcommands named in the issue and their own sub-actions
    for name in ("fowt mooring", "fowt hydrostatics", "fowt decay", "fowt reduced", "fowt foam",
                 "fowt reduced linearize", "fowt case show", "fowt couple"):
        assert name in _PARSERS


@pytest.mark.parametrize("name", sorted(_PARSERS))
def test_help_has_no_sphinx_markup(name):
    text = _PARSERS[name].format_help()
    found = _MARKUP.findall(text)
    assert not found, f"{name} --help shows markup {found}:\n{text}"


def test_help_through_the_command_line_is_plain(capsys):
    for cmd in ("mooring", "hydrostatics", "decay", "reduced", "foam"):
        with pytest.raises(SystemExit) as exc:
            main([cmd, "--help"])
        assert exc.value.code == 0
        out = capsys.readouterr().out
        assert "``" not in out and ":func:" not in out and ":mod:" not in out
        assert f"fowt {cmd}" in out  # the words inside the markup are kept


def test_plain_text_keeps_the_words():
    assert plain_text("``fowt mooring``: see :func:`fowt.x.f` and :mod:`~fowt.y` or `z`") == \
        "fowt mooring: see fowt.x.f and fowt.y or z"
    assert plain_text(None) is None
