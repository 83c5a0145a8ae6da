"""NREL 5-MW rotor in uniform inflow on the built-in LES (issue 7): actuator-line power and thrust against the BEM
rotor at 11.4 m/s, 12.1 rpm, 0 deg, on dx = R/8, R/12 and R/16 (line kernel eps = 2 dx across the blade and
dx/2 along it, filtered lifting-line correction, no tip factor). Prints JSON: per resolution the means over the last revolution, their errors against BEM, the
change from R/8, the wall time and peak memory (tracemalloc of the whole run).

    PYTHONPATH=src python3 benchmarks/les_rotor.py [--resolutions 8 12 16] [--box 3 2 2] [--inlet 1.0]
                                                   [--duration 16] [--no-fllc] [--tip-loss shen|prandtl|none]
                                                   [--stretched] [--span-eps 0.5 | --isotropic] [--fllc-eps cross|span]

Also the BEM at the box's free-stream equivalent speed (Glauert's closed-channel blockage, the LES thrust):
``power_vs_bem_blocked`` compares the LES with the rotor the walls make it see.
"""

from __future__ import annotations

import argparse
import json
import resource
import tracemalloc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=float, nargs="+", default=[8.0, 12.0, 16.0], help="R / dx values")
    ap.add_argument("--box", type=float, nargs=3, default=[3.0, 2.0, 2.0], help="box length, width, height (D)")
    ap.add_argument("--inlet", type=float, default=1.0, help="rotor distance from the inlet (D)")
    ap.add_argument("--duration", type=float, default=16.0, help="simulated time (s)")
    ap.add_argument("--no-fllc", action="store_true", help="without the filtered lifting-line correction")
    ap.add_argument("--tip-loss", default="none", choices=["shen", "prandtl", "none"],
                    help="tip factor on top of the line (default none: the FLLC models the tip vortex)")
    ap.add_argument("--span-eps", type=float, default=0.5, help="line kernel: eps along the blade (in dx)")
    ap.add_argument("--isotropic", action="store_true", help="isotropic 2 dx Gaussian instead of the line kernel")
    ap.add_argument("--fllc-eps", default="cross", choices=["cross", "span"], help="eps the FLLC removes")
    ap.add_argument("--stretched", action="store_true", help="dz = dx only around the rotor, stretched beyond")
    args = ap.parse_args()

    from fowt.alm import TipLoss
    from fowt.cases.presets import nrel5mw
    from fowt.coupling.les.validation import uniform_inflow_rotor

    t = nrel5mw()
    out = {"case": "NREL 5-MW, 11.4 m/s uniform, 12.1 rpm, 0 deg, rigid, no tower/nacelle", "runs": []}
    base = None
    for n in args.resolutions:
        tracemalloc.start()
        r = uniform_inflow_rotor(t, cells_per_radius=n, duration=args.duration, fllc=not args.no_fllc,
                                 tip_loss=TipLoss.parse(args.tip_loss, field="--tip-loss"),
                                 box=tuple(args.box), inlet_distance=args.inlet, stretched=args.stretched,
                                 span_eps=None if args.isotropic else args.span_eps, fllc_eps=args.fllc_eps,
                                 progress=True)
        r["peak_traced_MB"] = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        r["power_vs_bem"] = r["power_W"] / r["bem_power_W"] - 1.0
        r["thrust_vs_bem"] = r["thrust_N"] / r["bem_thrust_N"] - 1.0
        r["power_vs_bem_blocked"] = r["power_W"] / r["bem_power_blocked_W"] - 1.0
        r["thrust_vs_bem_blocked"] = r["thrust_N"] / r["bem_thrust_blocked_N"] - 1.0
        r["power_change_last_rev"] = r["power_W"] / r["power_prev_rev_W"] - 1.0
        if base is None:
            base = r
        r["power_change_from_first"] = r["power_W"] / base["power_W"] - 1.0
        r["thrust_change_from_first"] = r["thrust_N"] / base["thrust_N"] - 1.0
        out["runs"].append(r)
        print(json.dumps(r), flush=True)
    out["max_rss_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
