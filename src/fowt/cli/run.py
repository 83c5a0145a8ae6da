"""``fowt run``: run a case directory."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a case (coupled aero-hydro-servo-elastic simulation)",
                       description="Run the case in CASE_DIR (its case.yaml) with the chosen flow model; writes "
                                   "run.h5 (HDF5 channels) and checkpoint.h5 into the case directory or -o. "
                                   "Without CASE_DIR, runs the default case in ./fowt-default/ "
                                   "(coarse OC3 case 1 on the built-in LES, 240 s, wake box to 8.5 D).")
    p.add_argument("case", nargs="?", default=None, help="case directory or case file")
    p.add_argument("--model", choices=["engineering", "les", "external"], default=None,
                   help="flow model (default: the case's)")
    p.add_argument("--duration", type=float, default=None, help="simulated time (s); default: the case's")
    p.add_argument("--restart", action="store_true", help="continue from the checkpoint of an earlier run")
    p.add_argument("-o", "--output", default=None, help="output directory (default: the case directory)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print a summary (paths, time, mean power) as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    import time

    import numpy as np

    from fowt.cases.case import CASE_FILE, load_case
    from fowt.cli import print_json
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run

    if args.case is None:
        from fowt.coupling.builtin import default_les_case

        case_dir = Path("fowt-default")
        if not (case_dir / CASE_FILE).exists():
            default_les_case().write(case_dir)
        args.case = str(case_dir)
    case = load_case(args.case)
    case_dir = Path(args.case) if Path(args.case).is_dir() else Path(args.case).parent
    out_dir = Path(args.output) if args.output else case_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.model:
        case = case.replace(model=args.model)
    sim = build_simulation(case)
    t0 = time.perf_counter()
    path = run_simulation(sim, out_dir / "run.h5", checkpoint=out_dir / "checkpoint.h5", duration=args.duration,
                          restart=args.restart, progress=not args.no_progress)
    wall = time.perf_counter() - t0
    les_out = None
    if case.model == "les":
        from fowt.coupling.builtin import write_les_outputs

        les_out = write_les_outputs(sim, out_dir, path)
    r = read_run(path)
    summary = {"output": str(path), "checkpoint": str(out_dir / "checkpoint.h5"), "case": case.name,
               "model": case.model, "simulated_s": float(r.time[-1] + case.dt), "wall_s": wall,
               "mean_gen_power_W": float(np.mean(r["gen_power_W"])),
               "slots": {"platform": sim.platform is not None, "blades": sim.blades is not None,
                         "controllers": sim.control is not None},
               "les": les_out}
    if args.json:
        print_json(summary)
    else:
        print(f"wrote {path} ({summary['simulated_s']:.2f} s simulated in {wall:.1f} s)")
    return 0
