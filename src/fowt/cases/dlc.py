"""Design-load-case (DLC) tables after IEC 61400-3-1:2019 (with IEC 61400-1:2019 for the wind), the metocean
site table they draw on, and the case directories and manifest of a DLC batch.

A batch is one case directory per (DLC, wind speed, sea state, yaw error, seed) under the batch root
(``dlc1.2/u12.0_y+0_s3/case.yaml``), a ``manifest.csv`` listing every case with its parameters, the site table
used (``site.csv``) and ``batch.json`` (the options that wrote the batch). The case files use the case-file
keys of the turbulent-wind and irregular-sea models (docs/dlc.md): ``wind.kind: turbulent`` with
``iec_class``/``ti_percent``/``turbulence_seed``, ``waves.kind: jonswap`` with ``hs_m``, ``tp_s``, ``gamma`` and
``wave_seed``. ``wind_model="steady"`` and ``sea_model="regular"`` write today's steady power-law wind and a
regular Airy wave of height Hs and period Tp instead (screening runs, and runs before the turbulence and sea
models are there).

Seeds are a function of the conditions, never of the position in the table: the turbulence seed of seed
number s at hub-height wind speed U is ``100 * round(10 U) + s`` and the wave seed ``5_000_000 +`` that, so
DLC 1.1, 1.2 and 1.6 at the same U and s run in the same turbulence box, a rerun regenerates identical boxes
and seas, and the same case directory run with another flow model sees the same inflow and sea.

The DLCs (IEC 61400-3-1:2019 Table 1; the clauses and what each means are in docs/dlc.md):

* 1.1 power production, NTM, NSS (E[Hs | U]), ultimate (with extrapolation), partial safety factor 1.25;
* 1.2 power production, NTM, NSS, fatigue (weighted by the wind-speed distribution);
* 1.6 power production, NTM, severe sea state SSS, ultimate, partial safety factor 1.35;
* 6.1 parked (rotor standing still, blades feathered), EWM turbulent at V_ref (TI 11 %), extreme sea state
  ESS (Hs50, Tp50), yaw misalignment -8, 0, +8 deg, ultimate, partial safety factor 1.35.
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fowt.errors import InputError

#: IEC 61400-1:2019 Table 1: reference wind speed V_ref (m/s) per wind-turbine class
VREF = {"I": 50.0, "II": 42.5, "III": 37.5}
#: IEC 61400-1:2019 Table 1: turbulence intensity I_ref per turbulence category
IREF = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}
#: IEC 61400-3-1:2019 6.3: normal wind profile exponent offshore; 6.3.2.1 / 61400-1 6.3.3.2: EWM exponent
SHEAR_NWP = 0.14
SHEAR_EWM = 0.11
#: IEC 61400-1:2019 6.3.3.2: turbulent EWM, sigma_1 = 0.11 V_hub
TI_EWM_PERCENT = 11.0
#: NREL 5-MW cut-in, cut-out (Jonkman et al. 2009, NREL/TP-500-38060, Table 1-1)
CUT_IN, CUT_OUT = 3.0, 25.0

#: NREL 5-MW steady-state rotor speed (rpm) and blade pitch (deg) against hub-height wind speed (Jonkman et
#: al. 2009, NREL/TP-500-38060, Fig. 9-1 data): the initial conditions of operating DLC cases, so a case
#: starts near its operating point as OpenFAST DLC setups do
_OP_WIND = np.array([3, 4, 5, 6, 7, 8, 9, 10, 11, 11.4, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25.0])
_OP_RPM = np.array([6.972, 7.183, 7.506, 7.942, 8.469, 9.156, 10.296, 11.431, 11.89, 12.1, 12.1, 12.1, 12.1,
                    12.1, 12.1, 12.1, 12.1, 12.1, 12.1, 12.1, 12.1, 12.1, 12.1, 12.1])
_OP_PITCH = np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3.823, 6.602, 8.668, 10.45, 12.055, 13.536, 14.92, 16.226,
                      17.473, 18.699, 19.941, 21.177, 22.347, 23.469])


def operating_point(wind_speed: float) -> tuple[float, float]:
    """(rotor speed rpm, pitch deg) of the NREL 5-MW at hub-height ``wind_speed`` (clamped to 3..25 m/s)."""
    u = float(np.clip(wind_speed, _OP_WIND[0], _OP_WIND[-1]))
    return float(np.interp(u, _OP_WIND, _OP_RPM)), float(np.interp(u, _OP_WIND, _OP_PITCH))


def jonswap_gamma(hs: float, tp: float) -> float:
    """Peak-enhancement factor from Tp / sqrt(Hs) (IEC 61400-3-1:2019 Annex B; DNV-RP-C205 3.5.5.5)."""
    r = tp / math.sqrt(hs) if hs > 0 else np.inf
    if r <= 3.6:
        return 5.0
    if r >= 5.0:
        return 1.0
    return float(math.exp(5.75 - 1.15 * r))


# -- site table -----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SiteTable:
    """Metocean conditions against hub-height 10-min mean wind speed: normal sea state (Hs, Tp expected given
    U), severe sea state (Hs_SSS, Tp_SSS), the 50-year extreme sea state (Hs50, Tp50), the long-term wind
    distribution (Weibull scale, shape at hub height) and the water depth."""

    name: str
    wind_speed: np.ndarray
    hs: np.ndarray
    tp: np.ndarray
    hs_sss: np.ndarray
    tp_sss: np.ndarray
    hs50: float
    tp50: float
    weibull_scale: float
    weibull_shape: float
    depth: float = 320.0
    source: str = ""
    probability: np.ndarray | None = field(default=None, compare=False)

    def _interp(self, values: np.ndarray, u: float, what: str) -> float:
        lo, hi = float(self.wind_speed[0]), float(self.wind_speed[-1])
        if not lo - 1e-9 <= u <= hi + 1e-9:
            raise InputError("wind", u, f"a wind speed inside the site table {self.name} ({lo:g}..{hi:g} m/s) "
                             f"for {what}")
        return float(np.interp(u, self.wind_speed, values))

    def normal_sea(self, u: float) -> tuple[float, float]:
        """(Hs m, Tp s) of the normal sea state at hub-height wind ``u``."""
        return self._interp(self.hs, u, "Hs"), self._interp(self.tp, u, "Tp")

    def severe_sea(self, u: float) -> tuple[float, float]:
        return self._interp(self.hs_sss, u, "Hs_SSS"), self._interp(self.tp_sss, u, "Tp_SSS")

    def rows(self) -> list[dict]:
        out = []
        for i, u in enumerate(self.wind_speed):
            row = {"wind_speed_mps": float(u), "hs_m": float(self.hs[i]), "tp_s": float(self.tp[i]),
                   "hs_sss_m": float(self.hs_sss[i]), "tp_sss_s": float(self.tp_sss[i])}
            if self.probability is not None:
                row["probability"] = float(self.probability[i])
            out.append(row)
        return out

    def write_csv(self, path: str | os.PathLike) -> Path:
        from fowt.io import atomic_write

        rows = self.rows()

        def write(tmp):
            with open(tmp, "w", newline="") as fh:
                fh.write(f"# site {self.name}: {self.source}\n")
                fh.write(f"# hs50_m={self.hs50:.4g} tp50_s={self.tp50:.4g} weibull_scale_mps="
                         f"{self.weibull_scale:.4g} weibull_shape={self.weibull_shape:.4g} depth_m={self.depth:g}\n")
                w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                w.writeheader()
                for r in rows:
                    w.writerow({k: f"{v:.6g}" for k, v in r.items()})

        atomic_write(Path(path), write)
        return Path(path)


#: Johannessen, Meling & Haver (2001), "Joint distribution for wind and waves in the northern North Sea",
#: ISOPE 2001 (Statfjord/northern North Sea hindcast 1973-1999): U10 (1-hour mean, 10 m) Weibull(k 1.708, A
#: 8.426); Hs | U10 Weibull with shape 2.0 + 0.135 U and scale 1.8 + 0.100 U^1.322; mean Tp | Hs, U10 =
#: (4.883 + 2.68 Hs^0.529) (1 - 0.19 (U - u(Hs)) / u(Hs)), u(Hs) = 1.764 + 3.426 Hs^0.78.
_JMH_WIND = (1.708, 8.426)


def _jmh_hs_params(u10):
    return 2.0 + 0.135 * u10, 1.8 + 0.100 * np.power(u10, 1.322)


def _jmh_tp(hs, u10):
    tp_bar = 4.883 + 2.68 * np.power(hs, 0.529)
    u_bar = 1.764 + 3.426 * np.power(hs, 0.78)
    return tp_bar * (1.0 - 0.19 * (u10 - u_bar) / u_bar)


def _jmh_hs50(return_years: float = 50.0, sea_state_hours: float = 3.0) -> float:
    """Hs with an exceedance probability of one 3-hour sea state in ``return_years`` from the joint model's
    marginal P(Hs > h) = int f_U(u) exp(-(h / beta(u))^alpha(u)) du."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    k, a = _JMH_WIND
    p = sea_state_hours / (return_years * 365.25 * 24.0)

    def exceed(h):
        def f(u):
            alpha, beta = _jmh_hs_params(u)
            return k / a * (u / a) ** (k - 1) * np.exp(-(u / a) ** k) * np.exp(-(h / beta) ** alpha)
        return quad(f, 0.0, 80.0, limit=200)[0]

    return float(brentq(lambda h: exceed(h) - p, 1.0, 40.0, xtol=1e-6))


