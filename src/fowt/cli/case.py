"""``fowt case``: inspect and validate case files."""

from __future__ import annotations

import argparse


#: these commands run no numba kernels (fowt.cli.main does not watch for compilations)
USES_KERNELS = False

def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("case", help="show or check a case (every key with unit and default)",
                       description="Show a case with every key, its unit and meaning (defaults filled in), or "
                                   "the schema itself.")
    s = p.add_subparsers(dest="case_command", metavar="ACTION")
    show = s.add_parser("show", help="print the case with defaults filled in",
                        description="Print a case (directory or YAML file) with every key; without CASE, the "
                                    "defaults. --schema lists keys, units, defaults and allowed values.")
    show.add_argument("case", nargs="?", help="case directory or case file (default: the built-in defaults)")
    show.add_argument("--schema", action="store_true", help="print the schema table instead")
    show.add_argument("--markdown", action="store_true",
                      help="with --schema: the Markdown reference tables of docs/README.md")
    show.add_argument("--json", action="store_true", help="print as JSON (file units)")
    show.set_defaults(func=run_show)
    check = s.add_parser("check", help="validate a case file", description="Validate a case file; exit 2 "
                         "with a message naming the key when it is wrong.")
    check.add_argument("case", help="case directory or case file")
    check.add_argument("--json", action="store_true", help="print the result as JSON")
    check.set_defaults(func=run_check)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])


def run_show(args) -> int:
    from fowt.cases.case import Case, load_case, schema_rows
    from fowt.cli import print_json

    if args.markdown and not args.schema:
        from fowt.errors import InputError
        raise InputError("--markdown", None, "--schema with it (the Markdown form of the schema table)")
    if args.schema:
        rows = schema_rows()
        if args.markdown:
            from fowt.cases.reference import schema_markdown
            print(schema_markdown(), end="")
        elif args.json:
            print_json(rows)
        else:
            w = max(len(r["key"]) for r in rows)
            print(f"{'key':<{w}}  {'unit':<7} {'default':<14} {'allowed':<22} meaning")
            for r in rows:
                d = str(r["default"]) if r["default"] != "" else "''"
                print(f"{r['key']:<{w}}  {r['unit']:<7} {d[:14]:<14} {r['allowed'][:22]:<22} {r['doc']}")
        return 0
    case = load_case(args.case) if args.case else Case()
    if args.json:
        print_json(case.to_dict())
    else:
        print(case.to_yaml(), end="")
    return 0


def run_check(args) -> int:
    from fowt.cases.case import load_case
    from fowt.cli import print_json

    case = load_case(args.case)
    if args.json:
        print_json({"ok": True, "name": case.name, "n_steps": case.n_steps})
    else:
        print(f"{case.file}: ok ({case.name}, {case.n_steps} steps of {case.dt:g} s)")
    return 0
