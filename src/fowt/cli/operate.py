"""``fowt operate``: the steady operating curve of BEM rotor + rigid drivetrain + baseline controller on a fixed
platform, one steady state per wind speed."""

from __future__ import annotations

import argparse
from pathlib import Path

from fowt.cli import parse_range, print_json
from fowt.errors import InputError

COLUMNS = ("wind_mps", "rpm", "pitch_deg", "gen_power_W", "rotor_power_W", "thrust_N", "cp", "tsr", "region")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "operate", help="steady operating curve: rotor speed, pitch, power, thrust against wind speed",
        description="For each wind speed, the steady state of the BEM rotor, the rigid drivetrain and the "
                    "baseline generator-torque and blade-pitch controllers (Jonkman et al. 2009) on a fixed "
                    "platform. --method direct (default) solves the fixed point of the control laws (pitch on "
                    "its lower limit and the torque balance below rated; rated speed and the pitch that "
                    "balances the rated torque above); --method march integrates the controlled rotor in time "
                    "on the tabulated BEM rotor until it settles.")
    p.add_argument("--turbine", default="nrel5mw", help="preset name or OpenFAST .fst file (default nrel5mw)")
    p.add_argument("--wind", default="3:25:1", help="wind speeds, m/s: start:stop:step or comma list "
                   "(default 3:25:1)")
    p.add_argument("--controller", default="baseline",
                   help="built-in controller constants of the turbine: baseline or oc3 (default baseline)")
    p.add_argument("--method", choices=("direct", "march"), default="direct",
                   help="direct steady solve (default) or time marching to steady state")
    p.add_argument("--t-end", type=float, default=300.0, help="--method march: simulated time per wind, s")
    p.add_argument("--dt", type=float, default=0.02, help="--method march: time step, s (default 0.02)")
    p.add_argument("--sections", type=int, default=None, help="BEM sections per blade (default 50)")
    p.add_argument("--png", nargs="?", const="", default=None, metavar="PATH",
                   help="write a figure of the curves to PATH (--png alone: operating_curve_<turbine>_"
                        "<controller>.png); without --png no file is written")
    p.add_argument("--no-plot", action="store_true", help="no figure even with --png")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from fowt.cases.presets import turbine as get_turbine
    from fowt.coupling.bem_rotor import bem_operating_curve, marched_operating_curve

    winds = parse_range(args.wind, "--wind")
    if any(w <= 0 for w in winds):
        raise InputError("--wind", args.wind, "positive wind speeds (m/s)")
    turbine = get_turbine(args.turbine)
    constants = turbine.controller(args.controller)
    with tqdm(total=len(winds), desc="operating points", unit="wind", disable=None) as bar:
        if args.method == "direct":
            rows = bem_operating_curve(turbine, constants, winds, n_sections=args.sections, progress=bar)
        else:
            rows = marched_operating_curve(turbine, constants, winds, t_end=args.t_end, dt=args.dt,
                                           n_sections=args.sections, progress=bar)
    png = None
    if args.png is not None and not args.no_plot:  # files only where the user asks for them
        png = Path(args.png or f"operating_curve_{turbine.name}_{constants.name}.png")
        from fowt.post.plots import plot_operating_curve

        plot_operating_curve(png, rows, f"{turbine.name}, {constants.name} controller ({args.method})")
    if args.json:
        print_json({"turbine": turbine.name, "controller": constants.name, "method": args.method,
                    "plot": None if png is None else str(png), "points": rows})
    else:
        print(" ".join(f"{c:>13s}" for c in COLUMNS))
        for r in rows:
            print(" ".join(f"{r[c]:13.5g}" if not isinstance(r[c], str) else f"{r[c]:>13s}" for c in COLUMNS))
        if png is not None:
            print(f"wrote {png}")
    return 0