def oc3_site(wind_speeds=None, hub_height: float = 90.0) -> SiteTable:
    """The default OC3-Hywind (northern North Sea, 320 m) site: the Johannessen-Meling-Haver joint model at
    hub-height wind speeds (U10 = U_hub (10 / z_hub)^0.14, IEC 61400-3-1 NWP); NSS = expected Hs and its mean
    Tp; SSS = the 50-year Hs at every wind speed (the conservative choice IEC 61400-3-1:2019 allows for the SSS);
    wind distribution = the model's U10 Weibull moved to hub height."""
    u = np.arange(2.0, 30.01, 1.0) if wind_speeds is None else np.asarray(sorted(set(wind_speeds)), float)
    from scipy.special import gamma as gamma_fn

    u10 = u * (10.0 / hub_height) ** SHEAR_NWP
    alpha, beta = _jmh_hs_params(u10)
    hs = beta * gamma_fn(1.0 + 1.0 / alpha)
    tp = _jmh_tp(hs, u10)
    hs50 = _jmh_hs50()
    tp50 = float(4.883 + 2.68 * hs50 ** 0.529)
    k, a = _JMH_WIND
    return SiteTable(name="oc3", wind_speed=u, hs=hs, tp=tp, hs_sss=np.full_like(u, hs50),
                     tp_sss=np.full_like(u, tp50), hs50=hs50, tp50=tp50,
                     weibull_scale=a * (hub_height / 10.0) ** SHEAR_NWP, weibull_shape=k, depth=320.0,
                     source="Johannessen, Meling & Haver (2001) joint wind-wave model, northern North Sea; "
                            "Hs_SSS = Hs50 (conservative choice allowed by IEC 61400-3-1 for the SSS)")


