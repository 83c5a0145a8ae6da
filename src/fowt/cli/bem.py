"""``fowt bem``: steady BEM of a rotor at one operating point, or its Cp/Ct/Cq surface in ROSCO's format."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fowt.alm.performance import write_rotor_performance
from fowt.alm.tiploss import BEM_DEFAULT, TipLoss
from fowt.cli import parse_range, print_json
from fowt.errors import InputError

RPM = np.pi / 30.0


#: the BEM rotor's tip-loss choices on the command line, in the order --help lists them
_BEM_TIP_LOSS = (TipLoss.PRANDTL, TipLoss.SHEN, TipLoss.NONE)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bem", help="steady BEM rotor: power, thrust, torque; or a Cp/Ct/Cq surface for ROSCO",
        description="Steady blade-element momentum solution of a rotor (Prandtl tip/hub loss, Buhl correction). "
                    "One operating point by default; with --cp-surface the power, thrust and torque coefficient "
                    "tables over TSR and pitch, written in the rotor-performance text format ROSCO reads, plus "
                    "a PNG contour plot beside it.")
    p.add_argument("--turbine", default="nrel5mw", help="preset name or OpenFAST .fst file (default nrel5mw)")
    p.add_argument("--extrapolate-polars", action="store_true",
                   help="extend polars of an OpenFAST deck that do not cover -180..180 deg by Viterna's method")
    p.add_argument("--wind", type=float, default=11.4, help="wind speed, m/s (default 11.4)")
    p.add_argument("--rpm", type=float, default=12.1, help="rotor speed, rpm (default 12.1)")
    p.add_argument("--pitch", default=None, help="collective pitch, deg; with --cp-surface a range "
                   "start:stop:step or comma list (default 0, or -5:30:1 with --cp-surface)")
    p.add_argument("--yaw", type=float, default=0.0, help="yaw misalignment, deg (cosine model)")
    p.add_argument("--rho", type=float, default=None, help="air density, kg/m^3 (default: the turbine's)")
    p.add_argument("--sections", type=int, default=None, help="sections per blade (default 50)")
    p.add_argument("--tip-loss", choices=[m.value for m in _BEM_TIP_LOSS], default=BEM_DEFAULT.value,
                   help=f"tip-loss model (default {BEM_DEFAULT.value})")
    p.add_argument("--no-hub-loss", action="store_true", help="switch off Prandtl's hub loss")
    p.add_argument("--cp-surface", action="store_true", help="compute Cp/Ct/Cq tables over --tsr and --pitch")
    p.add_argument("--tsr", default="2:14:0.5", help="tip-speed ratios for --cp-surface (default 2:14:0.5)")
    p.add_argument("-o", "--output", default="Cp_Ct_Cq.txt",
                   help="rotor-performance file for --cp-surface (default Cp_Ct_Cq.txt); PNG written beside")
    p.add_argument("--no-plot", action="store_true", help="do not write the PNG contour plot")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fowt.alm.bem import bem_rotor, cp_surface
    from fowt.cases.openfast import load_openfast
    from fowt.cases.presets import TURBINES, turbine as get_turbine

    if args.extrapolate_polars and args.turbine not in TURBINES:
        turbine = load_openfast(args.turbine, extrapolate_polars=True)
    else:
        turbine = get_turbine(args.turbine)
    tip = TipLoss.parse(args.tip_loss, field="--tip-loss", allowed=_BEM_TIP_LOSS)
    if args.cp_surface:
        pitch_text = args.pitch if args.pitch is not None else "-5:30:1"
        pitch_deg = _check_pitch_deg(np.array(parse_range(pitch_text, "--pitch")), pitch_text)
        tsr = np.array(parse_range(args.tsr, "--tsr"))
        cp, ct, cq = cp_surface(turbine, tsr, np.deg2rad(pitch_deg), args.wind, n_sections=args.sections,
                                rho=args.rho, tip_loss=tip, hub_loss=not args.no_hub_loss)
        out = Path(args.output)
        write_rotor_performance(out, turbine.name, pitch_deg, tsr, args.wind, cp, ct, cq)
        png = None
        if not args.no_plot:
            png = out.with_suffix(".png")
            from fowt.post.plots import plot_cp_surface

            plot_cp_surface(png, turbine.name, pitch_deg, tsr, cp, ct)
        i, j = np.unravel_index(np.argmax(cp), cp.shape)
        summary = {"file": str(out), "plot": None if png is None else str(png), "cp_max": float(cp[i, j]),
                   "tsr_at_cp_max": float(tsr[j]), "pitch_deg_at_cp_max": float(pitch_deg[i]),
                   "n_pitch": int(pitch_deg.size), "n_tsr": int(tsr.size)}
        if args.json:
            print_json(summary)
        else:
            print(f"wrote {out}" + (f" and {png}" if png else ""))
            print(f"peak Cp {cp[i, j]:.4f} at TSR {tsr[j]:.2f}, pitch {pitch_deg[i]:.2f} deg")
        return 0
    try:
        pitch = float(args.pitch if args.pitch is not None else 0.0)
    except ValueError:
        raise InputError("--pitch", args.pitch, "one angle in degrees (ranges only with --cp-surface)") from None
    _check_pitch_deg(np.array([pitch]), args.pitch)
    r = bem_rotor(turbine, args.wind, args.rpm * RPM, np.deg2rad(pitch), n_sections=args.sections, rho=args.rho,
                  tip_loss=tip, hub_loss=not args.no_hub_loss, yaw=np.deg2rad(args.yaw))
    result = {"power_W": r.power, "thrust_N": r.thrust, "torque_Nm": r.torque, "cp": r.cp, "ct": r.ct,
              "tsr": r.tsr, "converged": r.converged}
    if args.json:
        print_json(result)
    else:
        print(f"{turbine.name}: V = {args.wind:g} m/s, {args.rpm:g} rpm, pitch {pitch:g} deg (TSR {r.tsr:.3f})")
        print(f"  power  {r.power / 1e6:10.4f} MW     Cp {r.cp:.4f}")
        print(f"  thrust {r.thrust / 1e3:10.2f} kN     Ct {r.ct:.4f}")
        print(f"  torque {r.torque / 1e3:10.2f} kN m")
        if not r.converged:
            print("  warning: some sections did not converge (see the warning above)")
    return 0


def _check_pitch_deg(pitch_deg: np.ndarray, text) -> np.ndarray:
    """The command line speaks degrees: reject pitch outside -90..90 deg here, before the library (radians)."""
    if not np.isfinite(pitch_deg).all() or (np.abs(pitch_deg) > 90.0).any():
        raise InputError("--pitch", text, "blade pitch within -90..90 deg")
    return pitch_deg
