"""Figures (matplotlib, Agg backend): time histories, spectra, ratio bars, wake planes, profiles, ratio maps; and
the figures of single commands: operating curve, Cp surface, blade modes, mooring line shapes, free decay.

Every figure has a title, axes with units and a legend where more than one line is drawn; every function
writes a PNG atomically (temp file + rename) and returns its path.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Sequence

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from fowt.post import timeseries as ts  # noqa: E402
from fowt.post.wake import TI_KINDS, RatioMap, WakePlane  # noqa: E402

_STYLES = ("-", "--", ":", "-.")
_DPI = 110
_DPI_COMMANDS = 120   # the figures of single commands (operating curve, Cp surface, modes, mooring, decay)


def _save(fig, path: str | Path, dpi: int = _DPI, bbox_inches: str | None = "tight", **savefig) -> Path:
    from fowt.io import atomic_write

    path = Path(path)
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches=bbox_inches, **savefig))
    finally:
        plt.close(fig)
    return path


def _labels(runs: Sequence[ts.Run], labels: Sequence[str] | None = None) -> list[str]:
    if labels is not None:
        return list(labels)
    labels = [r.case for r in runs]
    if len(set(labels)) < len(labels):
        labels = [f"{r.case} ({Path(r.path).parent.name}/{Path(r.path).stem})" for r in runs]
    return labels


_PREFIXED = ("N", "N m", "W", "Pa", "J")


def _scale(unit: str, data: np.ndarray) -> tuple[float, str]:
    """(factor, unit) so that factor * data reads in k/M/G units for N, N m, W (no offset exponents)."""
    finite = np.asarray(data)[np.isfinite(data)]
    if unit not in _PREFIXED or finite.size == 0:
        return 1.0, unit
    peak = float(np.max(np.abs(finite)))
    for fac, pre in ((1e-9, "G"), (1e-6, "M"), (1e-3, "k")):
        if peak * fac >= 1.0:
            return fac, pre + unit
    return 1.0, unit


def _legend_outside(ax, fontsize=8):
    handles, labs = ax.get_legend_handles_labels()
    if labs:
        ax.legend(fontsize=fontsize, loc="upper left", bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0)


def plot_time_histories(runs: Sequence[ts.Run], names: Sequence[str], title: str, path: str | Path,
                        t_start: float | None = None, labels: Sequence[str] | None = None) -> Path:
    """One panel per channel against time; columns (blades, lines) in colours, runs in line styles.

    Forces, moments and powers are shown in k/M/G units; legends sit to the right of the panels."""
    n = len(names)
    fig, axes = plt.subplots(n, 1, figsize=(12, 2.0 * n + 0.9), sharex=True, squeeze=False)
    labels = _labels(runs, labels)
    for ax, name in zip(axes[:, 0], names):
        ref = next(r for r in runs if name in r.channels)
        fac, unit = _scale(ref.units.get(name, ""), ref.channels[name])
        for k, (run, lab) in enumerate(zip(runs, labels)):
            if name not in run.channels:
                continue
            arr = run.channels[name].reshape(run.time.size, -1)
            cols = run.columns(name)
            for c in range(arr.shape[1]):
                parts = [p for p in (lab if len(runs) > 1 else "", cols[c] if c < len(cols) else "") if p]
                color = f"C{c}" if arr.shape[1] > 1 else f"C{k}"  # columns by colour, else runs by colour
                ax.plot(run.time, fac * arr[:, c], _STYLES[k % len(_STYLES)], color=color, lw=0.7,
                        label=", ".join(parts) or None)
        ax.set_ylabel(f"{ts.strip_unit(name).replace('_', ' ')}\n({unit or '-'})", fontsize=9)
        desc = ref.descriptions.get(name, "")
        ax.set_title(desc or ts.strip_unit(name).replace("_", " "), fontsize=9, loc="left")
        if t_start is not None:
            ax.axvline(t_start, color="grey", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
        _legend_outside(ax)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(f"{title} -- {' vs '.join(labels)}", fontsize=11)
    fig.tight_layout()
    return _save(fig, path)


def plot_small_multiples(runs: Sequence[ts.Run], name: str, path: str | Path, labels: Sequence[str] | None = None,
                         t_start: float | None = None, ncol: int | None = None) -> Path:
    """One channel of many runs (a sweep), one small panel per run in the order given, shared time and value
    axes so the panels compare at a glance; a 2-D channel shows its columns (blades, lines) in colours."""
    labels = _labels(runs, labels)
    n = len(runs)
    ncol = ncol or min(n, 5)
    nrow = int(np.ceil(n / ncol))
    ref = next(r for r in runs if name in r.channels)
    fac, unit = _scale(ref.units.get(name, ""), ref.channels[name])
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.1 * ncol, 2.0 * nrow + 0.9), sharex=True, sharey=True,
                             squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_visible(False)
            continue
        run = runs[k]
        ax.set_title(labels[k], fontsize=8, loc="left")
        ax.grid(alpha=0.3)
        if name not in run.channels:
            ax.text(0.5, 0.5, "not in this run", ha="center", va="center", transform=ax.transAxes, fontsize=8)
            continue
        arr = run.channels[name].reshape(run.time.size, -1)
        for c in range(arr.shape[1]):
            ax.plot(run.time, fac * arr[:, c], color=f"C{c}", lw=0.6)
        if t_start is not None:
            ax.axvline(t_start, color="grey", lw=0.8, ls=":")
        ax.tick_params(labelsize=7)
    for ax in axes[-1, :]:
        ax.set_xlabel("time (s)", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel(f"{unit or '-'}", fontsize=8)
    desc = ref.descriptions.get(name, "")
    fig.suptitle(f"{ts.strip_unit(name).replace('_', ' ')} ({unit or '-'})" + (f": {desc}" if desc else ""),
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_spectra(runs: Sequence[ts.Run], names: Sequence[str], title: str, path: str | Path,
                 t_start: float | None = None, labels: Sequence[str] | None = None) -> Path:
    """Welch PSD per channel (log-log) with the wave, 1P and 3P frequencies marked."""
    n = len(names)
    ncol = 2 if n > 1 else 1
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(7.4 * ncol, 2.8 * nrow + 0.8), squeeze=False)
    labels = _labels(runs, labels)
    marks = []
    base = runs[0]
    f1p = ts.rotor_frequency(base, t_start)
    fw = ts.wave_frequency(base, t_start)
    if fw:
        marks.append((fw, "wave", "tab:brown"))
    if f1p:
        marks.append((f1p, "1P", "tab:red"))
        marks.append((base.n_blades * f1p, f"{base.n_blades}P", "tab:purple"))
    for idx, name in enumerate(names):
        ax = axes[idx // ncol, idx % ncol]
        fac, unit = _scale(base.units.get(name, ""), base.channels[name]) if name in base.channels else (1.0, "")
        for k, (run, lab) in enumerate(zip(runs, labels)):
            if name not in run.channels:
                continue
            mask = run.window(t_start)
            arr = run.channels[name][mask].reshape(mask.sum(), -1)
            f, s = ts.psd(run.time[mask], fac * arr)
            s = s.reshape(f.size, -1)
            cols = run.columns(name)
            for c in range(s.shape[1]):
                parts = [p for p in (lab if len(runs) > 1 else "", cols[c] if c < len(cols) else "") if p]
                color = f"C{c}" if s.shape[1] > 1 else f"C{k}"
                ax.loglog(f[1:], np.maximum(s[1:, c], 1e-300), _STYLES[k % len(_STYLES)], color=color, lw=1.0,
                          label=", ".join(parts) or None)
        f_hi = max(2.0, 5.0 * max((fm for fm, _, _ in marks), default=0.4))
        ax.set_xlim(right=min(f_hi, 0.5 / float(np.mean(np.diff(base.time)))))
        lines = [ln.get_ydata()[ln.get_xdata() <= f_hi] for ln in ax.get_lines()]
        if lines:
            top = max(float(np.nanmax(y)) for y in lines)
            ax.set_ylim(top * 1e-8, top * 30.0)  # eight decades below the peak: the readable range
        for fm, lab, col in marks:
            ax.axvline(fm, color=col, ls="--", lw=0.9)
            ax.text(fm, 0.98, f" {lab}", color=col, fontsize=8, rotation=90, va="top", ha="right",
                    transform=ax.get_xaxis_transform())
        unit = unit or "-"
        ax.set_ylabel(f"PSD (({unit})²/Hz)" if unit != "-" else "PSD (1/Hz)", fontsize=9)
        ax.set_xlabel("frequency (Hz)", fontsize=9)
        ax.set_title(ts.strip_unit(name).replace("_", " "), fontsize=9, loc="left")
        ax.grid(alpha=0.3, which="major")
        _legend_outside(ax, fontsize=7)
    for idx in range(n, nrow * ncol):
        axes[idx // ncol, idx % ncol].set_visible(False)
    if marks:
        fig.text(0.5, 0.005, "marked: " + ", ".join(f"{lab} {fm:.3g} Hz" for fm, lab, _ in marks), ha="center",
                 fontsize=9)
    fig.suptitle(f"{title} -- {' vs '.join(labels)}", fontsize=11)
    fig.tight_layout()
    return _save(fig, path)


def _stat_title(stat: str) -> str:
    """'gen_power_W_mean' -> 'gen power (W): mean'."""
    m = re.match(r"(.+?)_(mean|std|rms|min|max|p2p)$", stat)
    base, which = (m.group(1), m.group(2)) if m else (stat, "")
    unit = ts.unit_from_name(re.sub(r"_(blade|line)\d+$", "", base))
    name = ts.strip_unit(re.sub(r"_(blade|line)\d+$", "", base)).replace("_", " ")
    col = re.search(r"_(blade|line)(\d+)$", base)
    where = f" {col.group(1)} {col.group(2)}" if col else ""
    return f"{name}{where}" + (f" ({unit})" if unit else "") + (f": {which}" if which else "")


def plot_ratio_bars(rows: list[dict[str, Any]], stats: Sequence[str], title: str, path: str | Path,
                    label_a: str = "A", label_b: str = "B") -> Path:
    """Bar charts of A/B ratios of statistics against wind speed, one bar colour per sea state; R = 1 drawn."""
    if not rows:
        raise ValueError("no paired rows to plot")
    cond = [k for k in rows[0] if k not in stats]
    wkey = ts.wind_speed_key(cond)
    skeys = ts.sea_state_keys(cond)
    winds = sorted({r[wkey] for r in rows}) if wkey else [None]
    seas = list(dict.fromkeys(tuple(r[k] for k in skeys) for r in rows)) or [()]
    n = len(stats)
    ncol = 2 if n > 1 else 1
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.4 * ncol, 3.0 * nrow + 0.9), squeeze=False)
    width = 0.8 / max(len(seas), 1)
    for idx, stat in enumerate(stats):
        ax = axes[idx // ncol, idx % ncol]
        for j, sea in enumerate(seas):
            vals = []
            for w in winds:
                match = [r for r in rows if (wkey is None or r[wkey] == w) and tuple(r[k] for k in skeys) == sea]
                vals.append(match[0][stat] if match else np.nan)
            xs = np.arange(len(winds)) + (j - (len(seas) - 1) / 2) * width
            sea_lab = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in zip(skeys, sea))
            bars = ax.bar(xs, vals, width=width * 0.95, color=f"C{j}", label=sea_lab or "all runs")
            ax.bar_label(bars, fmt="%.3g", fontsize=7, padding=1)
        ax.axhline(1.0, color="black", lw=1.0, ls="--", label="R = 1")
        ax.set_xticks(np.arange(len(winds)))
        ax.set_xticklabels([f"{w:g}" if w is not None else "-" for w in winds])
        ax.set_xlabel(f"wind speed ({ts.unit_from_name(wkey) or '-'})" if wkey else "run")
        ax.set_ylabel(f"ratio {label_a} / {label_b} (-)")
        ax.set_title(_stat_title(stat), fontsize=9, loc="left")
        ax.grid(alpha=0.3, axis="y")
        ax.set_ylim(0.0, max(1.15, 1.15 * float(np.nanmax([r[stat] for r in rows] + [1.0]))))
        if idx == 0:
            ax.legend(fontsize=7, loc="lower right")
    for idx in range(n, nrow * ncol):
        axes[idx // ncol, idx % ncol].set_visible(False)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path)


def _rotor_line(ax, label: str | None = "rotor"):
    """The rotor disc seen edge-on: a bar of one diameter at the hub (black with a white halo, visible on any
    colour map)."""
    import matplotlib.patheffects as pe

    ax.plot([0.0, 0.0], [-0.5, 0.5], color="black", lw=2.5, label=label,
            path_effects=[pe.Stroke(linewidth=4.5, foreground="white"), pe.Normal()])


def plot_wake_plane(wp: WakePlane, path: str | Path, title: str = "") -> Path:
    """Deficit (and TI) maps on a plane in rotor diameters from the hub, with the rotor drawn."""
    D = wp.frame.diameter
    xs = (wp.s1 - wp.frame.hub[0]) / D
    ss = (wp.s2 - wp.hub_cross) / D
    panels = [("deficit", "velocity deficit u_d = (u_in - u_w)/u_in (-)", wp.deficit, "RdBu_r")]
    if wp.ti is not None:
        panels.append(("ti", f"{TI_KINDS[wp.ti_kind]} (%)", 100.0 * wp.ti, "magma"))
    aspect = (ss[-1] - ss[0]) / max(xs[-1] - xs[0], 1e-12)
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, len(panels) * max(2.4, 9.0 * aspect + 1.2) + 0.4),
                             squeeze=False, layout="constrained")
    for ax, (key, lab, data, cmap) in zip(axes[:, 0], panels):
        if key == "deficit":
            lim = float(np.nanmax(np.abs(data))) or 1.0
            m = ax.pcolormesh(xs, ss, data.T, cmap=cmap, vmin=-lim, vmax=lim, shading="auto")
        else:
            m = ax.pcolormesh(xs, ss, data.T, cmap=cmap, shading="auto")
        cb = fig.colorbar(m, ax=ax, pad=0.01)
        unit = lab[lab.rindex(" ("):] if lab.endswith(")") and " (" in lab else ""
        cb.set_label(lab.split(" = ")[0] + unit if len(lab) > 40 else lab, fontsize=8)
        _rotor_line(ax)
        for k in range(1, 9):
            if xs[0] <= k <= xs[-1]:
                ax.axvline(k, color="grey", lw=0.5, ls=":")
        if wp.plane == "vertical":
            swl = (0.0 - wp.frame.hub[2]) / D
            if ss[0] <= swl <= ss[-1]:
                ax.axhline(swl, color="steelblue", lw=1.2, ls="--", label="still water level z = 0")
        ax.set_aspect("equal")
        ax.set_xlabel("(x - x_hub) / D (-)")
        ax.set_ylabel(f"({wp.cross_label} - {wp.cross_label}_hub) / D (-)")
        ax.set_title(lab, fontsize=9, loc="left")
        ax.legend(fontsize=8, loc="upper right")
    plane = "hub-height horizontal plane" if wp.plane == "hub" else "vertical plane through the rotor axis"
    ref = wp.meta.get("u_in")
    fig.suptitle(f"{title or 'Time-averaged wake'} -- {plane} (D = {D:g} m)" + (f"\n{ref}" if ref else ""),
                 fontsize=11)
    return _save(fig, path)


def plot_profiles(planes: Sequence[tuple[str, WakePlane]], path: str | Path,
                  x_over_D: Sequence[float] = tuple(range(1, 9)), title: str = "") -> Path:
    """Cross-wake profiles of deficit (top) and TI (bottom) at x/D stations, one line per run."""
    from fowt.post.wake import profiles

    has_ti = all(wp.ti is not None for _, wp in planes)
    nrow = 2 if has_ti else 1
    stations = [k for k in x_over_D
                if any(p["x_over_D"] == k for p in profiles(planes[0][1], [k]))]
    ncol = max(len(stations), 1)
    fig, axes = plt.subplots(nrow, ncol, figsize=(1.9 * ncol + 1.5, 3.4 * nrow + 0.6), sharey=True,
                             squeeze=False)
    from matplotlib.ticker import MaxNLocator
    wp0 = planes[0][1]
    for j, k in enumerate(stations):
        for i, (lab, wp) in enumerate(planes):
            prof = profiles(wp, [k])
            if not prof:
                continue
            p = prof[0]
            s = (p["s"] - wp.hub_cross) / wp.frame.diameter
            axes[0, j].plot(p["deficit"], s, _STYLES[i % len(_STYLES)], color=f"C{i}", label=lab)
            if has_ti:
                axes[1, j].plot(100.0 * p["ti"], s, _STYLES[i % len(_STYLES)], color=f"C{i}", label=lab)
        axes[0, j].set_title(f"x/D = {k:g}", fontsize=9)
        axes[0, j].set_xlabel("u_d (-)", fontsize=8)
        if has_ti:
            axes[1, j].set_xlabel("TI (%)", fontsize=8)
        for r in range(nrow):
            axes[r, j].grid(alpha=0.3)
            axes[r, j].xaxis.set_major_locator(MaxNLocator(3))
            axes[r, j].tick_params(labelsize=8)
            axes[r, j].set_ylim(-1.5, 1.5)
            axes[r, j].axhspan(-0.5, 0.5, color="grey", alpha=0.08)
    c = wp0.cross_label
    for r in range(nrow):
        axes[r, 0].set_ylabel(f"({c} - {c}_hub) / D (-)")
    axes[0, -1].legend(fontsize=7, loc="lower right")
    plane = "hub-height plane" if wp0.plane == "hub" else "vertical plane"
    ti_note = f"; TI: {TI_KINDS[wp0.ti_kind]}" if has_ti else ""
    ref = wp0.meta.get("u_in")
    fig.suptitle(f"{title or 'Wake profiles'} -- {plane}, shaded: rotor disc{ti_note}" + (f"\n{ref}" if ref else ""),
                 fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.08, top=0.9, wspace=0.12, hspace=0.3)
    return _save(fig, path)


def plot_centreline(planes: Sequence[tuple[str, WakePlane]], path: str | Path, title: str = "") -> Path:
    """Deficit and TI along the rotor axis against x/D, one line per run."""
    has_ti = all(wp.ti is not None for _, wp in planes)
    fig, axes = plt.subplots(1, 2 if has_ti else 1, figsize=(11 if has_ti else 6, 3.6), squeeze=False)
    for i, (lab, wp) in enumerate(planes):
        D, xh = wp.frame.diameter, wp.frame.hub[0]
        xd = (wp.s1 - xh) / D
        keep = xd >= -1.0
        axes[0, 0].plot(xd[keep], wp.at_x_all("deficit")[keep], _STYLES[i % 4], color=f"C{i}", label=lab)
        if has_ti:
            axes[0, 1].plot(xd[keep], 100.0 * wp.at_x_all("ti")[keep], _STYLES[i % 4], color=f"C{i}", label=lab)
    axes[0, 0].set_ylabel("centreline deficit u_d (-)")
    axes[0, 0].set_title("velocity deficit on the rotor axis", fontsize=9, loc="left")
    if has_ti:
        axes[0, 1].set_ylabel("centreline TI (%)")
        axes[0, 1].set_title(TI_KINDS[planes[0][1].ti_kind], fontsize=9, loc="left")
    for ax in axes[0]:
        ax.set_xlabel("(x - x_hub) / D (-)")
        ax.axvline(0.0, color="black", lw=1.5, label="rotor")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    texts = {lab: wp.meta["u_in"] for lab, wp in planes if wp.meta.get("u_in")}
    refs = (next(iter(texts.values())) if len(set(texts.values())) == 1
            else "; ".join(f"{lab}: {t}" for lab, t in texts.items()))
    fig.suptitle((title or "Wake recovery along the rotor axis") + (f"\n{refs}" if refs else ""), fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_ratio_map(rm: RatioMap, path: str | Path, title: str = "") -> Path:
    """Ratio map with a diverging colour scale symmetric about 1 (to the 1st/99th percentiles of |R - 1|, so
    single outliers do not wash it out), the R = 1 contour drawn and labelled, the rotor, and grey where there is no
    ratio (outside run B's field, or R_TI where both runs have no turbulence)."""
    from matplotlib.patches import Patch

    D = rm.frame.diameter
    xs = (rm.s1 - rm.frame.hub[0]) / D
    hub_cross = rm.frame.hub[1] if rm.plane == "hub" else rm.frame.hub[2]
    ss = (rm.s2 - hub_cross) / D
    r = rm.ratio
    finite = r[np.isfinite(r)]
    # symmetric about 1 (equal colour for equal |R - 1| on both sides), to the 1st/99th percentiles
    dev = float(np.max(np.abs(np.percentile(finite, [1.0, 99.0]) - 1.0))) if finite.size else 0.1
    dev = max(dev, 1e-3)
    lo, hi = max(1.0 - dev, 0.0), 1.0 + dev
    clipped_lo = finite.size and float(finite.min()) < lo
    clipped_hi = finite.size and float(finite.max()) > hi
    extend = {(True, True): "both", (True, False): "min", (False, True): "max"}.get(
        (bool(clipped_lo), bool(clipped_hi)), "neither")
    aspect = (ss[-1] - ss[0]) / max(xs[-1] - xs[0], 1e-12)
    fig, ax = plt.subplots(figsize=(11, max(2.6, 9.0 * aspect + 1.4)), layout="constrained")
    ax.set_facecolor("0.82")
    m = ax.pcolormesh(xs, ss, r.T, cmap="RdBu_r", norm=TwoSlopeNorm(1.0, lo, hi), shading="auto")
    name = "R_Uw = u_w / u_w'" if rm.quantity == "u" else "R_TI = TI / TI'"
    cb = fig.colorbar(m, ax=ax, pad=0.01, shrink=0.9, extend=extend)
    cb.set_label(f"{name} (-)", fontsize=8)
    handles = []
    if finite.size and np.nanmin(r) < 1.0 < np.nanmax(r):
        cs = ax.contour(xs, ss, r.T, levels=[1.0], colors="black", linewidths=1.2)
        ax.clabel(cs, fmt={1.0: "R = 1"}, fontsize=7, inline=True)
        handles.append(Line2D([], [], color="black", lw=1.2, label="R = 1"))
    else:
        handles.append(Line2D([], [], color="black", lw=1.2, label="R = 1 (not reached)"))
    _rotor_line(ax, None)
    handles.append(Line2D([], [], color="black", lw=2.5, label="rotor"))
    if not np.all(np.isfinite(r)):
        why = f"outside the field of {rm.label_b}"
        if rm.quantity == "ti" and rm.ti_floor is not None:
            why = (f"TI < {100 * rm.ti_floor:.2g} % ({100 * (rm.ti_floor_fraction or 0):g} % of the largest TI) in "
                   "both runs, or " + why)
        handles.append(Patch(facecolor="0.82", edgecolor="0.6", label=f"no ratio: {why}"))
    # below the map, not over it
    ax.legend(handles=handles, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=len(handles),
              frameon=False)
    ax.set_aspect("equal")
    c = "y" if rm.plane == "hub" else "z"
    ax.set_xlabel("(x - x_hub) / D (-)")
    ax.set_ylabel(f"({c} - {c}_hub) / D (-)")
    plane = "hub-height plane" if rm.plane == "hub" else "vertical plane through the rotor axis"
    what = ("time-averaged streamwise velocity u_w" if rm.quantity == "u"
            else TI_KINDS.get(rm.ti_kind, "TI"))
    ax.set_title(f"{title or name}: unprimed {rm.label_a}, primed {rm.label_b}; {plane}\n{what}", fontsize=10)
    return _save(fig, path)


# --------------------------------------------------------------------------------------------- figures of one command


def plot_operating_curve(path: str | Path, rows, title: str) -> Path:
    """Power, rotor speed, pitch, thrust and Cp against wind speed of operating-curve rows (``fowt operate``)."""
    V = np.array([r["wind_mps"] for r in rows])
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].plot(V, np.array([r["gen_power_W"] for r in rows]) / 1e6, "o-", label="generator (electrical)")
    ax[0, 0].plot(V, np.array([r["rotor_power_W"] for r in rows]) / 1e6, "s--", label="rotor (aerodynamic)")
    ax[0, 0].set_ylabel("power (MW)")
    ax[0, 0].legend()
    ax[0, 1].plot(V, [r["rpm"] for r in rows], "o-", label="rotor speed")
    ax[0, 1].set_ylabel("rotor speed (rpm)")
    ax[0, 1].legend()
    ax[1, 0].plot(V, [r["pitch_deg"] for r in rows], "o-", label="collective pitch")
    ax[1, 0].set_ylabel("blade pitch (deg)")
    ax[1, 0].legend()
    ax[1, 1].plot(V, np.array([r["thrust_N"] for r in rows]) / 1e3, "o-", label="rotor thrust")
    ax2 = ax[1, 1].twinx()
    ax2.plot(V, [r["cp"] for r in rows], "^:", color="tab:red", label="Cp")
    ax2.set_ylabel("power coefficient Cp (-)")
    ax[1, 1].set_ylabel("thrust (kN)")
    lines = ax[1, 1].get_lines() + ax2.get_lines()
    ax[1, 1].legend(lines, [ln.get_label() for ln in lines], loc="upper right")
    for a in ax[1]:
        a.set_xlabel("wind speed (m/s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle(f"Steady operating curve: {title}")
    fig.tight_layout()
    return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None)


