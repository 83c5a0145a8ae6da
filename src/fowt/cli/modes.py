"""``fowt modes``: natural frequencies and mode shapes of an isolated, cantilevered, rotating blade."""

from __future__ import annotations

import argparse

import numpy as np

from fowt.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "modes", help="blade natural frequencies and mode shapes (Euler-Bernoulli beam, flap/edge/torsion)",
        description="Natural frequencies of one blade, clamped at the hub radius, rotating at --rpm "
                    "(centrifugal stiffening with the hub offset, in-plane softening, structural twist "
                    "coupling). Each mode is classified flap (out of plane), edge (in plane) or torsion.")
    p.add_argument("--turbine", default="nrel5mw", help="preset name or OpenFAST .fst path (default nrel5mw)")
    p.add_argument("--rpm", type=float, default=None,
                   help="rotor speed in rpm (default: the turbine's rated rotor speed, 12.1 rpm for nrel5mw)")
    p.add_argument("--pitch", type=float, default=0.0, help="blade pitch in deg, positive to feather (default 0)")
    p.add_argument("--n", type=int, default=6, help="number of modes (default 6)")
    p.add_argument("--elements", type=int, default=30, help="number of beam elements (default 30)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--png", metavar="PATH", help="write the mode shapes as a PNG figure")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fowt.cases.presets import turbine as get_turbine
    from fowt.cli import print_json
    from fowt.struct.beam import BladeBeam

    if args.n < 1:
        raise InputError("--n", args.n, "a positive number of modes")
    if args.elements < 1:
        raise InputError("--elements", args.elements, "a positive number of elements")
    t = get_turbine(args.turbine)
    rpm = round(t.rated_rotor_speed * 30 / np.pi, 9) if args.rpm is None else float(args.rpm)
    if not np.isfinite(rpm) or rpm < 0:
        raise InputError("--rpm", args.rpm, "a rotor speed >= 0 rpm")
    beam = BladeBeam(t.blade_structure, hub_radius=t.geometry.hub_radius, n_elements=args.elements)
    modes = beam.modes(args.n, rotor_speed=rpm * np.pi / 30, pitch=np.deg2rad(args.pitch))
    if args.png:
        from fowt.post.plots import plot_blade_modes

        plot_blade_modes(modes, args.png, title=f"{t.name} blade modes at {rpm:.4g} rpm, pitch {args.pitch:g} deg")
    if args.json:
        print_json({"frequencies_Hz": [float(f) for f in modes.frequencies], "kinds": list(modes.kinds),
                    "turbine": t.name, "rpm": rpm, "pitch_deg": args.pitch, "n_elements": args.elements})
    else:
        print(f"{t.name} blade, {args.elements} elements, {rpm:.4g} rpm, pitch {args.pitch:g} deg")
        print(f"{'mode':>4} {'f (Hz)':>10}  kind     energy flap/edge/torsion")
        for i, (f, k, e) in enumerate(zip(modes.frequencies, modes.kinds, modes.energy), 1):
            print(f"{i:>4} {f:10.4f}  {k:<8} {e[0]:.2f}/{e[1]:.2f}/{e[2]:.2f}")
        if args.png:
            print(f"mode shapes written to {args.png}")
    return 0