def read_site_csv(path: str | os.PathLike, *, hs50: float | None = None, tp50: float | None = None,
                  weibull: tuple[float, float] | None = None, depth: float = 320.0) -> SiteTable:
    """A user site table: CSV with columns ``wind_speed_mps, hs_m, tp_s`` and optionally ``hs_sss_m, tp_sss_s``
    (severe sea; default Hs50, Tp50) and ``probability`` (fraction of time per wind speed, for the fatigue
    weighting instead of a Weibull). Lines starting with '#' are comments; a comment may set
    ``hs50_m=..  tp50_s=..  weibull_scale_mps=..  weibull_shape=..  depth_m=..`` (as the written site.csv does)."""
    p = Path(path)
    if not p.is_file():
        raise InputError("site", str(path), "a CSV site table with columns wind_speed_mps, hs_m, tp_s")
    meta, lines = {}, []
    for line in p.read_text().splitlines():
        if line.lstrip().startswith("#"):
            for tok in line.lstrip("# ").split():
                if "=" in tok:
                    k, _, val = tok.partition("=")
                    try:
                        meta[k] = float(val)
                    except ValueError:
                        pass
        elif line.strip():
            lines.append(line)
    rows = list(csv.DictReader(lines))
    need = ("wind_speed_mps", "hs_m", "tp_s")
    if not rows or any(c not in rows[0] for c in need):
        raise InputError("site", str(path), f"a header with the columns {', '.join(need)}",
                         hint=f"found columns: {', '.join(rows[0]) if rows else 'none'}")

    def col(name, default=None):
        out = []
        for i, r in enumerate(rows):
            text = r.get(name)
            if text is None or text == "":
                if default is None:
                    raise InputError(f"site row {i + 2} column {name}", text, "a number", file=str(p))
                out.append(default)
                continue
            try:
                x = float(text)
            except ValueError:
                raise InputError(f"site row {i + 2} column {name}", text, "a number", file=str(p)) from None
            if not np.isfinite(x) or x < 0:
                raise InputError(f"site row {i + 2} column {name}", text, "a finite number >= 0", file=str(p))
            out.append(x)
        return np.array(out)

    u = col("wind_speed_mps")
    order = np.argsort(u)
    if np.any(np.diff(u[order]) <= 0):
        raise InputError("site column wind_speed_mps", list(u), "distinct wind speeds", file=str(p))
    hs50 = hs50 if hs50 is not None else meta.get("hs50_m")
    tp50 = tp50 if tp50 is not None else meta.get("tp50_s")
    if weibull is None:
        weibull = (meta.get("weibull_scale_mps", 11.28), meta.get("weibull_shape", 2.0))
    hs, tp = col("hs_m")[order], col("tp_s")[order]
    if np.any(hs <= 0) or np.any(tp <= 0):
        raise InputError("site columns hs_m, tp_s", None, "Hs > 0 m and Tp > 0 s in every row", file=str(p))
    has_sss = "hs_sss_m" in rows[0]
    if (hs50 is None or tp50 is None) and not has_sss:
        hs50 = hs50 if hs50 is not None else float("nan")
        tp50 = tp50 if tp50 is not None else float("nan")
    hs_sss = col("hs_sss_m", hs50)[order] if has_sss else np.full_like(u, hs50 if hs50 is not None else np.nan)
    tp_sss = col("tp_sss_s", tp50)[order] if "tp_sss_s" in rows[0] else np.full_like(u, tp50 if tp50 is not None
                                                                                     else np.nan)
    prob = col("probability")[order] if "probability" in rows[0] else None
    return SiteTable(name=p.stem, wind_speed=u[order], hs=hs, tp=tp, hs_sss=hs_sss, tp_sss=tp_sss,
                     hs50=float(hs50) if hs50 is not None else float("nan"),
                     tp50=float(tp50) if tp50 is not None else float("nan"),
                     weibull_scale=float(weibull[0]), weibull_shape=float(weibull[1]),
                     depth=float(meta.get("depth_m", depth)), source=str(p), probability=prob)


