"""Batch post-processing of a DLC batch: lifetime DELs, extremes with their case, worst cases, and the report.

:func:`summarise_batch` reads the manifest and every complete case's ``results.json`` and writes into
``<batch>/report/``: ``loads.csv`` (DEL, extremes and statistics of every load sensor per case),
``lifetime_del.csv``, ``extremes.csv``, ``report.md`` and ``report.html`` with the figures ``del_vs_wind.png``
(DEL against wind speed per DLC: every seed as a point, the seed mean as a line), ``load_rose.png`` (lifetime
DEL of the blade-root - or, with a flexible tower, tower-base - moment against direction) and
``extremes.png`` (design extremes per DLC).

Lifetime DELs use the fatigue DLCs (load type F, here DLC 1.2): the time fraction of wind-speed bin j is its
Weibull probability (IEC class Rayleigh with V_ave = 0.2 V_ref by default; the site's Weibull, a given one, or
the site table's ``probability`` column), normalised over the bins of the batch (time in power production),
shared equally between the seeds and yaw errors run at that speed. Extremes are the largest and smallest
value of each sensor over the ultimate DLCs with the case and time they occur; the design value multiplies
the characteristic value by the DLC's partial safety factor (no statistical extrapolation for DLC 1.1).
"""

from __future__ import annotations

import csv
import html
import json
import os
from collections import defaultdict
from pathlib import Path

import numpy as np

from fowt.errors import InputError
from fowt.post.fatigue import lifetime_del, rayleigh_for_class, weibull_bin_probability

#: plotting scale of units: SI unit -> (factor, display unit)
DISPLAY = {"N m": (1e-3, "kN m"), "N": (1e-3, "kN"), "W": (1e-3, "kW")}


def _display(unit: str) -> tuple[float, str]:
    return DISPLAY.get(unit, (1.0, unit or "-"))


def wind_fractions(speeds, batch: dict, distribution: str = "iec", weibull: tuple | None = None,
                   site_probability: dict | None = None) -> tuple[dict, str]:
    """{wind speed: time fraction} normalised over ``speeds`` and a sentence saying which distribution."""
    speeds = sorted(set(float(u) for u in speeds))
    if not speeds:
        return {}, "no fatigue cases"
    if distribution == "table" and not site_probability:
        raise InputError("distribution", "table", "a site table with a probability column (site.csv of the batch)")
    if distribution == "table":
        p = np.array([site_probability.get(u, 0.0) for u in speeds])
        how = "site table probabilities"
    else:
        if weibull is not None:
            scale, shape = weibull
            how = f"Weibull A = {scale:.3g} m/s, k = {shape:.3g}"
        elif distribution == "site":
            scale, shape = batch.get("weibull_scale_mps", 11.28), batch.get("weibull_shape", 2.0)
            how = f"site Weibull A = {scale:.3g} m/s, k = {shape:.3g}"
        else:
            from fowt.cases.dlc import VREF, parse_class

            wc, _ = parse_class(batch.get("options", {}).get("turbine_class", "IB"))
            scale, shape = rayleigh_for_class(VREF[wc])
            how = f"IEC class {wc} Rayleigh (V_ave = {0.2 * VREF[wc]:g} m/s)"
        p = weibull_bin_probability(speeds, scale, shape)
    total = float(np.sum(p))
    if total <= 0:
        raise InputError("wind distribution", how, "a non-zero probability over the batch's wind speeds")
    return {u: float(pi / total) for u, pi in zip(speeds, p)}, how + f", normalised over {len(speeds)} bins"


