"""``fowt export``: run output to CSV."""

from __future__ import annotations

import argparse
from pathlib import Path


#: these commands run no numba kernels (fowt.cli.main does not watch for compilations)
USES_KERNELS = False

def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export a run file (HDF5) to CSV",
                       description="Export the time channels of a run file to CSV, one column per channel "
                                   "(2-D channels one column per blade / line / point, 'name[i]').")
    p.add_argument("run", help="run file (run.h5) or case directory")
    p.add_argument("--csv", action="store_true", help="write CSV (the only format for now; the default)")
    p.add_argument("--channels", default=None, help="comma list of channels (default: all)")
    p.add_argument("-o", "--output", default=None, help="CSV path (default: beside the run file, .csv)")
    p.add_argument("--json", action="store_true", help="print the written path and size as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from fowt.cli import print_json
    from fowt.coupling.output import export_csv, read_run

    r = read_run(args.run)
    out = Path(args.output) if args.output else r.path.with_suffix(".csv")
    if out.name.endswith(".h5.csv"):
        out = out.with_name(out.name.replace(".h5.csv", ".csv"))
    from fowt.io import output_file

    output_file(out)
    names = [c.strip() for c in args.channels.split(",")] if args.channels else None
    if names:
        for n in names:
            r[n]  # raises InputError naming the nearest channel
    export_csv(r, out, names)
    if args.json:
        print_json({"csv": str(out), "rows": int(r.time.size)})
    else:
        print(f"wrote {out} ({r.time.size} rows)")
    return 0
