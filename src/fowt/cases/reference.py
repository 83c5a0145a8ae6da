"""The case-file reference of docs/README.md, generated from the schema in :mod:`fowt.cases.case`.

``fowt case show --schema --markdown`` prints it; ``scripts/make_docs_reference.py`` writes it into
docs/README.md, and a test checks that the committed text is what the schema gives.
"""

from __future__ import annotations


def schema_markdown() -> str:
    """One table per section of the case file: key, unit, default, allowed values and meaning."""
    from fowt.cases.case import SECTIONS, Case, schema_rows

    def table(rows) -> list[str]:
        out = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
        for r in rows:
            default = r["default"]
            default = "''" if default == "" else str(default).lower() if isinstance(default, bool) else str(default)
            cells = [f"`{r['key'].split('.')[-1]}`", r["unit"], f"`{default}`", r["allowed"] or "", r["doc"]]
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        return out

    rows = schema_rows()
    lines = ["Top-level keys:", ""] + table([r for r in rows if "." not in r["key"]])
    for name, cls in SECTIONS.items():
        doc = (cls.__doc__ or "").strip().splitlines()[0]
        lines += ["", f"`{name}:` {doc}", ""] + table([r for r in rows if r["key"].startswith(name + ".")])
    return "\n".join(lines) + "\n"


__all__ = ["schema_markdown"]