# -- DLC definitions ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DLC:
    """One design load case of IEC 61400-3-1:2019 Table 1."""

    name: str
    situation: str            # power production | parked
    wind: str                 # NTM | EWM
    sea: str                  # NSS | SSS | ESS
    load: str                 # U (ultimate) | F (fatigue)
    psf: float                # partial safety factor on loads (IEC 61400-1:2019 Table 3), 1 for fatigue
    yaw_errors: tuple = (0.0,)
    clause: str = ""


DLCS = {
    "1.1": DLC("1.1", "power production", "NTM", "NSS", "U", 1.25, clause="IEC 61400-3-1:2019 7.4 (power production), Table 1"),
    "1.2": DLC("1.2", "power production", "NTM", "NSS", "F", 1.0, clause="IEC 61400-3-1:2019 7.4 (power production), Table 1"),
    "1.6": DLC("1.6", "power production", "NTM", "SSS", "U", 1.35, clause="IEC 61400-3-1:2019 7.4 (power production), Table 1"),
    "6.1": DLC("6.1", "parked", "EWM", "ESS", "U", 1.35, yaw_errors=(-8.0, 0.0, 8.0),
               clause="IEC 61400-3-1:2019 7.4 (parked), Table 1; IEC 61400-1:2019 (yaw misalignment +-8 deg "
                      "with the turbulent EWM)"),
}


