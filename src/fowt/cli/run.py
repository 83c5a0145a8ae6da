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


def resume_command(args, out_dir: Path, in_case_dir: bool) -> str:
    """The exact command that continues this run from its checkpoint (``in_case_dir``: the run went into the
    case's own directory, else ``out_dir`` holds the case it ran)."""
    import shlex

    target = args.case if in_case_dir else str(out_dir)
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
    import time

    import numpy as np

    from fowt.cases.case import CASE_FILE, load_case
    from fowt.cli import print_json
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import RUN_FILES, existing_run, read_run
    from fowt.errors import FowtError, InputError, ResultExistsError
    from fowt.io import output_directory

    if args.overwrite and args.restart:
        raise InputError("--overwrite", "with --restart", "one of them: --restart continues the run in place, "
                         "--overwrite replaces it")
    default = None
    if args.case is None:   # the default case, run in (and written into) -o or ./fowt-default/
        from fowt.coupling.les import default_les_case

        args.case = str(Path(args.output) if args.output else Path("fowt-default"))
        if not (Path(args.case) / CASE_FILE).exists():
            default = default_les_case()
    case = default if default is not None else load_case(args.case)
    case_dir = Path(args.case) if Path(args.case).is_dir() or default is not None else Path(args.case).parent
    out_dir = Path(args.output) if args.output else case_dir
    output_directory(out_dir)   # a path that cannot be written: an error before any work
    if args.model:
        case = case.replace(model=args.model)
    # the case as run, for the run directory (which always holds the case it ran) when that is not the case's
    ran = case
    if args.duration is not None and round(args.duration / case.dt) >= 1:   # as the loop rounds it to steps
        ran = case.replace(duration=round(args.duration / case.dt) * case.dt)
    ran = _portable(ran, case_dir)
    writes_case = default is not None or out_dir.resolve() != case_dir.resolve()
    if not args.restart:
        # never replace a result silently: the run files, or another case's case.yaml in the output directory
        held = existing_run(out_dir)
        other = None
        if writes_case and default is None and (out_dir / CASE_FILE).exists():
            try:
                if load_case(out_dir).to_dict() != ran.to_dict():
                    other = f"{CASE_FILE} of another case"
            except FowtError:
                other = f"a {CASE_FILE} fowt cannot read"
        if (held or other) and not args.overwrite:
            raise ResultExistsError(f"{out_dir} already holds {'a run: ' + held if held else other}"
                                    f"{'; and ' + other if held and other else ''}; --overwrite replaces it"
                                    + (", --restart continues it" if held else ""))
        if args.overwrite:
            for name in RUN_FILES:
                (out_dir / name).unlink(missing_ok=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    if writes_case:
        ran.write(out_dir)
    sim = build_simulation(case)
    checkpoint = out_dir / "checkpoint.h5"
    def stamp():   # checkpoints are written atomically (a new file each time): inode and mtime tell a new one
        st = checkpoint.stat() if checkpoint.exists() else None
        return None if st is None else (st.st_ino, st.st_mtime_ns)

    before = stamp()
    t0 = time.perf_counter()
    try:
        path = run_simulation(sim, out_dir / "run.h5", checkpoint=checkpoint, duration=args.duration,
                              restart=args.restart, progress=not args.no_progress)
    except (KeyboardInterrupt, FowtError):
        # Ctrl-C or a guard stop: the loop wrote its last good state; say where, and how to go on from it
        if checkpoint.exists() and stamp() != before:
            print(f"fowt run: checkpoint {checkpoint}{_checkpoint_time(checkpoint)}; resume with: "
                  f"{resume_command(args, out_dir, not writes_case)}", file=sys.stderr)
        raise
    wall = time.perf_counter() - t0
    les_out = None
    if case.model == "les":
        from fowt.coupling.les import write_les_outputs

        les_out = write_les_outputs(sim, out_dir, path)
    r = read_run(path)
    summary = {"output": str(path), "checkpoint": str(checkpoint), "case": case.name,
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


def _portable(case, case_dir: Path):
    """The case with relative paths (``turbine:``, ``control.discon_library``, ``control.discon_infile``) made
    absolute (from the case directory), so that its copy in another run directory names the same files."""
    import dataclasses

    from fowt.cases.presets import TURBINES

    def absolute(name: str) -> str:
        p = case_dir / name
        return str(p.resolve()) if name and not Path(name).is_absolute() and p.exists() else name

    c = case.control   # the DISCON library and its input file are paths from the case directory too
    control = dataclasses.replace(c, discon_library=absolute(c.discon_library),
                                  discon_infile=absolute(c.discon_infile))
    if control != c:
        case = case.replace(control=control)
    if case.turbine in TURBINES:
        return case
    return case.replace(turbine=absolute(case.turbine))
