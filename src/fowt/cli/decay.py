"""``fowt decay``: free decay of the floating system in still water without wind (:mod:`fowt.coupling.decay`).

The whole OC3-Hywind system is one rigid body loaded by gravity, hydrostatics (linear by default, or nonlinear
on the instantaneous wetted mesh), Morison drag and added mass, the platform's additional damping and yaw spring,
and the quasi-static mooring; it starts from the static equilibrium displaced in one DoF and reports the natural
period (mean spacing of up-crossings) and the damping ratio (logarithmic decrement).
"""

from __future__ import annotations

import argparse

from fowt.coupling.decay import DEFAULT_OFFSET, DOFS, FloatingSystem, free_decay


def register(subparsers) -> None:
    p = subparsers.add_parser("decay", help="free decay of the floating system in still water",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--platform", default="oc3hywind", help="platform preset (default oc3hywind)")
    p.add_argument("--turbine", default="nrel5mw_oc3", help="turbine preset or .fst (default nrel5mw_oc3)")
    p.add_argument("--dof", required=True, choices=DOFS)
    p.add_argument("--offset", type=float, default=None,
                   help="initial offset from equilibrium, m or deg (defaults: " +
                        ", ".join(f"{k} {v:g}" for k, v in DEFAULT_OFFSET.items()) + ")")
    p.add_argument("--duration", type=float, default=None, help="simulated time (s)")
    p.add_argument("--dt", type=float, default=0.05, help="time step (s, default 0.05)")
    p.add_argument("--hydrostatics", choices=("linear", "nonlinear"), default="linear")
    p.add_argument("--png", nargs="?", const="", default=None, metavar="PATH",
                   help="write the time history to PATH (--png alone: decay_<dof>.png); without --png no "
                        "file is written")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it goes to stderr)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from fowt.cases.platform import platform as get_platform
    from fowt.cases.presets import turbine as get_turbine
    from fowt.cli import print_json

    system = FloatingSystem(get_platform(args.platform), get_turbine(args.turbine), hydrostatics=args.hydrostatics)
    res = free_decay(system, args.dof, offset=args.offset, duration=args.duration, dt=args.dt,
                     progress=not args.no_progress)
    png = None
    if args.png is not None:  # files only where the user asks for them
        png = args.png or f"decay_{args.dof}.png"
        from fowt.post.plots import plot_decay

        plot_decay(res, png)
    freqs, _, names = system.linear_modes(res.equilibrium)
    linear = float(freqs[names.index(args.dof)]) if args.dof in names else float("nan")
    out = {"dof": args.dof, "period_s": res.period_s, "frequency_Hz": 1.0 / res.period_s,
           "damping_ratio": res.damping_ratio, "linear_frequency_Hz": linear, "png": png}
    if args.json:
        print_json(out)
    else:
        print(f"{args.dof}: period {res.period_s:.3f} s ({1 / res.period_s:.5f} Hz; linearised model "
              f"{linear:.5f} Hz), damping ratio {res.damping_ratio:.4f}" + (f"; figure {png}" if png else ""))
    return 0
