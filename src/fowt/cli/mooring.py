"""``fowt mooring``: quasi-static mooring loads (piecewise-extrapolation lines) at a platform offset."""

from __future__ import annotations


import numpy as np


def register(subparsers) -> None:
    p = subparsers.add_parser("mooring", help="mooring line tensions and the 6-vector load at an offset",
                              description=__doc__)
    p.add_argument("--platform", default="oc3hywind", help="platform preset (default oc3hywind)")
    p.add_argument("--offset", default="0,0,0,0,0,0",
                   help="x,y,z (m), roll,pitch,yaw (deg) of the platform reference point (default zeros)")
    p.add_argument("--segments", type=int, default=None, help="segments per line (default 50)")
    p.add_argument("--stiffness", action="store_true", help="add the 6 x 6 stiffness by central differences")
    p.add_argument("--png", default=None, help="also draw the line shapes (plan and elevation) to this PNG")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def parse_offset(text: str) -> np.ndarray:
    """'x,y,z,roll,pitch,yaw' in m and deg -> pose in m and rad."""
    from fowt.cli import parse_range
    from fowt.errors import InputError

    vals = parse_range(text, "offset")
    if len(vals) != 6:
        raise InputError("offset", text, "6 comma-separated numbers: x,y,z (m), roll,pitch,yaw (deg)")
    q = np.array(vals, dtype=float)
    q[3:] = np.deg2rad(q[3:])
    return q


def _run(args) -> int:
    from fowt.cases.platform import platform as get_platform
    from fowt.cli import drop_noise, format_number, print_json
    from fowt.errors import InputError
    from fowt.mooring import DEFAULT_SEGMENTS, MooringSystem

    plat = get_platform(args.platform)
    if plat.mooring is None:
        raise InputError("platform", args.platform, "a platform with a mooring system")
    q = parse_offset(args.offset)
    if args.segments is not None and args.segments <= 0:
        raise InputError("--segments", args.segments, "a positive number of segments per line")
    ms = MooringSystem.from_definition(plat.mooring, n_segments=args.segments or DEFAULT_SEGMENTS)
    res = ms.solve(q)
    out = {"lines": [{"fairlead_tension_N": float(res.fairlead_tension[i]), "H_N": float(res.H[i]),
                      "V_N": float(res.V[i]), "anchor_tension_N": float(res.anchor_tension[i]),
                      "laid_length_m": float(res.laid_length[i])} for i in range(len(res.H))],
           "force": res.force.tolist()}
    if args.stiffness:  # round-off of the central differences dropped (fowt.cli.drop_noise)
        out["stiffness"] = drop_noise(ms.stiffness(q)).tolist()
    if args.png:
        from fowt.post.plots import plot_mooring_shapes

        plot_mooring_shapes(ms, q, args.png, f"{args.platform} mooring at offset {args.offset} (m, deg)")
        out["png"] = args.png
    if args.json:
        print_json(out)
        return 0
    print(f"platform {args.platform}, offset {args.offset} (m, deg)")
    for i, ln in enumerate(out["lines"]):
        print(f"  line {i + 1}: fairlead tension {ln['fairlead_tension_N'] / 1e3:10.2f} kN  (H {ln['H_N'] / 1e3:.2f}, "
              f"V {ln['V_N'] / 1e3:.2f} kN), anchor {ln['anchor_tension_N'] / 1e3:.2f} kN, laid "
              f"{ln['laid_length_m']:.2f} m")
    f = np.asarray(res.force, dtype=float)
    f = np.where(np.abs(f) < 1e-9 * np.abs(f).max(), 0.0, f) + 0.0  # below the line solver's tolerance
    print("  force (N): " + ", ".join(format_number(x, 4) for x in f[:3]) + "; moment (N m): "
          + ", ".join(format_number(x, 4) for x in f[3:]))
    if args.stiffness:
        print("  stiffness K = -dF/dq, rows Fx Fy Fz Mx My Mz, columns x y z (m) roll pitch yaw (rad):")
        for row in out["stiffness"]:
            print("   " + " ".join(f"{format_number(x):>12}" for x in row))
    return 0
