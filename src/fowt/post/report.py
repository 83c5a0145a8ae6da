"""The case report: one HTML page and one Markdown file with figures and tables for a run, a case or a sweep.

``build_report(path, out, vs=other)`` accepts

* a run file (``run.h5`` from the coupled loop),
* a run or case directory: run files, VTK flow fields (mean: ``UMean``/``U`` with ``UPrime2Mean``;
  instantaneous: ``U``, optionally ``alpha.water``), an OpenFOAM case (``system/controlDict``, its latest
  time and ``postProcessing`` probes), a ``case.yaml`` / ``run.json`` / ``metadata.json``,
* a sweep directory: several run files and/or a summary CSV (one row per run).

Sections, each present when its inputs are: case settings and resolution (fowt version, grid, eps/dx, eps/c);
time histories; statistics; spectra with wave/1P/3P marks; controller on/off (or ``--vs``) ratio bars against
wind speed and sea state; wake planes, profiles at x/D = 1..8, centreline, centre and width; ratio maps
R_Uw and R_TI with the R = 1 contour (``--vs``); Q-criterion iso-surfaces (PNG + VTK for ParaView).
"""

from __future__ import annotations

import datetime as _dt
import html
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from fowt import __version__
from fowt.errors import FowtError, InputError
from fowt.post import timeseries as ts
from fowt.post.fields import RectField, VTK_SUFFIXES, is_openfoam_case, read_field, read_probes
from fowt.post.wake import (DEFAULT_STATIONS, TI_KINDS, centreline, ratio_map, rotor_frame, wake_centre_width,
                            wake_plane)

SETTINGS_FILES = ("case.yaml", "case.yml", "run.json", "metadata.json", "meta.json", "fowt_case.json")


# --------------------------------------------------------------------------------------------------------------
# discovery
# --------------------------------------------------------------------------------------------------------------


@dataclass
class Source:
    """What one report input holds (files found, fields loaded lazily)."""

    path: Path
    runs: list[Path] = field(default_factory=list)
    summary: Path | None = None
    vtk_files: list[Path] = field(default_factory=list)
    foam_case: Path | None = None
    settings_files: list[Path] = field(default_factory=list)
    _mean: Any = None
    _instant: Any = None
    _loaded: bool = False
    mean_is_snapshot: bool = False

    @property
    def is_sweep(self) -> bool:
        return len(self.runs) > 1 or self.summary is not None

    @property
    def label(self) -> str:
        return self.path.stem if self.path.is_file() else self.path.resolve().name

    def settings(self) -> dict[str, Any]:
        """Flattened settings from the settings files in the directory."""
        out: dict[str, Any] = {}
        for p in self.settings_files:
            try:
                text = p.read_text()
                if p.suffix == ".json":
                    doc = json.loads(text)
                else:
                    import yaml

                    doc = yaml.safe_load(text)
            except (OSError, ValueError) as exc:
                raise InputError("settings file", str(p), f"valid JSON/YAML ({exc})", file=str(p)) from None
            if isinstance(doc, dict):
                out.update(ts.flatten(doc))
        return out

    def fields(self) -> tuple[RectField | None, RectField | None]:
        """(mean field, instantaneous field), either None when absent."""
        if self._loaded:
            return self._mean, self._instant
        self._loaded = True
        # mean-looking names first, then the latest snapshot first; stop reading once both are found
        meanish = re.compile(r"mean|avg|average", re.I)
        files = [p for p in self.vtk_files if meanish.search(p.name)] + \
            sorted((p for p in self.vtk_files if not meanish.search(p.name)), key=_natural, reverse=True)
        sources = ([self.foam_case] if self.foam_case is not None else []) + files
        candidates: list[RectField] = []
        for src in sources:
            f = read_field(src)
            candidates.append(f)
            # a mean field holds UMean or UPrime2Mean (then its U is the mean); U is instantaneous when UMean
            # sits beside it or when no stresses do
            if self._mean is None and (f.has("UMean") or f.has("UPrime2Mean")):
                self._mean = f
            if self._instant is None and f.has("U") and (f.has("UMean") or not f.has("UPrime2Mean")):
                self._instant = f
            if self._mean is not None and self._instant is not None:
                break
        if self._mean is None:  # a file holding only U is taken as the mean when it is all there is
            self._mean = next((f for f in candidates if f.has("U")), None)
            self.mean_is_snapshot = self._mean is not None
        return self._mean, self._instant


def _natural(p: Path):
    """Sort key: 'u_9.vtr' before 'u_10.vtr'."""
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", p.name)]


def natural_key(p: Path | str) -> list:
    """Sort key of a whole path with numbers compared as numbers: case2/run.h5 before case10/run.h5."""
    return [(1, int(t), "") if t.isdigit() else (0, 0, t) for t in re.split(r"(\d+)", str(p))]