def summarise_batch(root: str | os.PathLike, *, distribution: str = "iec", weibull: tuple | None = None,
                    figures: bool = True, n_worst: int = 10) -> dict:
    from fowt.cases.dlc import DLCS, read_batch_options, read_manifest
    from fowt.coupling.batch import load_results, plan

    root = Path(root)
    rows = {r["case_id"]: r for r in read_manifest(root)}
    batch = read_batch_options(root)
    results = load_results(root)
    status = plan(root, verify=False)
    if not results:
        raise InputError("batch", str(root), "a DLC batch with finished cases (run it with 'fowt dlc run')")
    out_dir = root / "report"
    out_dir.mkdir(exist_ok=True)
    # -- per-case table -------------------------------------------------------------------------------------
    sensors = {}
    table = []
    for cid, res in results.items():
        r = rows[cid]
        for label, s in res["loads"]["sensors"].items():
            sensors.setdefault(label, s)
            table.append({"case_id": cid, "dlc": r["dlc"], "wind_speed_mps": r["wind_speed_mps"],
                          "yaw_error_deg": r["yaw_error_deg"], "seed": r["seed"], "sensor": label,
                          "unit": s["unit"], "wohler_m": s["wohler_m"], "del_1hz": s["del"], "mean": s["mean"],
                          "std": s["std"], "min": s["min"], "max": s["max"], "damage_rate": s["damage_rate"]})
    missing = sorted({m for res in results.values() for m in res["loads"].get("missing_sensors", [])})
    _write_csv(out_dir / "loads.csv", table)
    # -- lifetime DEL ---------------------------------------------------------------------------------------
    fatigue = [cid for cid in results if DLCS.get(rows[cid]["dlc"]) and DLCS[rows[cid]["dlc"]].load == "F"]
    by_speed = defaultdict(list)
    for cid in fatigue:
        by_speed[float(rows[cid]["wind_speed_mps"])].append(cid)
    site_prob = _site_probability(root)
    fractions, how = wind_fractions(by_speed, batch, distribution, weibull, site_prob)
    lifetime = {}
    for label, s in sensors.items():
        rates, fr = [], []
        for u, cids in by_speed.items():
            have = [c for c in cids if label in results[c]["loads"]["sensors"]]
            for c in have:
                rates.append(results[c]["loads"]["sensors"][label]["damage_rate"])
                fr.append(fractions[u] / len(have))
        if rates:
            lifetime[label] = {"unit": s["unit"], "wohler_m": s["wohler_m"],
                               "del_1hz": lifetime_del(rates, fr, s["wohler_m"]), "n_cases": len(rates)}
    _write_csv(out_dir / "lifetime_del.csv", [{"sensor": k} | v for k, v in lifetime.items()])
    rose = _lifetime_rose(results, by_speed, fractions)
    # -- extremes -------------------------------------------------------------------------------------------
    ultimate = [cid for cid in results if DLCS.get(rows[cid]["dlc"]) and DLCS[rows[cid]["dlc"]].load == "U"]
    pool = ultimate or list(results)
    extremes = {}
    candidates = []
    for cid in pool:
        psf = float(rows[cid].get("psf", 1.0) or 1.0)
        items = [(lab, s["unit"], s["max"], s["t_max"], s["min"], s["t_min"])
                 for lab, s in results[cid]["loads"]["sensors"].items()]
        items += [(lab, e["unit"], e["max"], e["t_max"], e["min"], e["t_min"])
                  for lab, e in results[cid]["loads"]["extremes"].items()]
        for lab, unit, vmax, tmax, vmin, tmin in items:
            e = extremes.setdefault(lab, {"unit": unit, "max": -np.inf, "min": np.inf})
            load = lab in sensors   # the partial safety factor applies to loads, not to motions
            if vmax > e["max"]:
                e.update(max=vmax, max_case=cid, max_t=tmax,
                         max_design=vmax * psf if load and vmax > 0 else None)
            if vmin < e["min"]:
                e.update(min=vmin, min_case=cid, min_t=tmin,
                         min_design=vmin * psf if load and vmin < 0 else None)
            if lab in sensors:
                candidates.append({"sensor": lab, "case_id": cid, "dlc": rows[cid]["dlc"], "unit": unit,
                                   "value": vmax if abs(vmax) >= abs(vmin) else vmin,
                                   "time_s": tmax if abs(vmax) >= abs(vmin) else tmin, "psf": psf})
    _write_csv(out_dir / "extremes.csv", [{"channel": k} | v for k, v in extremes.items()])
    worst = {}
    for c in candidates:
        worst.setdefault(c["sensor"], []).append(c)
    worst = {k: sorted(v, key=lambda c: -abs(c["value"] * c["psf"]))[:n_worst] for k, v in worst.items()}
    failed = {cid: reason for cid, (st, reason) in status.items() if st != "complete"}
    summary = {"root": str(root), "n_cases": len(rows), "n_complete": len(results), "not_complete": failed,
               "distribution": how, "fractions": fractions, "lifetime_del": lifetime, "extremes": extremes,
               "worst": worst, "missing_sensors": missing, "rose": rose, "figures": []}
    if figures:
        summary["figures"] = _figures(out_dir, results, rows, sensors, rose, extremes)
    md = _markdown(summary, batch, rows, sensors)
    from fowt.io import atomic_write

    atomic_write(out_dir / "report.md", md)
    atomic_write(out_dir / "report.html", _html(summary, md))
    atomic_write(out_dir / "summary.json", json.dumps(_jsonable({k: v for k, v in summary.items()}), indent=2))
    summary |= {"markdown": str(out_dir / "report.md"), "html": str(out_dir / "report.html"),
                "csv": str(out_dir / "loads.csv")}
    return summary


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _site_probability(root: Path) -> dict | None:
    p = root / "site.csv"
    if not p.exists():
        return None
    from fowt.cases.dlc import read_site_csv

    try:
        site = read_site_csv(p)
    except InputError:
        return None
    if site.probability is None:
        return None
    return {float(u): float(q) for u, q in zip(site.wind_speed, site.probability)}