def parse_class(text: str) -> tuple[str, str]:
    """'IB' -> ('I', 'B'): IEC wind-turbine class and turbulence category."""
    t = text.strip().upper()
    for wc in ("III", "II", "I"):
        if t.startswith(wc) and t[len(wc):] in IREF:
            return wc, t[len(wc):]
    raise InputError("class", text, "an IEC class and turbulence category such as IA, IB, IIC, IIIA+")


def seeds_for(wind_speed: float, seed: int) -> tuple[int, int]:
    """(turbulence seed, wave seed) of seed number ``seed`` at ``wind_speed`` (see the module docstring)."""
    t = 100 * int(round(10.0 * wind_speed)) + int(seed)
    return t, 5_000_000 + t


@dataclass(frozen=True)
class BatchOptions:
    standard: str = "iec61400-3"
    dlcs: tuple = ("1.2",)
    turbine_class: str = "IB"
    wind_speeds: tuple = tuple(float(u) for u in range(4, 25, 2))
    seeds: int = 6
    duration: float = 600.0       # analysed time per case (s)
    transient: float = 60.0       # start-up time simulated first and left out of the statistics (s)
    dt: float = 0.01
    output_every: int = 5         # 20 Hz output at dt 0.01
    wind_model: str = "turbulent"  # turbulent | steady
    sea_model: str = "irregular"   # irregular | regular
    model: str = "engineering"
    turbine: str = "nrel5mw_oc3"
    hub_height: float = 90.0
    yaw_errors: tuple | None = None   # override the yaw errors of every DLC
    site: str = "oc3"

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def case_id(dlc: str, u: float, yaw: float, seed: int) -> str:
    return f"dlc{dlc}/u{u:04.1f}_y{yaw:+03.0f}_s{seed}"


def case_table(opts: BatchOptions, site: SiteTable) -> list[dict]:
    """Every case of the batch as a row: its parameters (manifest columns) and its case-file mapping."""
    if opts.standard != "iec61400-3":
        raise InputError("standard", opts.standard, "iec61400-3")
    wind_class, turb = parse_class(opts.turbine_class)
    vref = VREF[wind_class]
    rows = []
    for name in opts.dlcs:
        if name not in DLCS:
            raise InputError("dlc", name, f"one of {', '.join(DLCS)}")
        dlc = DLCS[name]
        yaws = tuple(opts.yaw_errors) if opts.yaw_errors is not None else dlc.yaw_errors
        if dlc.situation == "parked":
            winds = [vref]
        else:
            winds = [u for u in opts.wind_speeds]
            bad = [u for u in winds if not CUT_IN <= u <= CUT_OUT]
            if bad:
                raise InputError("wind", bad, f"power-production wind speeds within cut-in {CUT_IN:g} and "
                                 f"cut-out {CUT_OUT:g} m/s for DLC {name}")
        for u in winds:
            if dlc.sea == "NSS":
                hs, tp = site.normal_sea(u)
            elif dlc.sea == "SSS":
                hs, tp = site.severe_sea(u)
            else:
                hs, tp = site.hs50, site.tp50
            if not (np.isfinite(hs) and np.isfinite(tp)):
                raise InputError("site", site.name, f"the {dlc.sea} sea state for DLC {name} (give hs50/tp50 "
                                 "or hs_sss_m/tp_sss_s columns)")
            for yaw in yaws:
                for s in range(1, opts.seeds + 1):
                    rows.append(_case_row(opts, dlc, u, yaw, s, hs, tp, turb, site))
    return rows