def discover(path: str | Path) -> Source:
    """Find run files, summary CSV, VTK fields, an OpenFOAM case and settings under ``path``."""
    path = Path(path)
    if not path.exists():
        raise InputError("report input", str(path), "a run file (.h5), a run/case directory or a sweep directory")
    src = Source(path=path)
    if path.is_file():
        if path.suffix.lower() in (".h5", ".hdf5"):
            src.runs = [path]
        elif path.suffix.lower() in VTK_SUFFIXES:
            src.vtk_files = [path]
        elif path.suffix.lower() == ".csv":
            if not is_summary_csv(path):
                raise InputError("report input", str(path), "a summary CSV (one row per run or per run and "
                                 "channel)", hint="this CSV is a time series (its first column is time, as "
                                 "'fowt export --csv' writes): give its run file (.h5) or the run directory")
            src.summary = path
        else:
            raise InputError("report input", str(path), "a .h5 run file, a VTK field, a summary CSV or a directory")
        return src
    files = [p for p in _walk(path, depth=3) if p.is_file()]
    src.runs = sorted(p for p in files if p.suffix.lower() in (".h5", ".hdf5") and _is_run_file(p))
    # by content, not by name: a time-series CSV beside a run (fowt export's run.csv) is not a sweep summary
    csvs = sorted(p for p in files if p.suffix.lower() == ".csv" and p.parent == path and is_summary_csv(p))
    named = [p for p in csvs if re.search(r"summary|sweep|stats", p.name, re.I)]
    src.summary = (named or csvs or [None])[0]
    src.runs.sort(key=natural_key)   # case1, case2, ..., case10
    src.vtk_files = sorted(p for p in files if p.suffix.lower() in VTK_SUFFIXES and "report" not in p.parts
                           and not p.name.startswith("q_iso"))
    if is_openfoam_case(path):
        src.foam_case = path
        src.vtk_files = [p for p in src.vtk_files if "VTK" not in p.parts]
    else:
        src.foam_case = next((p for p in sorted(path.iterdir()) if p.is_dir() and is_openfoam_case(p)), None)
    src.settings_files = [path / n for n in SETTINGS_FILES if (path / n).is_file()]
    return src


_TIME_COLUMN = re.compile(r"^\s*(time|t)(_s|\s*\(s\)|\s*\[s\])?\s*$", re.I)


def is_summary_csv(path: Path) -> bool:
    """Whether a CSV file is a sweep summary (a header, one row per run or per run and channel), told from its
    content: a time series -- first column time (``time_s``, ``Time``, ``t (s)``), as ``fowt export --csv``
    and OpenFAST-like exports write -- is not; nor is a file without a header of names."""
    import csv

    try:
        with path.open(newline="") as fh:
            lines = (ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#"))
            header = next(csv.reader(lines), [])
    except (OSError, UnicodeDecodeError, csv.Error):
        return False
    if len(header) < 2 or _TIME_COLUMN.match(header[0]):
        return False
    try:                      # a header of numbers is data, not names
        [float(h) for h in header]
        return False
    except ValueError:
        return True


def _walk(root: Path, depth: int):
    for p in sorted(root.iterdir()):
        if p.name.startswith(".") or p.name in ("processor0",) or p.name.startswith("processor"):
            continue
        yield p
        if p.is_dir() and depth > 1 and not re.fullmatch(r"[0-9.e+-]+", p.name) and p.name not in (
                "constant", "system", "postProcessing"):
            yield from _walk(p, depth - 1)


def _is_run_file(p: Path) -> bool:
    import h5py

    try:
        with h5py.File(p, "r") as f:
            return "time_s" in f
    except OSError:
        return False


# --------------------------------------------------------------------------------------------------------------
# report content
# --------------------------------------------------------------------------------------------------------------


@dataclass
class Section:
    title: str
    blocks: list[tuple] = field(default_factory=list)

    def text(self, s: str):
        self.blocks.append(("text", s))

    def table(self, header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = ""):
        self.blocks.append(("table", list(header), [list(r) for r in rows], caption))

    def figure(self, rel: str, caption: str):
        self.blocks.append(("figure", rel, caption))

    def link(self, rel: str, text: str):
        self.blocks.append(("link", rel, text))


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return "-"
        a = abs(float(v))
        return f"{v:.4g}" if a == 0 or 1e-3 <= a < 1e5 else f"{v:.4e}"
    if isinstance(v, np.ndarray):
        return ", ".join(_fmt(x) for x in v.ravel()[:8]) + (" ..." if v.size > 8 else "")
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in list(v)[:8]) + (" ..." if len(v) > 8 else "")
    return str(v)


def _meta_for_frame(src: Source, runs: list[ts.Run], fld: RectField | None) -> dict[str, Any]:
    """Metadata used for the rotor frame: field data, run attributes and settings, with dotted keys reduced to
    their last component too; a turbine preset named in the settings fills in D and the hub height."""
    meta: dict[str, Any] = {}
    if fld is not None:
        meta.update(fld.meta)
    for run in runs[:1]:
        meta.update(run.settings)
    meta.update(src.settings())
    for k, v in list(meta.items()):
        if "." in k:
            meta.setdefault(k.rsplit(".", 1)[1], v)
    # fowt foam's fowt_case.json: eps = 0 means twice the finest cell, cell_size / 2^rotor_refinement
    if all(k in meta for k in ("eps", "cell_size", "rotor_refinement")) and "eps_m" not in meta:
        try:
            e = float(meta["eps"])
            meta["eps_m"] = e if e > 0 else 2.0 * float(meta["cell_size"]) / 2 ** int(meta["rotor_refinement"])
        except (TypeError, ValueError):
            pass
    for key in ("rotor_radius_m", "rotor_radius"):  # fowt foam's fowt_case.json states the radius
        if key in meta and "rotor_diameter_m" not in meta:
            meta["rotor_diameter_m"] = 2.0 * float(np.asarray(meta[key]).ravel()[0])
    name = next((str(meta[k]) for k in ("turbine", "turbine.name", "name") if isinstance(meta.get(k), str)
                 and meta.get(k) in ("nrel5mw", "nrel5mw_oc3")), None)
    if name is not None:
        from fowt.cases.presets import turbine

        from fowt.post.wake import _HUB_HEIGHT_KEYS, _HUB_KEYS, _lookup

        t = turbine(name)
        meta.setdefault("rotor_diameter_m", 2.0 * t.rotor_radius)
        meta.setdefault("hub_height_m", t.geometry.hub_height)
        if _lookup(meta, _HUB_KEYS) is None:   # the rotor apex sits the overhang upwind of the tower axis
            zh = float(np.asarray(_lookup(meta, _HUB_HEIGHT_KEYS)).ravel()[0])
            meta["hub_position_m"] = np.array([float(t.geometry.hub_centre[0]), 0.0, zh])
        # the chord at 75 % of the tip radius, for eps/c (the ALM resolution measure of e.g. Troldborg 2008)
        r = t.blade_aero.span + t.geometry.hub_radius
        meta.setdefault("_chord_075R_m", float(np.interp(0.75 * t.rotor_radius, r, t.blade_aero.chord)))
    return meta


