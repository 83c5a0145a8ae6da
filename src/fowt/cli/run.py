"""``fowt run``: run a case directory."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a case (coupled aero-hydro-servo-elastic simulation)",
                       description="Run the case in CASE_DIR (its case.yaml) with the chosen flow model; writes "
                                   "run.h5 (HDF5 channels) and checkpoint.h5 into the case directory or -o "
                                   "(with the case it ran as case.yaml). Without CASE_DIR, runs the default case "
                                   "(coarse OC3 case 1 on the built-in LES, 240 s, wake box to 8.5 D) in -o or "
                                   "./fowt-default/. "
                                   "A directory that already holds a run is not replaced without --overwrite; "
                                   "--restart continues it.")
    p.add_argument("case", nargs="?", default=None, help="case directory or case file")
    p.add_argument("--model", choices=["engineering", "les", "external"], default=None,
                   help="flow model (default: the case's)")
    p.add_argument("--duration", type=float, default=None, help="simulated time (s); default: the case's")
    p.add_argument("--restart", action="store_true", help="continue from the checkpoint of an earlier run")
    p.add_argument("--overwrite", action="store_true", help="replace the run already in the output directory "
                   "(without it fowt refuses to)")
    p.add_argument("-o", "--output", default=None, help="output directory (default: the case directory)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print a summary (paths, time, mean power) as JSON")
    p.set_defaults(func=run)


def resume_command(args, target: str) -> str:
    """The exact command that continues this run from its checkpoint (``target``: the case's own directory when
    the run went there, else the run directory, which holds the case it ran)."""
    import shlex

    cmd = ["fowt", "run", target, "--restart"]
    if args.model:
        cmd += ["--model", args.model]
    if args.duration is not None:
        cmd += ["--duration", f"{args.duration:g}"]
    return " ".join(shlex.quote(c) for c in cmd)


def _checkpoint_time(path: Path) -> str:
    try:
        import h5py

        with h5py.File(path, "r", locking=False) as h5:
            return f" (t = {float(h5.attrs['time_s']):g} s)"
    except (OSError, KeyError, ValueError):
        return ""


def run(args) -> int:
    import sys

    from fowt.cli import print_json
    from fowt.coupling.case_run import prepare_run
    from fowt.errors import FowtError

    job = prepare_run(args.case, args.output, model=args.model, duration=args.duration, restart=args.restart,
                      overwrite=args.overwrite)
    try:
        summary = job.execute(progress=not args.no_progress)
    except (KeyboardInterrupt, FowtError):
        # Ctrl-C or a guard stop: the loop wrote its last good state; say where, and how to go on from it
        if job.checkpoint_written():
            target = str(job.out_dir) if job.writes_case else job.case_arg
            print(f"fowt run: checkpoint {job.checkpoint}{_checkpoint_time(job.checkpoint)}; resume with: "
                  f"{resume_command(args, target)}", file=sys.stderr)
        raise
    if args.json:
        print_json(summary)
    else:
        print(f"wrote {summary['output']} ({summary['simulated_s']:.2f} s simulated in {summary['wall_s']:.1f} s)")
    return 0