def _case_row(opts: BatchOptions, dlc: DLC, u: float, yaw: float, seed: int, hs: float, tp: float, turb: str,
              site: SiteTable) -> dict:
    tseed, wseed = seeds_for(u, seed)
    parked = dlc.situation == "parked"
    shear = SHEAR_EWM if dlc.wind == "EWM" else SHEAR_NWP
    gamma = jonswap_gamma(hs, tp)
    if opts.wind_model == "turbulent":
        wind = {"kind": "turbulent", "speed_mps": float(u), "shear_exponent": shear,
                "reference_height_m": opts.hub_height, "direction_deg": float(yaw), "turbulence_model": "kaimal",
                "turbulence_seed": tseed}
        if dlc.wind == "EWM":
            wind |= {"iec_class": "none", "ti_percent": TI_EWM_PERCENT}
        else:
            wind |= {"iec_class": turb}
    elif opts.wind_model == "steady":
        wind = {"speed_mps": float(u), "shear_exponent": shear, "reference_height_m": opts.hub_height,
                "direction_deg": float(yaw)}
    else:
        raise InputError("wind_model", opts.wind_model, "turbulent or steady")
    if opts.sea_model == "irregular":
        waves = {"kind": "jonswap", "hs_m": round(hs, 4), "tp_s": round(tp, 4), "gamma": round(gamma, 4),
                 "wave_seed": wseed, "heading_deg": float(yaw), "depth_m": site.depth}
    elif opts.sea_model == "regular":
        waves = {"kind": "airy", "amplitude_m": round(hs / 2.0, 4), "period_s": round(tp, 4),
                 "heading_deg": float(yaw), "depth_m": site.depth}
    else:
        raise InputError("sea_model", opts.sea_model, "irregular or regular")
    if parked:
        control = {"enabled": False, "rotor_speed_rpm": 0.0, "pitch_deg": 90.0}
    else:
        rpm, pitch = operating_point(u)
        control = {"enabled": True, "rotor_speed_rpm": round(rpm, 4), "pitch_deg": round(pitch, 4)}
    cid = case_id(dlc.name, u, yaw, seed)
    total = opts.transient + opts.duration
    case = {"name": cid.replace("/", "_"),
            "description": f"IEC 61400-3-1 DLC {dlc.name} ({dlc.situation}, {dlc.wind}, {dlc.sea}): U = {u:g} m/s, "
                           f"Hs = {hs:.3g} m, Tp = {tp:.3g} s, yaw error {yaw:+g} deg, seed {seed}",
            "turbine": opts.turbine, "model": opts.model, "duration_s": total, "dt_s": opts.dt,
            "wind": wind, "waves": waves, "control": control,
            "output": {"every_n_steps": opts.output_every, "checkpoint_every_s": 60.0}}
    row = {"case_id": cid, "dlc": dlc.name, "situation": dlc.situation, "wind_condition": dlc.wind,
           "sea_condition": dlc.sea, "load_type": dlc.load, "psf": dlc.psf, "wind_speed_mps": float(u),
           "yaw_error_deg": float(yaw), "seed": seed, "wind_kind": wind.get("kind", "power_law"),
           "iec_class": wind.get("iec_class", ""), "ti_percent": wind.get("ti_percent", ""),
           "turbulence_seed": tseed if opts.wind_model == "turbulent" else "", "shear_exponent": shear,
           "wave_kind": waves["kind"], "hs_m": round(hs, 4), "tp_s": round(tp, 4),
           "gamma": round(gamma, 4) if opts.sea_model == "irregular" else "",
           "wave_seed": wseed if opts.sea_model == "irregular" else "", "wave_heading_deg": float(yaw),
           "rotor_speed_init_rpm": control["rotor_speed_rpm"], "pitch_init_deg": control["pitch_deg"],
           "duration_s": total, "transient_s": opts.transient, "analysis_s": opts.duration}
    return {"row": row, "case": case}