def resolution_rows(fld: RectField | None, meta: dict[str, Any]) -> list[list[str]]:
    """Grid size and spacing of the flow field, eps, eps/dx and eps/c (from metadata where given)."""
    rows = []
    dx = None
    if fld is not None:
        nx, ny, nz = fld.shape
        rows.append(["grid (nodes or cells)", f"{nx} x {ny} x {nz} = {nx * ny * nz}"])
        for name, ax in zip("xyz", fld.axes):
            if ax.size > 1:
                d = np.diff(ax)
                rows.append([f"d{name} (m)", f"{d.min():.4g}" + ("" if np.ptp(d) < 1e-5 * d.max()
                                                                   else f" .. {d.max():.4g}")])
        rows.append(["domain (m)", " x ".join(f"[{a[0]:.4g}, {a[-1]:.4g}]" for a in fld.axes)])
        dx = float(min(np.diff(a).min() for a in fld.axes if a.size > 1)) if any(a.size > 1 for a in fld.axes) \
            else None
        if "resampled_spacing_m" in fld.meta:
            rows.append(["resampled onto a uniform grid, spacing (m)", _fmt(fld.meta["resampled_spacing_m"])])
    for key in ("grid", "cells", "n_cells", "dx_m", "cell_size_m", "cell_size", "cells_background"):
        if key in meta:
            rows.append([key, _fmt(meta[key])])
    eps_keys = sorted(k for k in meta if re.search(r"(^|[._])eps", k) and "." not in k and not k.startswith("_"))
    if "eps_m" in meta and "eps" in eps_keys and isinstance(meta["eps"], (int, float)) and meta["eps"] == 0:
        eps_keys.remove("eps")        # fowt foam's "0: derived", replaced by the derived eps_m
    eps_m = next((float(np.asarray(meta[k]).ravel()[0]) for k in ("eps_m", "epsilon_m", "eps") if k in meta
                  and isinstance(meta[k], (int, float, np.ndarray, list))), None)
    if eps_m is not None and not eps_m > 0:  # 0: not fixed by the case (the actuator source derives it)
        eps_m = None
    for k in eps_keys:
        rows.append([k, _fmt(meta[k])])
    if not any(re.search(r"eps_over_dx|eps_dx", k) for k in eps_keys):
        rows.append(["eps/dx", f"{eps_m / dx:.3g}" if eps_m is not None and dx else "not given in the run metadata"])
    if not any(re.search(r"eps_over_c|eps_c", k) for k in eps_keys):
        c75 = meta.get("_chord_075R_m")
        rows.append(["eps/c" + (" (chord at r = 0.75 R)" if eps_m is not None and c75 else ""),
                     f"{eps_m / c75:.3g}" if eps_m is not None and c75 else "not given in the run metadata"])
    return rows


def _run_duration(run: ts.Run) -> float:
    """The simulated time of a run: its record ``duration_s`` (fowt run) when the samples reach it, else the
    span of its samples plus one sample interval (a run stopped early, a run file of another code)."""
    t = run.time
    step = float(t[1] - t[0]) if t.size > 1 else 0.0
    span = float(t[-1] - t[0]) + step
    d = run.attrs.get("duration_s")
    if d is not None and float(t[-1]) + step >= float(d) - 1e-9 * max(1.0, float(d)):
        return float(d)
    return span


def _load_runs(src: Source) -> list[ts.Run]:
    return [ts.read_run(p) for p in src.runs]


#: at most this many runs get a panel in the sweep's time-history figures
SWEEP_PANELS = 16
#: the channels of a sweep's time-history figures (one figure each, a panel per run), where a run has them
SWEEP_CHANNELS = ("inflow_u_mps", "rotor_speed_rpm", "blade_pitch_deg", "gen_power_W", "rotor_thrust_N",
                  "platform_surge_m", "platform_heave_m", "platform_pitch_deg", "platform_yaw_deg",
                  "mooring_tension_N")


def _run_label(run: ts.Run, root: Path) -> str:
    """A run's label in a sweep: its directory relative to the sweep (case1, case10), else the case name."""
    try:
        rel = Path(run.path).resolve().parent.relative_to(Path(root).resolve())
    except ValueError:
        rel = Path()
    return rel.as_posix() if rel.parts else run.case


