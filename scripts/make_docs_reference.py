#!/usr/bin/env python3
"""Rewrite the generated sections of docs/README.md: the case-file reference (from the schema in
src/fowt/cases/case.py) and the table of run.h5 channels (from fowt.coupling.output and
fowt.coupling.conventions). ``--check`` exits 1 when the committed file differs (what the test does).

    python3 scripts/make_docs_reference.py [--check]
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
DOC = ROOT / "docs" / "README.md"


def generated_sections() -> dict[str, str]:
    from fowt.cases.reference import schema_markdown
    from fowt.coupling.conventions import channels_markdown

    return {"case schema": schema_markdown(), "channels": channels_markdown()}


def render(text: str) -> str:
    for name, body in generated_sections().items():
        begin, end = f"<!-- BEGIN GENERATED: {name} -->", f"<!-- END GENERATED: {name} -->"
        pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
        if not pattern.search(text):
            raise SystemExit(f"{DOC}: no '{begin}' ... '{end}' markers")
        text = pattern.sub(lambda _: f"{begin}\n{body}{end}", text)
    return text


def main(argv: list[str]) -> int:
    old = DOC.read_text()
    new = render(old)
    if "--check" in argv:
        if new != old:
            print(f"{DOC} is out of date: run python3 scripts/make_docs_reference.py", file=sys.stderr)
            return 1
        return 0
    if new != old:
        DOC.write_text(new)
        print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
