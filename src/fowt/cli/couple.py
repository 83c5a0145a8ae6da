"""``fowt couple CASE_FOAM``: run a case written by ``fowt foam`` with OpenFOAM solving the flow.

fowt starts OpenFOAM itself (serial, or decomposed under ``mpirun -np N ... -parallel``), talks to the
``fowtActuatorSource`` fvOption through the file or socket transport (docs/exchange_protocol.md) and runs
the coupled loop (:mod:`fowt.coupling.loop`) of the case's ``case.yaml`` with
:class:`fowt.coupling.external.ExternalFlow` as its flow model. Output: ``fowt_out/run.h5`` (the same HDF5
channels as every other run), ``fowt_out/checkpoint.h5`` (aligned with OpenFOAM's write interval) and
``fowt_out/exchange.h5`` (what crossed the boundary each step). Any fault (OpenFOAM died, stalled past the
timeout, sent a corrupt frame or a frame for another step) stops both sides: fowt prints the reason, keeps
the last consistent checkpoint, and exits with status 3. ``--restart`` continues from the checkpoint with
OpenFOAM restarted from the matching time directory. Ctrl-C: OpenFOAM writes the fields of fowt's checkpoint
time and ends; exit status 130.
"""

from __future__ import annotations

import sys
from pathlib import Path

EXIT_FAULT = 3


def register(subparsers) -> None:
    p = subparsers.add_parser("couple", help="run an OpenFOAM case (from `fowt foam`) coupled to fowt",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("case", metavar="CASE_FOAM", help="case directory written by `fowt foam`")
    p.add_argument("--transport", choices=("file", "socket"), default=None, help="exchange transport "
                   "(default: the case's)")
    p.add_argument("--address", default=None, help="socket address, tcp:127.0.0.1:PORT or unix:/path "
                   "(default: a free TCP port on 127.0.0.1)")
    p.add_argument("--np", type=int, default=1, dest="n_procs", help="MPI ranks (decomposes the case; "
                   "method simple)")
    p.add_argument("--steps", type=int, default=None, help="total coupled steps of the run, end time = steps x "
                   "dt (default: the case's; a restart continues to it)")
    p.add_argument("--timeout", type=float, default=None, help="seconds any exchange wait may take")
    p.add_argument("--restart", action="store_true", help="continue from fowt_out/checkpoint.h5 (OpenFOAM "
                   "restarts from the matching time directory)")
    p.add_argument("--out", default=None, help="output directory (default CASE_FOAM/fowt_out)")
    p.add_argument("--overwrite", action="store_true", help="replace the run already in the output directory "
                   "(without it fowt refuses to)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_main)


def resume_command(args) -> str:
    """The exact ``fowt couple`` command that continues this run from its checkpoint."""
    import shlex

    cmd = ["fowt", "couple", str(args.case), "--restart"]
    for flag, value in (("--transport", args.transport), ("--np", args.n_procs if args.n_procs != 1 else None),
                        ("--steps", args.steps), ("--timeout", args.timeout), ("--out", args.out),
                        ("--address", args.address)):
        if value is not None:
            cmd += [flag, f"{value:g}" if isinstance(value, float) else str(value)]
    return " ".join(shlex.quote(c) for c in cmd)


def _main(args) -> int:
    from fowt.cli import print_json
    from fowt.coupling.openfoam import run_coupled

    case = Path(args.case)
    ckpt = (Path(args.out) if args.out else case / "fowt_out") / "checkpoint.h5"
    try:
        summary = run_coupled(case, transport=args.transport, n_procs=args.n_procs, n_steps=args.steps,
                              timeout=args.timeout, restart=args.restart, out_dir=args.out,
                              progress=not args.json, address=args.address, overwrite=args.overwrite)
    except KeyboardInterrupt:
        if ckpt.exists():
            print(f"fowt couple: checkpoint {ckpt}; resume with: {resume_command(args)}", file=sys.stderr)
        raise
    if args.json:
        print_json(summary)
    elif summary["status"] == "ok":
        print(f"fowt couple: {summary['steps_done']} steps -> {summary['output']} (exchange log "
              f"{summary['exchange_log']})")
    if summary["status"] != "ok":
        print(f"fowt couple: error: {summary['message']}", file=sys.stderr)
        print(f"fowt couple: checkpoint {summary['checkpoint']}, time series {summary['output']}, "
              f"OpenFOAM log {summary['log']}", file=sys.stderr)
        if summary["checkpoint"]:
            print(f"fowt couple: resume with: {resume_command(args)}", file=sys.stderr)
        return EXIT_FAULT
    return 0
