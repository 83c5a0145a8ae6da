"""``fowt dlc``: design-load-case batches (IEC 61400-3-1) - write the case table, run it on Dask, report."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("dlc", help="design-load-case batches: case table, Dask runs, fatigue and extremes",
                       description="IEC 61400-3-1 design-load-case batches (docs/dlc.md). 'new' writes one case "
                                   "directory per (DLC, wind speed, sea state, yaw error, seed) and a manifest; "
                                   "'run' runs the batch on Dask distributed (resumable); 'report' writes the "
                                   "batch report (lifetime DELs, extremes, load rose, worst cases); 'status' "
                                   "lists complete/failed/missing cases.")
    dsub = p.add_subparsers(dest="dlc_command", metavar="ACTION")

    n = dsub.add_parser("new", help="write the DLC case table (case directories + manifest.csv)")
    n.add_argument("--standard", default="iec61400-3", choices=["iec61400-3"], help="design standard")
    n.add_argument("--dlc", default="1.2", help="comma list of DLCs: 1.1, 1.2, 1.6, 6.1 (default 1.2)")
    n.add_argument("--class", dest="turbine_class", default="IB",
                   help="IEC wind-turbine class and turbulence category, e.g. IB (V_ref 50 m/s, I_ref 0.14)")
    n.add_argument("--wind", default="4:24:2", help="hub-height wind speeds (m/s): start:stop:step or a list")
    n.add_argument("--seeds", type=int, default=6, help="turbulence/wave seeds per condition (default 6)")
    n.add_argument("--yaw", default=None, help="yaw errors (deg) for every DLC, overriding each DLC's own "
                                                 "(6.1: -8,0,8; others 0)")
    n.add_argument("--duration", type=float, default=600.0, help="analysed time per case (s), default 600")
    n.add_argument("--transient", type=float, default=60.0,
                   help="start-up time simulated before it and left out of every statistic (s), default 60")
    n.add_argument("--output-every", type=int, default=5, help="output every n coupling steps (default 5: 20 Hz)")
    n.add_argument("--site", default="oc3", help="'oc3' (default site table) or a CSV site table (docs/dlc.md)")
    n.add_argument("--hs50", type=float, default=None, help="50-year Hs (m) for a CSV site table")
    n.add_argument("--tp50", type=float, default=None, help="50-year Tp (s) for a CSV site table")
    n.add_argument("--wind-model", choices=["turbulent", "steady"], default="turbulent",
                   help="turbulent boxes (default) or steady power-law wind (screening)")
    n.add_argument("--sea-model", choices=["irregular", "regular"], default="irregular",
                   help="JONSWAP irregular sea (default) or a regular Airy wave of height Hs, period Tp")
    n.add_argument("--model", choices=["engineering", "les", "external"], default="engineering",
                   help="flow model of the cases (default engineering)")
    n.add_argument("-o", "--output", required=True, help="batch directory")
    n.add_argument("--overwrite", action="store_true",
                   help="rewrite case files of cases that already hold results (those results then rerun)")
    n.add_argument("--json", action="store_true", help="print the number of cases and paths as JSON")
    n.set_defaults(func=run_new)

    r = dsub.add_parser("run", help="run the batch on Dask (skips complete cases, reruns failed/missing)")
    r.add_argument("batch", help="batch directory (written by 'fowt dlc new')")
    r.add_argument("--scheduler", default="local",
                   help="local (a LocalCluster, default), dask://host:port (a running scheduler) or slurm "
                        "(dask-jobqueue SLURMCluster)")
    r.add_argument("--workers", type=int, default=None,
                   help="worker processes (local, default the CPU count) or Slurm jobs (default 10)")
    r.add_argument("--only", default=None, help="comma list of DLCs or case ids to run")
    r.add_argument("--wohler", default=None,
                   help="Wohler exponents per group, e.g. blade=10,tower=4,shaft=4,mooring=3 (the defaults)")
    r.add_argument("--openfast-out", action="store_true", help="also write run.out (OpenFAST text format)")
    r.add_argument("--quick-check", action="store_true",
                   help="check finished runs by size only (default: SHA-256 of run.h5)")
    r.add_argument("--partition", default=None, help="Slurm partition")
    r.add_argument("--account", default=None, help="Slurm account")
    r.add_argument("--walltime", default="04:00:00", help="Slurm wall time per worker job")
    r.add_argument("--memory", default="4GB", help="Slurm memory per worker job")
    r.add_argument("--dry-run", action="store_true", help="print what would run (and the Slurm job script)")
    r.add_argument("--no-report", action="store_true", help="do not write the batch report afterwards")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--json", action="store_true", help="print the run summary as JSON")
    r.set_defaults(func=run_run)

    rep = dsub.add_parser("report", help="write the batch report from the finished cases")
    rep.add_argument("batch", help="batch directory")
    rep.add_argument("--distribution", choices=["iec", "site", "table"], default="iec",
                     help="wind distribution of the lifetime DELs: IEC class Rayleigh (default), the site "
                          "Weibull, or the site table's probability column")
    rep.add_argument("--weibull", default=None, help="explicit Weibull A,k (m/s, -) at hub height")
    rep.add_argument("--json", action="store_true", help="print lifetime DELs and extremes as JSON")
    rep.set_defaults(func=run_report)

    st = dsub.add_parser("status", help="complete / failed / missing / corrupt cases of a batch")
    st.add_argument("batch", help="batch directory")
    st.add_argument("--json", action="store_true", help="print every case's status as JSON")
    st.set_defaults(func=run_status)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])


def _wohler(text):
    from fowt.errors import InputError
    from fowt.post.fatigue import DEFAULT_WOHLER

    if not text:
        return None
    out = {}
    for item in text.split(","):
        k, _, v = item.partition("=")
        if k not in DEFAULT_WOHLER:
            raise InputError("wohler", item, f"group=m with group one of {', '.join(DEFAULT_WOHLER)}")
        try:
            out[k] = float(v)
        except ValueError:
            raise InputError("wohler", item, "group=m with m a number > 0") from None
        if out[k] <= 0:
            raise InputError("wohler", item, "m > 0")
    return out


def run_new(args) -> int:
    from pathlib import Path

    from fowt.cases.dlc import BatchOptions, oc3_site, read_site_csv, write_batch
    from fowt.cli import parse_range, print_json
    from fowt.errors import InputError

    if args.seeds < 1:
        raise InputError("seeds", args.seeds, ">= 1")
    if args.duration <= 0 or args.transient < 0:
        raise InputError("duration/transient", (args.duration, args.transient), "duration > 0 s, transient >= 0 s")
    winds = tuple(parse_range(args.wind, "wind"))
    yaws = tuple(parse_range(args.yaw, "yaw")) if args.yaw else None
    dlcs = tuple(d.strip() for d in args.dlc.split(",") if d.strip())
    if args.site == "oc3":
        site = oc3_site(winds)
    elif Path(args.site).is_file():
        site = read_site_csv(args.site, hs50=args.hs50, tp50=args.tp50)
    else:
        raise InputError("site", args.site, "'oc3' or the path of a CSV site table")
    opts = BatchOptions(standard=args.standard, dlcs=dlcs, turbine_class=args.turbine_class, wind_speeds=winds,
                        seeds=args.seeds, duration=args.duration, transient=args.transient,
                        output_every=args.output_every, wind_model=args.wind_model, sea_model=args.sea_model,
                        model=args.model, yaw_errors=yaws, site=args.site)
    out = write_batch(args.output, opts, site, overwrite=args.overwrite)
    if args.json:
        print_json({"root": out["root"], "manifest": out["manifest"], "n_cases": len(out["cases"])})
    else:
        print(f"wrote {len(out['cases'])} cases under {out['root']} (manifest {out['manifest']}); "
              f"run with: fowt dlc run {args.output}")
    return 0


def run_run(args) -> int:
    from fowt.cli import print_json
    from fowt.coupling import batch

    only = set(args.only.split(",")) if args.only else None
    slurm = {"partition": args.partition, "account": args.account, "walltime": args.walltime,
             "memory": args.memory}
    if args.dry_run:
        status = batch.plan(args.batch, verify=not args.quick_check, only=only)
        todo = {cid: st for cid, st in status.items() if st[0] != "complete"}
        info = {"total": len(status), "to_run": len(todo), "cases": {c: s[0] for c, s in todo.items()}}
        if args.scheduler == "slurm":
            cluster = batch.slurm_cluster(workers=args.workers or 10, **slurm)
            info["job_script"] = cluster.job_script()
            cluster.close()
        if args.json:
            print_json(info)
        else:
            print(f"{info['to_run']} of {info['total']} cases to run")
            if "job_script" in info:
                print(info["job_script"])
        return 0
    summary = batch.run_batch(args.batch, scheduler=args.scheduler, workers=args.workers,
                              progress=not args.no_progress, wohler=_wohler(args.wohler),
                              openfast_out=args.openfast_out, verify=not args.quick_check, only=only, slurm=slurm)
    report = None
    if not args.no_report and summary["complete"]:
        from fowt.post.dlc_report import summarise_batch

        report = summarise_batch(args.batch)
    if args.json:
        print_json({k: summary[k] for k in ("total", "skipped", "ran", "complete", "failed", "wall_s")} |
                   {"report": report["html"] if report else None})
    else:
        print(f"{summary['complete']} of {summary['total']} cases complete ({summary['skipped']} skipped, "
              f"{summary['ran']} run in {summary['wall_s']:.1f} s)" + (f"; report {report['html']}" if report else ""))
        for cid, err in summary["failed"].items():
            print(f"  {cid} failed: {err}")
    return 1 if summary["failed"] else 0


def run_report(args) -> int:
    from fowt.cli import parse_range, print_json
    from fowt.errors import InputError
    from fowt.post.dlc_report import summarise_batch

    weibull = None
    if args.weibull:
        w = parse_range(args.weibull, "weibull")
        if len(w) != 2:
            raise InputError("weibull", args.weibull, "A,k (scale m/s, shape)")
        weibull = (w[0], w[1])
    s = summarise_batch(args.batch, distribution=args.distribution, weibull=weibull)
    if args.json:
        print_json({"html": s["html"], "markdown": s["markdown"], "lifetime_del": s["lifetime_del"],
                    "extremes": s["extremes"], "not_complete": s["not_complete"],
                    "figures": [f["path"] for f in s["figures"]]})
    else:
        print(f"report: {s['html']} ({s['n_complete']} of {s['n_cases']} cases)")
    return 0


def run_status(args) -> int:
    from collections import Counter

    from fowt.cli import print_json
    from fowt.coupling.batch import plan

    status = plan(args.batch)
    if args.json:
        print_json({cid: {"status": s, "reason": r} for cid, (s, r) in status.items()})
    else:
        counts = Counter(s for s, _ in status.values())
        print(", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
        for cid, (s, r) in status.items():
            if s != "complete":
                print(f"  {cid}: {s} ({r})")
    return 0