MANIFEST = "manifest.csv"
BATCH_FILE = "batch.json"


def write_batch(root: str | os.PathLike, opts: BatchOptions, site: SiteTable, *, overwrite: bool = False) -> dict:
    """Write every case directory, ``manifest.csv``, ``site.csv`` and ``batch.json`` under ``root``; returns
    {"root", "manifest", "cases"}. Existing case files with the same content are left untouched (a rerun of
    ``dlc new`` does not invalidate finished results); a case file that would change while its case holds a
    result is refused (:class:`fowt.errors.ResultExistsError`) unless ``overwrite``, and the result then
    counts as stale and reruns."""
    import yaml

    from fowt.errors import ResultExistsError
    from fowt.io import atomic_write

    root = Path(root)
    table = case_table(opts, site)
    texts = {}
    held = []
    for item in table:
        d = root / item["row"]["case_id"]
        text = ("# fowt DLC case (written by 'fowt dlc new'; keys not given take the defaults of "
                "'fowt case show')\n" + yaml.safe_dump(item["case"], sort_keys=False))
        p = d / "case.yaml"
        texts[p] = text
        if p.exists() and p.read_text() != text and ((d / "results.json").exists() or (d / "run.h5").exists()):
            held.append(item["row"]["case_id"])
    if held and not overwrite:
        raise ResultExistsError(f"{root} already holds results of {len(held)} case(s) this table would change "
                                f"(e.g. {held[0]}); --overwrite replaces their case files (the results then rerun)")
    root.mkdir(parents=True, exist_ok=True)
    for p, text in texts.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        if not p.exists() or p.read_text() != text:
            atomic_write(p, text)
    rows = [t["row"] for t in table]

    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)

    atomic_write(root / MANIFEST, write)
    site.write_csv(root / "site.csv")
    atomic_write(root / BATCH_FILE, json.dumps({"options": opts.to_json(), "site": site.name,
                                                "site_source": site.source, "hs50_m": site.hs50,
                                                "tp50_s": site.tp50, "weibull_scale_mps": site.weibull_scale,
                                                "weibull_shape": site.weibull_shape, "n_cases": len(rows)},
                                               indent=2))
    return {"root": str(root), "manifest": str(root / MANIFEST), "cases": [r["case_id"] for r in rows]}


def read_manifest(root: str | os.PathLike) -> list[dict]:
    """The manifest rows (numbers as floats/ints where they parse)."""
    p = Path(root) / MANIFEST
    if not p.is_file():
        raise InputError("batch", str(root), f"a DLC batch directory holding {MANIFEST} (write one with "
                         "'fowt dlc new ... -o DIR')")
    out = []
    with open(p, newline="") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = int(v) if v.lstrip("+-").isdigit() else float(v)
                except (ValueError, AttributeError):
                    row[k] = v
                if k in ("case_id", "dlc"):
                    row[k] = v
            out.append(row)
    return out


def read_batch_options(root: str | os.PathLike) -> dict:
    p = Path(root) / BATCH_FILE
    return json.loads(p.read_text()) if p.is_file() else {}


__all__ = ["DLC", "DLCS", "SiteTable", "BatchOptions", "oc3_site", "read_site_csv", "case_table", "write_batch",
           "read_manifest", "operating_point", "jonswap_gamma", "parse_class", "seeds_for", "case_id"]
