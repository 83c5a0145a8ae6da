"""``fowt report``: HTML + Markdown report of a run, a case or a sweep."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser(
        "report", help="write an HTML and Markdown report (figures, tables, case settings)",
        description="Write OUT/index.html and OUT/report.md with the figures in OUT/figures: case settings, fowt "
                    "version, grid and eps/dx, eps/c; load and motion time histories, statistics, spectra with "
                    "wave/1P/3P marks; wake deficit and TI planes, profiles at x/D = 1..8, centreline, centre and "
                    "width; Q-criterion iso-surfaces (PNG and VTK). With --vs: ratio maps R_Uw, R_TI with the "
                    "R = 1 contour and statistic ratios. A sweep directory (run files and/or a summary CSV) gets "
                    "its summary table and on/off ratio bar charts against wind speed and sea state.")
    p.add_argument("path", help="run file (.h5), run/case directory, OpenFOAM case or sweep directory")
    p.add_argument("--vs", default=None, help="second run/case/sweep to compare with (e.g. controllers off)")
    p.add_argument("-o", "--output", default="report", help="output directory (default: report)")
    p.add_argument("--t-start", type=float, default=None,
                   help="discard the transient before this time (s) in statistics and spectra "
                        "(default: run attribute transient_s, else none)")
    p.add_argument("--ti", choices=("streamwise", "three_component"), default="streamwise",
                   help="turbulence-intensity definition (default: streamwise)")
    p.add_argument("--diameter", type=float, default=None, help="rotor diameter D (m); default from metadata")
    p.add_argument("--hub", default=None, help="hub position x,y,z (m), e.g. --hub=-5,0,90; default from metadata")
    p.add_argument("--u-in", type=float, default=None, help="inflow speed for deficit and TI (m/s)")
    p.add_argument("--q-level", type=float, default=None,
                   help="Q iso-level (1/s^2); default 2 %% of the 99.9th percentile of positive Q")
    p.add_argument("--no-progress", action="store_true", help="no progress line (it goes to stderr)")
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from fowt.cli import parse_point, print_json
    from fowt.post.report import build_report

    hub = parse_point(args.hub, "--hub")
    res = build_report(args.path, args.output, vs=args.vs, t_start=args.t_start, ti_kind=args.ti,
                       diameter=args.diameter, hub=hub, u_in=args.u_in, q_level=args.q_level,
                       progress=not args.no_progress)
    if args.json:
        print_json(res)
    else:
        print(f"wrote {res['html']} and {res['markdown']} ({len(res['figures'])} figures)")
        for w in res["warnings"]:
            print(f"note: {w}")
    return 0