def sweep_settings(runs: Sequence[ts.Run], root: Path) -> tuple[list[list[str]], list[list[str]], list[str]]:
    """Every run's case settings: (rows common to all [key, value], rows that differ [key, value per run],
    the run labels heading the columns), keys sorted, runs in the order given."""
    names = [_run_label(r, root) for r in runs]
    per_run = [{k: v for k, v in r.settings.items() if k != "fowt_version"} for r in runs]
    keys = sorted(set().union(*per_run))
    common, differ = [], []
    for k in keys:
        vals = [_fmt(s[k]) if k in s else "-" for s in per_run]
        (common if len(set(vals)) == 1 else differ).append([k, vals[0]] if len(set(vals)) == 1 else [k] + vals)
    return common, differ, names


def _summary_rows(src: Source, runs: list[ts.Run], t_start: float | None) -> list[dict[str, Any]]:
    """The sweep summary: the CSV if there is one, else built from the runs (conditions + mean/std/max)."""
    if src.summary is not None:
        return ts.read_summary(src.summary)
    rows = []
    for run in runs:
        st = run.settings
        row: dict[str, Any] = {"run": Path(run.path).stem}
        for k, v in st.items():
            if re.search(ts._WIND + "|" + ts._SEA + r"|control.*enabled", k, re.I) and \
                    isinstance(v, (int, float, bool, str)):
                row[k] = float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)
        for r in ts.statistics(run, t_start):
            if r["column"] not in ("", "blade 1", "line 1"):
                continue
            base = r["channel"] + ("" if not r["column"] else "_" + r["column"].replace(" ", ""))
            for s in ("mean", "std", "max"):
                row[f"{base}_{s}"] = r[s]
        rows.append(row)
    return rows


_KEY_STATS = (r"gen_power.*mean", r"rotor_power.*mean", r"platform_pitch.*std", r"platform_surge.*std",
              r"root_oop.*std", r"tip_flap.*std", r"mooring.*max", r"rotor_speed.*std", r"ct.*mean",
              r"platform_heave.*std")


def _choose_stats(stats: Sequence[str], n: int = 6) -> list[str]:
    out = []
    for pat in _KEY_STATS:
        hit = next((s for s in stats if re.search(pat, s, re.I) and s not in out), None)
        if hit:
            out.append(hit)
    for s in stats:
        if len(out) >= n:
            break
        if s not in out:
            out.append(s)
    return out[:n]


@dataclass
class _Report:
    """What the section builders of :func:`build_report` share: the inputs (A and the optional --vs B), their
    runs and labels, the options, and the figures and warnings collected in order."""

    out: Path
    a: Source
    b: Source | None
    runs_a: list
    runs_b: list
    la: str
    lb: str
    t_start: float | None
    figures: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def fig(self, name: str) -> Path:
        """The path of figure ``name`` under out/figures, recorded in the report's figure list."""
        p = self.out / "figures" / name
        self.figures.append(str(p))
        return p

    def rel(self, p: Path) -> str:
        """A written file's path relative to the report directory (as the pages link it)."""
        return p.relative_to(self.out).as_posix()