def _lifetime_rose(results: dict, by_speed: dict, fractions: dict) -> dict | None:
    acc, meta = None, None
    for u, cids in by_speed.items():
        have = [c for c in cids if results[c]["loads"].get("rose")]
        for c in have:
            r = results[c]["loads"]["rose"]
            rates = np.asarray(r["damage_rate"]) * fractions[u] / len(have)
            acc = rates if acc is None else acc + rates
            meta = r
    if acc is None:
        return None
    m = meta["wohler_m"]
    return {"sensors": meta["sensors"], "theta_deg": meta["theta_deg"], "unit": meta["unit"], "wohler_m": m,
            "del_1hz": (acc ** (1.0 / m)).tolist()}


def _write_csv(path: Path, rows: list[dict]) -> None:
    from fowt.io import atomic_write

    if not rows:
        atomic_write(path, "")
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))

    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            for r in rows:
                w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

    atomic_write(path, write)


# -- figures -------------------------------------------------------------------------------------------------
def _figures(out_dir: Path, results, rows, sensors, rose, extremes) -> list[dict]:
    import matplotlib

    from fowt.cases.dlc import DLCS

    DLCS_PSF = {k: v.psf for k, v in DLCS.items()}

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fowt.io import atomic_write

    made = []

    def save(fig, name):
        info = {"path": str(out_dir / name), "axes": []}
        for ax in fig.axes:
            n = sum(int(np.isfinite(np.asarray(line.get_ydata(), float)).sum()) for line in ax.get_lines())
            n += sum(len(c.get_offsets()) for c in ax.collections)
            n += len(ax.patches)
            info["axes"].append({"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                                 "n_points": int(n)})
        fig.tight_layout()
        atomic_write(out_dir / name, lambda tmp: fig.savefig(tmp, dpi=100))
        plt.close(fig)
        made.append(info)

    # DEL against wind speed per DLC (operating DLCs; one panel per sensor kind)
    panels = [lab for lab in ("root_flap_b1", "root_edge_b1", "tower_base_fa", "tower_base_ss", "lss_torque",
                              "fairlead_tension_l1") if lab in sensors]
    operating = [cid for cid in results if rows[cid]["situation"] != "parked"]
    if panels and operating:
        ncol = 2
        nrow = int(np.ceil(len(panels) / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(11, 3.2 * nrow), squeeze=False)
        dlcs = sorted({rows[c]["dlc"] for c in operating})
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for ax, lab in zip(axes.ravel(), panels):
            f, unit = _display(sensors[lab]["unit"])
            for k, dlc in enumerate(dlcs):
                pts = [(rows[c]["wind_speed_mps"], results[c]["loads"]["sensors"][lab]["del"] * f)
                       for c in operating if rows[c]["dlc"] == dlc and lab in results[c]["loads"]["sensors"]]
                if not pts:
                    continue
                pts = np.array(sorted(pts))
                col = colors[k % len(colors)]
                ax.scatter(pts[:, 0], pts[:, 1], s=10, color=col, alpha=0.5)
                us = np.unique(pts[:, 0])
                ax.plot(us, [pts[pts[:, 0] == u, 1].mean() for u in us], "-o", ms=3, color=col,
                        label=f"DLC {dlc} (seed mean)")
            ax.set_xlabel("hub-height wind speed (m/s)")
            ax.set_ylabel(f"1 Hz DEL, m = {sensors[lab]['wohler_m']:g} ({unit})")
            ax.set_title(sensors[lab]["description"], fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        for ax in axes.ravel()[len(panels):]:
            ax.remove()
        save(fig, "del_vs_wind.png")
    # load rose
    if rose is not None:
        fig = plt.figure(figsize=(5.5, 5.5))
        ax = fig.add_subplot(projection="polar")
        f, unit = _display(rose["unit"])
        th = np.deg2rad(np.concatenate([rose["theta_deg"], np.asarray(rose["theta_deg"]) + 180.0,
                                        [rose["theta_deg"][0] + 360.0]]))
        d = np.concatenate([rose["del_1hz"], rose["del_1hz"], [rose["del_1hz"][0]]]) * f
        ax.plot(th, d, "-o", ms=3)
        ax.set_title(f"Lifetime load rose: {rose['sensors'][0]} / {rose['sensors'][1]}\n"
                     f"1 Hz DEL, m = {rose['wohler_m']:g} ({unit}); 0 deg = {rose['sensors'][0]}", fontsize=9)
        ax.set_xlabel(f"direction of the resolved moment (deg); radius: DEL ({unit})")
        save(fig, "load_rose.png")
    # extremes per DLC: |design value| (characteristic x PSF) of each load sensor, relative to the largest over
    # the DLCs shown (sensors differ in unit and size; the absolute values are in the report's table)
    labs = list(sensors)
    if labs:
        dlcs = sorted({rows[c]["dlc"] for c in results})
        vals = np.full((len(dlcs), len(labs)), np.nan)
        for k, dlc in enumerate(dlcs):
            for j, lab in enumerate(labs):
                v = [max(abs(results[c]["loads"]["sensors"][lab]["max"]),
                         abs(results[c]["loads"]["sensors"][lab]["min"])) * float(rows[c].get("psf", 1.0) or 1.0)
                     for c in results if rows[c]["dlc"] == dlc and lab in results[c]["loads"]["sensors"]]
                vals[k, j] = max(v) if v else np.nan
        scale = np.nanmax(vals, axis=0)
        scale[~(scale > 0)] = 1.0
        fig, ax = plt.subplots(figsize=(11, 4.2))
        width = 0.8 / max(1, len(dlcs))
        x = np.arange(len(labs))
        for k, dlc in enumerate(dlcs):
            ax.bar(x + k * width, vals[k] / scale, width, label=f"DLC {dlc} (PSF {DLCS_PSF.get(dlc, 1.0):g})")
        ax.set_xticks(x + width * (len(dlcs) - 1) / 2, labs, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel("|design extreme| / largest (-)")
        ax.set_xlabel("load sensor")
        ax.set_title("Design extremes (characteristic x PSF) per DLC, relative to the largest; values in the tables",
                     fontsize=9)
        ax.set_ylim(0.0, 1.3)
        ax.legend(fontsize=8, ncol=len(dlcs), loc="upper center")
        ax.grid(alpha=0.3, axis="y")
        save(fig, "extremes.png")
    return made


# -- text ----------------------------------------------------------------------------------------------------
def _fmt(v, unit):
    f, u = _display(unit)
    return f"{v * f:.4g} {u}"


def _markdown(s: dict, batch: dict, rows: dict, sensors: dict) -> str:
    from fowt.cases.dlc import DLCS

    opts = batch.get("options", {})
    dlcs = sorted({r["dlc"] for r in rows.values()})
    lines = ["# DLC batch report", "",
             f"Batch `{s['root']}`: {s['n_complete']} of {s['n_cases']} cases complete; standard "
             f"{opts.get('standard', 'iec61400-3')}, class {opts.get('turbine_class', '?')}, site "
             f"{batch.get('site', '?')}, wind model {opts.get('wind_model', '?')}, sea model "
             f"{opts.get('sea_model', '?')}, {opts.get('duration', '?')} s analysed after a "
             f"{opts.get('transient', '?')} s transient.", "",
             "| DLC | situation | wind | sea | load | PSF | cases | clause |", "|---|---|---|---|---|---|---|---|"]
    for d in dlcs:
        dd = DLCS.get(d)
        n = sum(1 for r in rows.values() if r["dlc"] == d)
        if dd:
            lines.append(f"| {d} | {dd.situation} | {dd.wind} | {dd.sea} | {dd.load} | {dd.psf:g} | {n} | {dd.clause} |")
    if s["not_complete"]:
        lines += ["", f"## Cases not complete ({len(s['not_complete'])})", ""]
        lines += [f"- `{cid}`: {reason}" for cid, reason in sorted(s["not_complete"].items())[:50]]
    if s["missing_sensors"]:
        lines += ["", "Sensors without a channel in these runs (not in the tables): "
                  + ", ".join(s["missing_sensors"]) + "."]
    lines += ["", "## Lifetime damage-equivalent loads (1 Hz)", "",
              f"Fatigue DLCs weighted by {s['distribution']}.", "",
              "| sensor | Wohler m | lifetime DEL | cases |", "|---|---|---|---|"]
    for lab, v in s["lifetime_del"].items():
        lines.append(f"| {lab} | {v['wohler_m']:g} | {_fmt(v['del_1hz'], v['unit'])} | {v['n_cases']} |")
    lines += ["", "## Extremes (characteristic value, case, time; design value = x PSF, loads only, in the direction of the extreme)", "",
              "| channel | max | case (t) | design max | min | case (t) | design min |", "|---|---|---|---|---|---|---|"]
    for lab, e in s["extremes"].items():
        if "max_case" not in e:
            continue
        dmax = "-" if e.get("max_design") is None else _fmt(e["max_design"], e["unit"])
        dmin = "-" if e.get("min_design") is None else _fmt(e["min_design"], e["unit"])
        lines.append(f"| {lab} | {_fmt(e['max'], e['unit'])} | `{e['max_case']}` ({e['max_t']:.1f} s) | "
                     f"{dmax} | {_fmt(e['min'], e['unit'])} | `{e['min_case']}` ({e['min_t']:.1f} s) | {dmin} |")
    lines += ["", "## Worst cases per load sensor (by |design value|)", ""]
    for lab, items in s["worst"].items():
        lines.append(f"**{lab}** ({sensors[lab]['description']}): " + "; ".join(
            f"`{c['case_id']}` {_fmt(c['value'], c['unit'])} at {c['time_s']:.1f} s (x{c['psf']:g})"
            for c in items[:5]))
        lines.append("")
    lines += ["## Figures", ""]
    for f in s["figures"]:
        name = Path(f["path"]).name
        lines += [f"![{name}]({name})", ""]
    return "\n".join(lines) + "\n"


def _html(s: dict, md: str) -> str:
    """The Markdown as simple HTML (tables, headings, images), no extra dependency."""
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>DLC batch report</title>",
           "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}img{max-width:100%}</style></head><body>"]
    table = []

    def flush():
        if table:
            out.append("<table>")
            for i, r in enumerate(table):
                if i == 1:
                    continue
                tag = "th" if i == 0 else "td"
                cells = [c.strip() for c in r.strip().strip("|").split("|")]
                out.append("<tr>" + "".join(f"<{tag}>{_inline(c)}</{tag}>" for c in cells) + "</tr>")
            out.append("</table>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("# "):
            out.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("!["):
            src = line[line.index("(") + 1:line.rindex(")")]
            out.append(f"<p><img src='{html.escape(src)}' alt='{html.escape(src)}'></p>")
        elif line.startswith("- "):
            out.append(f"<li>{_inline(line[2:])}</li>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    flush()
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _inline(text: str) -> str:
    t = html.escape(text)
    parts = t.split("`")
    t = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
    parts = t.split("**")
    return "".join(f"<b>{p}</b>" if i % 2 else p for i, p in enumerate(parts))
