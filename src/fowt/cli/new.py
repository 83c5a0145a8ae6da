"""``fowt new``: write a case directory from a preset."""

from __future__ import annotations

import argparse
from pathlib import Path


#: these commands run no numba kernels (fowt.cli.main does not watch for compilations)
USES_KERNELS = False

def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("new", help="write a case directory from a preset",
                       description="Write a case directory (case.yaml with every key, its unit and meaning) "
                                   "from a preset. 'fowt new oc3 --case 1 -o case1/' writes case 1 of the "
                                   "OC3-Hywind controller study.")
    p.add_argument("preset", choices=["oc3", "default"], help="preset family: the OC3 study or the default case")
    p.add_argument("--case", type=int, default=1, help="OC3 study case 1..10 (default 1)")
    p.add_argument("--model", choices=["engineering", "les", "external"], default="engineering",
                   help="flow model (default engineering)")
    p.add_argument("--duration", type=float, default=None, help="override the duration (s)")
    p.add_argument("-o", "--output", required=True, help="case directory to write")
    p.add_argument("--force", action="store_true", help="overwrite an existing case.yaml")
    p.add_argument("--json", action="store_true", help="print the written path as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from fowt.cases.case import CASE_FILE, Case
    from fowt.cases.oc3 import oc3_case
    from fowt.cli import print_json
    from fowt.errors import InputError

    if args.preset == "oc3":
        case = oc3_case(args.case, model=args.model, duration=args.duration)
    else:
        case = Case(model=args.model)
        if args.duration is not None:
            case = case.replace(duration=args.duration)
    from fowt.io import output_directory

    target = output_directory(args.output) / CASE_FILE
    if target.exists() and not args.force:
        raise InputError("output", str(target), "a directory without a case.yaml (or pass --force)")
    path = case.write(args.output)
    if args.json:
        print_json({"case_file": str(path), "name": case.name})
    else:
        print(f"wrote {path} ({case.description or case.name})")
    return 0