def plot_cp_surface(path: str | Path, name: str, pitch_deg, tsr, cp, ct) -> Path:
    """Cp contours over TSR and pitch with Ct lines and the peak (``fowt bem --cp-surface``); one row or column
    of the table: Cp and Ct along the axis that varies."""
    pitch_deg, tsr = np.asarray(pitch_deg, dtype=float), np.asarray(tsr, dtype=float)
    if pitch_deg.size == 1 or tsr.size == 1:
        # one row or column of the table: no surface to contour, draw Cp and Ct along the axis that varies
        along_tsr = tsr.size > 1 or pitch_deg.size == 1
        x = tsr if along_tsr else pitch_deg
        fixed = f"pitch {pitch_deg[0]:g} deg" if along_tsr else f"TSR {tsr[0]:g}"
        fig, ax = plt.subplots(figsize=(7, 5))
        ax.plot(x, np.ravel(cp), "o-", label="power coefficient Cp")
        ax.plot(x, np.ravel(ct), "s--", label="thrust coefficient Ct")
        ax.set_xlabel("tip-speed ratio (-)" if along_tsr else "blade pitch (deg)")
        ax.set_ylabel("coefficient (-)")
        ax.set_title(f"{name}: steady BEM Cp and Ct at {fixed}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        fig.tight_layout()
        return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None)
    fig, ax = plt.subplots(figsize=(7, 5))
    levels = np.linspace(0.0, max(float(np.max(cp)), 0.05), 21)
    cs = ax.contourf(tsr, pitch_deg, np.clip(cp, 0.0, None), levels=levels, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="power coefficient Cp (-)")
    lines = ax.contour(tsr, pitch_deg, ct, levels=[0.25, 0.5, 0.75, 1.0], colors="w", linewidths=0.8)
    ax.clabel(lines, fmt="Ct %.2f", fontsize=7)
    i, j = np.unravel_index(np.argmax(cp), cp.shape)
    ax.plot(tsr[j], pitch_deg[i], "r*", ms=12, label=f"peak Cp {cp[i, j]:.3f}")
    ax.set_xlabel("tip-speed ratio (-)")
    ax.set_ylabel("blade pitch (deg)")
    ax.set_title(f"{name}: steady BEM power coefficient (white: thrust coefficient)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None)


def plot_blade_modes(modes, path: str | Path, title: str = "blade modes") -> Path:
    """Mode shapes (flap, edge displacement, torsion; each normalised to its largest) against span."""
    n = len(modes.frequencies)
    cols = min(3, n)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for i in range(rows * cols):
        ax = axes.flat[i]
        if i >= n:
            ax.set_visible(False)
            continue
        sh = modes.shapes[i]
        e = modes.energy[i]
        # fields without a share of the modal kinetic energy (decoupled: no offsets) are left out
        for col, field, label, style in ((0, 0, "flap w (out of plane, downwind)", "-"), (2, 1, "edge v (in plane, along y_c)", "-"),
                                         (4, 2, "torsion phi (to feather)", "k:")):
            if e[field] > 1e-8:
                ax.plot(modes.span, sh[:, col], style, label=label)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_xlabel("span from root (m)")
        ax.set_ylabel("normalised shape (m/m, rad/rad)")
        ax.set_title(f"mode {i + 1}: {modes.kinds[i]}, {modes.frequencies[i]:.4f} Hz", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None, format="png")


def plot_mooring_shapes(ms, q, path: str | Path, title: str) -> Path:
    """Plan view and radial elevation of every line of mooring system ``ms`` at pose ``q``."""
    nodes = ms.shapes(q)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for i, nd in enumerate(nodes):
        r = np.hypot(nd[:, 0] - nd[0, 0], nd[:, 1] - nd[0, 1])
        ax1.plot(nd[:, 0], nd[:, 1], label=f"line {i + 1}")
        ax2.plot(r, nd[:, 2], label=f"line {i + 1}")
    ax1.plot(q[0], q[1], "k+", ms=10, label="reference point")
    ax1.set_aspect("equal")
    ax1.set_xlabel("x (m)")
    ax1.set_ylabel("y (m)")
    ax1.set_title("plan view")
    ax2.set_xlabel("horizontal distance from the fairlead (m)")
    ax2.set_ylabel("z (m)")
    ax2.set_title("elevation along each line")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None)


def plot_decay(res, path: str | Path) -> Path:
    """Time history of a free decay (:class:`fowt.coupling.decay.DecayResult`) about its static equilibrium."""
    j = res.column
    y = res.pose[:, j] if j < 3 else np.rad2deg(res.pose[:, j])
    unit = "m" if j < 3 else "deg"
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(res.time, y, label=f"{res.dof}")
    eq = res.equilibrium[j] if j < 3 else np.rad2deg(res.equilibrium[j])
    ax.axhline(eq, color="k", lw=0.8, ls="--", label="static equilibrium")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{res.dof} ({unit})")
    ax.set_title(f"Free decay, {res.dof}: T = {res.period_s:.2f} s ({1 / res.period_s:.4f} Hz), "
                 f"zeta = {res.damping_ratio:.3f}")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return _save(fig, path, dpi=_DPI_COMMANDS, bbox_inches=None)