def _case_section(r: _Report, fld: RectField | None, meta: dict[str, Any]) -> Section:
    """The case table: inputs, versions, runs and their windows, settings, resolution of the flow field."""
    a, runs_a = r.a, r.runs_a
    sec = Section("Case")
    rows = [["input", str(a.path)], ["report written by fowt", __version__],
            ["run written by fowt", _fmt(meta.get("fowt_version", "unknown"))],
            ["generated (UTC)", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M")]]
    if r.b is not None:
        rows.insert(1, ["compared with (--vs)", str(r.b.path)])
    if len(runs_a) == 1:
        rows.append(["run", str(runs_a[0].path)])
        rows.append(["case", runs_a[0].case])
    elif runs_a:
        rows.append(["runs", f"{len(runs_a)}: " + ", ".join(_run_label(x, a.path) for x in runs_a)])
    for x in runs_a[:12]:
        rows.append([f"simulated (s){'' if len(runs_a) == 1 else ', ' + _run_label(x, a.path)}",
                     f"{_fmt(_run_duration(x))} (t = {_fmt(float(x.time[0]))} .. {_fmt(float(x.time[-1]))})"])
    if len(runs_a) == 1:
        w = runs_a[0].window(r.t_start)
        rows.append(["statistics and spectra window (s)",
                     f"{_fmt(float(runs_a[0].time[w][0]))} .. {_fmt(float(runs_a[0].time[-1]))}"])
    sec.table(["item", "value"], rows)
    if len(runs_a) > 1:   # a sweep: every run's settings (its own record), those that differ side by side
        common, differ, names = sweep_settings(runs_a, a.path)
        if differ:
            sec.table(["setting"] + names, differ, "settings that differ between the runs (one column per run)")
        if common:
            sec.table(["setting", "value"], common, f"settings common to all {len(runs_a)} runs")
    else:
        # the case files of the directory, then the run file's own record over them: it states what was run
        # (a `fowt run CASE --duration 60` records 60 s, whatever CASE/case.yaml says)
        settings = dict(a.settings())
        if runs_a:
            settings.update(runs_a[0].settings)
        if settings:
            srows = [[k, _fmt(v)] for k, v in sorted(settings.items()) if k not in ("fowt_version",)]
            sec.table(["setting", "value"], srows, "case settings (from the run file and case files)")
    sec.table(["resolution", "value"], resolution_rows(fld, meta),
              "grid of the flow field and actuator-line smoothing width eps")
    return sec


def _time_history_section(r: _Report, compare: list) -> Section:
    """One figure per channel group of the run (and the --vs run); constant groups as a table row."""
    from fowt.post import plots

    run, la, lb = compare[0], r.la, r.lb
    sec = Section("Time histories")
    groups = ts.group_channels(list(run.channels))
    constant = []
    for key, title, names in groups:
        names = [n for n in names if run.channels[n].ndim == 1 or run.channels[n].shape[1] <= 8]
        if not names:
            continue
        # a group that is constant in every run (a fixed platform's motions, rigid blades' deflections) is
        # a table row, not a figure of flat lines
        flat = [n for n in names if all(_is_constant(x.channels[n]) for x in compare if n in x.channels)]
        if len(flat) == len(names):
            constant.append([title, ", ".join(f"{n} = {_fmt(float(np.ravel(run.channels[n])[0]))}"
                                              for n in names)])
            continue
        p = plots.plot_time_histories(compare, names, title, r.fig(f"time_{key}.png"), t_start=r.t_start,
                                      labels=[la, lb][: len(compare)])
        sec.figure(r.rel(p), title)
    if constant:
        sec.table(["constant over the run (not plotted)", "value"], constant,
                  "channel groups without any variation in " + (f"{la} and {lb}" if r.runs_b else la))
    return sec


def _statistics_section(r: _Report, run) -> Section:
    """Mean, std, min, max of every channel over the window; with --vs the mean and std ratios A/B."""
    la, lb, t_start = r.la, r.lb, r.t_start
    sec = Section("Statistics")
    window = run.window(t_start)
    sec.text(f"Over t = {run.time[window][0]:.4g} .. {run.time[-1]:.4g} s (population standard deviation).")
    stats_a = ts.statistics(run, t_start)
    header = ["channel", "column", "units", "mean", "std", "min", "max"]
    if r.runs_b:
        stats_b = {(x["channel"], x["column"]): x for x in ts.statistics(r.runs_b[0], t_start)}
        header += [f"mean {la}/{lb}", f"std {la}/{lb}"]
    trows = []
    for x in stats_a:
        row = [x["channel"], x["column"], x["units"], x["mean"], x["std"], x["min"], x["max"]]
        if r.runs_b:
            rb = stats_b.get((x["channel"], x["column"]))
            # a ratio to a constant (std at round-off level) or to a zero mean says nothing: "-"
            scale = max(abs(x["mean"]), abs(x["std"]), abs(rb["mean"]) if rb else 0.0, 1e-300)
            row += [x["mean"] / rb["mean"] if rb and abs(rb["mean"]) > 1e-9 * scale else float("nan"),
                    x["std"] / rb["std"] if rb and rb["std"] > 1e-9 * scale else float("nan")]
        trows.append(row)
    sec.table(header, trows)
    return sec


def _spectra_section(r: _Report, compare: list) -> Section | None:
    """Welch spectra of the platform motions and of the loads with the wave, 1P and nP frequencies marked;
    None when no such channel varies."""
    from fowt.post import plots

    run, t_start = compare[0], r.t_start
    spec_names = [n for n in run.channels if re.search(
        r"^platform_(surge|sway|heave|roll|pitch|yaw)_(m|deg)$|root_oop|mooring_tension|rotor_thrust|"
        r"rotor_torque|tip_flap|wave_elev", n) and not _is_constant(run.channels[n][run.window(t_start)])]
    if not spec_names:
        return None
    sec = Section("Spectra")
    f1p = ts.rotor_frequency(run, t_start)
    fw = ts.wave_frequency(run, t_start)
    sec.text("Welch PSD (Hann window, 50 % overlap, linear detrend). Marked: "
             + ", ".join(x for x in (f"wave peak {fw:.3g} Hz" if fw else "", f"1P {f1p:.3g} Hz, "
                                     f"{run.n_blades}P {run.n_blades * f1p:.3g} Hz" if f1p else "") if x)
             + ".")
    motions = [n for n in spec_names if n.startswith("platform_") or n.startswith("wave")]
    loads = [n for n in spec_names if n not in motions]
    for key, title, names in (("motions", "Spectra of platform motions", motions),
                              ("loads", "Spectra of loads", loads)):
        if names:
            p = plots.plot_spectra(compare, names, title, r.fig(f"psd_{key}.png"), t_start=t_start,
                                   labels=[r.la, r.lb][: len(compare)])
            sec.figure(r.rel(p), title)
    return sec


def _sweep_section(r: _Report) -> Section:
    """The sweep's summary table (one column per run), on/off (or --vs) ratio bars, small-multiple histories."""
    from fowt.post import plots

    a, b, runs_a, t_start = r.a, r.b, r.runs_a, r.t_start
    sec = Section("Sweep")
    rows_a = _summary_rows(a, runs_a, t_start)
    cond, stat = ts.summary_columns(rows_a)
    cols = cond + stat
    # one column per run, one row per quantity: readable for the dozens of statistics of a sweep
    names = [str(x.get("run", x.get("case", x.get("name", f"run {i + 1}")))) for i, x in enumerate(rows_a)]
    sec.table(["quantity"] + names, [[c] + [x.get(c, "") for x in rows_a] for c in cols],
              f"summary ({a.summary.name if a.summary else 'built from the run files'}), one column per run")
    pairs = None
    if b is not None and b.is_sweep:
        pairs = (r.la, r.lb, ts.paired_ratios(rows_a, _summary_rows(b, r.runs_b, t_start)))
    else:
        split = ts.split_by_controller(rows_a)
        if split is not None:
            na, ra, nb, rb = split
            pairs = (f"controllers {na}", f"controllers {nb}", ts.paired_ratios(ra, rb))
    if pairs is not None and pairs[2]:
        pa, pb, prs = pairs
        stats = _choose_stats([k for k in prs[0] if k in stat])
        if stats:
            p = plots.plot_ratio_bars(prs, stats, f"Ratios {pa} / {pb} against wind speed and sea state",
                                      r.fig("sweep_ratio_bars.png"), label_a=pa, label_b=pb)
            sec.figure(r.rel(p), f"ratios {pa} / {pb}; R = 1 dashed")
            pcond = [k for k in prs[0] if k not in stat]
            sec.table(pcond + stats, [[x[c] for c in pcond + stats] for x in prs], f"ratios {pa} / {pb}")
    else:
        r.warnings.append("sweep: no on/off pairs (no --vs sweep and no controller column with two values)")
    if len(runs_a) > 1:  # small multiples: one panel per run (natural order), one figure per channel
        shown = runs_a[:SWEEP_PANELS]
        if len(runs_a) > SWEEP_PANELS:
            r.warnings.append(f"sweep: time histories of the first {SWEEP_PANELS} of {len(runs_a)} runs")
        labels = [_run_label(x, a.path) for x in shown]
        for name in SWEEP_CHANNELS:
            if name in runs_a[0].channels:
                if all(_is_constant(x.channels[name]) for x in shown if name in x.channels):
                    continue
                p = plots.plot_small_multiples(shown, name, r.fig(f"sweep_time_{name}.png"), labels=labels,
                                               t_start=t_start)
                sec.figure(r.rel(p), f"{ts.strip_unit(name).replace('_', ' ')}, one "
                           "panel per run (shared axes)")
    return sec


def _probe_sections(r: _Report) -> list[Section]:
    """The velocity at the OpenFOAM probes of the input's OpenFOAM case, when it has postProcessing."""
    sections = []
    for src, lab in ((r.a, r.la),):
        if src.foam_case is not None and (src.foam_case / "postProcessing").is_dir():
            try:
                probe = read_probes(src.foam_case, "U")
            except FowtError as exc:
                r.warnings.append(f"probes: {exc}")
                continue
            sec = Section("Probes")
            p = _plot_probes(probe, r.fig("probes_U.png"), lab)
            sec.figure(r.rel(p), "velocity at the OpenFOAM probe locations")
            sections.append(sec)
    return sections


def _wake_plane_part(r: _Report, sec: Section, plane: str, wa, mean_b, meta_b, frame_opts: dict) -> None:
    """One wake plane into ``sec``: deficit/TI map, profiles, centreline, centre/width tables, --vs ratio maps."""
    from fowt.post import plots

    la, lb = r.la, r.lb
    u_in, ti_kind = frame_opts["u_in"], frame_opts["ti_kind"]
    planes = [(la, wa)]
    wb = None
    if mean_b is not None:
        try:
            fb = rotor_frame(meta_b, frame_opts["diameter"], frame_opts["hub"])
            wb = wake_plane(mean_b, fb, plane, u_in, ti_kind, meta=meta_b)
            planes.append((lb, wb))
        except InputError as exc:
            r.warnings.append(f"wake {plane} (--vs): {exc}")
    name = "hub-height horizontal plane" if plane == "hub" else "vertical plane through the rotor axis"
    p = plots.plot_wake_plane(wa, r.fig(f"wake_{plane}.png"), title=f"Time-averaged wake, {la}")
    sec.figure(r.rel(p), f"deficit and TI, {name}")
    p = plots.plot_profiles(planes, r.fig(f"profiles_{plane}.png"))
    sec.figure(r.rel(p), f"profiles at x/D = 1..8, {name}")
    if plane == "hub":
        p = plots.plot_centreline(planes, r.fig("centreline.png"))
        sec.figure(r.rel(p), "deficit and TI along the rotor axis")
    for lab, w in planes:
        cl = {x["x_over_D"]: x for x in centreline(w)}
        cw = {round(x["x_over_D"], 9): x for x in wake_centre_width(w, DEFAULT_STATIONS)}
        trows = [[k, cl[k]["deficit"], cl[k]["ti"] if cl[k]["ti"] is not None else float("nan"),
                  cw.get(round(k, 9), {}).get("centre", np.nan),
                  cw.get(round(k, 9), {}).get("sigma", np.nan) / w.frame.diameter,
                  cw.get(round(k, 9), {}).get("half_width", np.nan) / w.frame.diameter]
                 for k in sorted(cl)]
        where = "hub-height plane" if plane == "hub" else "vertical plane"
        sec.table(["x/D", "centreline deficit", "centreline TI", f"wake centre {w.cross_label} (m)",
                   "sigma / D", "half-deficit width / D"], trows,
                  f"{lab}: centreline and wake centre/width on the {where}")
    if wb is not None:
        for q in ("u", "ti"):
            if q == "ti" and (wa.ti is None or wb.ti is None):
                continue
            rm = ratio_map(wa, wb, q, la, lb)
            p = plots.plot_ratio_map(rm, r.fig(f"ratio_{q}_{plane}.png"))
            sec.figure(r.rel(p), f"{'R_Uw' if q == 'u' else 'R_TI'} = {la} / {lb}, {name}, R = 1 contour in black")


def _wake_section(r: _Report, mean_a, meta_a: dict, mean_b, frame_opts: dict) -> Section | None:
    """The wake of the time-averaged field on the hub-height and vertical planes (None without a rotor frame)."""
    try:
        frame = rotor_frame(meta_a, frame_opts["diameter"], frame_opts["hub"])
    except InputError as exc:
        r.warnings.append(f"wake: {exc}")
        return None
    sec = Section("Wake")
    if r.a.mean_is_snapshot:
        r.warnings.append("wake: no time-averaged field (UMean / UPrime2Mean) found; the wake figures show "
                          "the instantaneous U of " + str(mean_a.source))
    from fowt.post.wake import inflow_profile

    sec.text(f"Rotor diameter D = {frame.diameter:g} m, hub at ({', '.join(f'{v:g}' for v in frame.hub)}) m. "
             f"Deficit u_d = (u_in - u_w)/u_in with u_w the time-averaged streamwise velocity; "
             f"{TI_KINDS[frame_opts['ti_kind']]}; "
             f"{inflow_profile(mean_a, frame, frame_opts['u_in'], meta=meta_a)[1]}.")
    meta_b = _meta_for_frame(r.b, r.runs_b, mean_b) if mean_b is not None else None
    for plane in ("hub", "vertical"):
        try:
            wa = wake_plane(mean_a, frame, plane, frame_opts["u_in"], frame_opts["ti_kind"], meta=meta_a)
        except InputError as exc:
            r.warnings.append(f"wake {plane}: {exc}")
            continue
        _wake_plane_part(r, sec, plane, wa, mean_b, meta_b, frame_opts)
    return sec


def _vortex_section(r: _Report, qsrc, instantaneous: bool, q_level: float | None) -> Section:
    """Q-criterion iso-surfaces of the flow field: a PNG and a VTK PolyData file for ParaView."""
    from fowt.post.vortex import render_q

    sec = Section("Vortices (Q-criterion)")
    try:
        res = render_q(qsrc, r.fig("q_criterion.png"), r.out / "q_isosurface.vtp", level=q_level,
                       title=f"Q-criterion, {r.la}" + (" (instantaneous U)" if instantaneous else " (mean U)"))
        sec.figure(Path(res["png"]).relative_to(r.out).as_posix(),
                   f"Q = {res['level']:.3g} 1/s^2 iso-surfaces coloured by |U|, free surface if present")
        sec.link("q_isosurface.vtp", "iso-surface for ParaView (VTK PolyData)")
    except InputError as exc:
        r.warnings.append(f"Q-criterion: {exc}")
    return sec


def build_report(path: str | Path, out: str | Path, vs: str | Path | None = None, t_start: float | None = None,
                 ti_kind: str = "streamwise", diameter: float | None = None, hub: Sequence[float] | None = None,
                 u_in: float | None = None, q_level: float | None = None, progress: bool = True) -> dict:
    """Write ``out/index.html`` and ``out/report.md`` (figures in ``out/figures``); returns a summary dict
    {"html", "markdown", "figures": [...], "sections": [...], "warnings": [...]}."""
    if ti_kind not in TI_KINDS:
        raise InputError("ti kind", ti_kind, f"one of {sorted(TI_KINDS)}")
    out = Path(out)
    stage = _Stages(progress)
    stage("reading the inputs")
    (out / "figures").mkdir(parents=True, exist_ok=True)
    a = discover(path)
    b = discover(vs) if vs is not None else None
    runs_a = _load_runs(a)
    runs_b = _load_runs(b) if b is not None else []
    la = a.label
    lb = b.label if b is not None else ""
    if b is not None and lb == la:
        la, lb = f"{la} (A)", f"{lb} (B)"
    r = _Report(out=out, a=a, b=b, runs_a=runs_a, runs_b=runs_b, la=la, lb=lb, t_start=t_start)
    sections: list[Section] = []

    stage("reading the flow fields")
    mean_a, inst_a = a.fields()
    mean_b, _ = b.fields() if b is not None else (None, None)
    meta_a = _meta_for_frame(a, runs_a, mean_a or inst_a)
    sections.append(_case_section(r, mean_a or inst_a, meta_a))
    if len(runs_a) == 1 and (b is None or len(runs_b) <= 1):
        stage("time histories, statistics, spectra")
        compare = [runs_a[0]] + runs_b[:1]
        sections.append(_time_history_section(r, compare))
        sections.append(_statistics_section(r, runs_a[0]))
        sections += [s for s in (_spectra_section(r, compare),) if s is not None]
    if a.is_sweep:
        stage("sweep table and figures")
        sections.append(_sweep_section(r))
    sections += _probe_sections(r)
    if mean_a is not None:
        stage("wake planes and profiles")
        frame_opts = {"diameter": diameter, "hub": hub, "u_in": u_in, "ti_kind": ti_kind}
        sections += [s for s in (_wake_section(r, mean_a, meta_a, mean_b, frame_opts),) if s is not None]
    qsrc = inst_a if inst_a is not None else (mean_a if mean_a is not None and mean_a.has("U") else None)
    if qsrc is not None:
        stage("Q-criterion iso-surfaces")
        sections.append(_vortex_section(r, qsrc, qsrc is inst_a, q_level))

    warnings = r.warnings
    if not sections or all(s.title == "Case" for s in sections):
        warnings.append("nothing to report beyond the case table: no run files, summary or flow fields found")
    stage("writing HTML and Markdown")
    title = f"fowt report: {la}" + (f" vs {lb}" if b is not None else "")
    html_path = _write_atomic(out / "index.html", _render_html(title, sections, warnings))
    md_path = _write_atomic(out / "report.md", _render_markdown(title, sections, warnings))
    stage.close()
    return {"html": str(html_path), "markdown": str(md_path), "figures": r.figures,
            "sections": [s.title for s in sections], "warnings": warnings}


class _Stages:
    """Progress of a report on stderr: the stage running and the time so far (stages differ widely in
    length: reading a large flow field or rendering the Q iso-surfaces dominates)."""

    def __init__(self, enabled: bool):
        import sys

        from tqdm import tqdm

        self.bar = tqdm(total=None, desc="report", disable=not enabled, file=sys.stderr, mininterval=0.0,
                        bar_format="{desc} [{elapsed}]")

    def __call__(self, name: str) -> None:
        self.bar.set_description_str(f"report: {name}")   # refreshes the line: the stage running, time so far

    def close(self) -> None:
        self.bar.set_description_str("report: done")
        self.bar.close()


def _is_constant(arr: np.ndarray) -> bool:
    """No variation over time in any column (exactly, or at round-off of its magnitude)."""
    a = np.asarray(arr, dtype=float)
    if a.size == 0 or not np.all(np.isfinite(a)):
        return False
    scale = max(float(np.max(np.abs(a))), 1e-300)
    return bool(np.all(np.ptp(a, axis=0) <= 1e-12 * scale))


def _plot_probes(probe, path: Path, label: str) -> Path:
    import matplotlib.pyplot as plt

    from fowt.post.plots import _save

    vals = probe.values if probe.values.ndim == 3 else probe.values[..., None]
    ncomp = vals.shape[2]
    fig, axes = plt.subplots(ncomp, 1, figsize=(10, 2.2 * ncomp + 0.8), sharex=True, squeeze=False)
    for c in range(ncomp):
        ax = axes[c, 0]
        for k in range(vals.shape[1]):
            loc = probe.locations[k] if k < len(probe.locations) else [np.nan] * 3
            ax.plot(probe.time, vals[:, k, c], lw=1.0, label=f"probe {k} ({', '.join(f'{v:g}' for v in loc)}) m")
        ax.set_ylabel(f"{probe.field}_{'xyz'[c] if ncomp == 3 else c} (m/s)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(f"OpenFOAM probes: {probe.field} -- {label}", fontsize=11)
    return _save(fig, path)


# --------------------------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------------------------


def _write_atomic(path: Path, text: str) -> Path:
    from fowt.io import atomic_write

    atomic_write(path, text)
    return path


_CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.6em 0 1.2em;font-size:0.85em}th,td{border:1px solid #bbb;padding:2px 6px}
th{background:#eee}td.num{text-align:right;font-family:monospace}figure{margin:1em 0}img{max-width:100%}
figcaption{font-size:0.85em;color:#555}.warn{color:#a40}caption{caption-side:bottom;font-size:0.8em;color:#555}"""


def _render_html(title: str, sections: list[Section], warnings: list[str]) -> str:
    e = html.escape
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(title)}</title>"
             f"<style>{_CSS}</style></head><body><h1>{e(title)}</h1>"]
    parts.append("<ul>" + "".join(f"<li><a href='#s{i}'>{e(s.title)}</a></li>" for i, s in enumerate(sections))
                 + "</ul>")
    for w in warnings:
        parts.append(f"<p class='warn'>note: {e(w)}</p>")
    for i, s in enumerate(sections):
        parts.append(f"<h2 id='s{i}'>{e(s.title)}</h2>")
        for blk in s.blocks:
            kind = blk[0]
            if kind == "text":
                parts.append(f"<p>{e(blk[1])}</p>")
            elif kind == "table":
                _, header, rows, caption = blk
                cap = f"<caption>{e(caption)}</caption>" if caption else ""
                head = "".join(f"<th>{e(str(h))}</th>" for h in header)
                body = "".join("<tr>" + "".join(
                    f"<td class='num'>{e(_fmt(v))}</td>" if isinstance(v, (float, int, np.floating))
                    else f"<td>{e(_fmt(v))}</td>" for v in r) + "</tr>" for r in rows)
                parts.append(f"<table>{cap}<tr>{head}</tr>{body}</table>")
            elif kind == "figure":
                parts.append(f"<figure><img src='{e(blk[1])}' alt='{e(blk[2])}'><figcaption>{e(blk[2])}"
                             "</figcaption></figure>")
            elif kind == "link":
                parts.append(f"<p><a href='{e(blk[1])}'>{e(blk[2])}</a></p>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def _md_cell(v: Any) -> str:
    return _fmt(v).replace("|", "\\|").replace("\n", " ")


def _render_markdown(title: str, sections: list[Section], warnings: list[str]) -> str:
    lines = [f"# {title}", ""]
    for w in warnings:
        lines += [f"> note: {w}", ""]
    for s in sections:
        lines += [f"## {s.title}", ""]
        for blk in s.blocks:
            kind = blk[0]
            if kind == "text":
                lines += [blk[1], ""]
            elif kind == "table":
                _, header, rows, caption = blk
                lines.append("| " + " | ".join(_md_cell(h) for h in header) + " |")
                lines.append("|" + "|".join("---" for _ in header) + "|")
                for r in rows:
                    lines.append("| " + " | ".join(_md_cell(v) for v in r) + " |")
                if caption:
                    lines += ["", f"*{caption}*"]
                lines.append("")
            elif kind == "figure":
                lines += [f"![{blk[2]}]({blk[1]})", "", f"*{blk[2]}*", ""]
            elif kind == "link":
                lines += [f"[{blk[2]}]({blk[1]})", ""]
    return "\n".join(lines) + "\n"
