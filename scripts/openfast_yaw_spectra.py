"""Where the platform yaw's (and the fairlead tensions') STD sits in frequency, fowt beside OpenFAST (issue 18,
docs/validation_openfast.md, finding 3).

    python3 scripts/openfast_yaw_spectra.py RUN.h5 [RUN2.h5 ...] --reference ../shared/reference/openfast_oc3

Prints, over the reference's window 100-300 s, the STD of each channel in frequency bands (one-sided
periodogram with a rectangular window: the band's variance is the sum of its bins, the total is the STD) and the
amplitude and phase relative to the platform pitch of a sine fitted at the wave frequency 1 / 9.758065 s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

BANDS = ((0.0, 0.03), (0.03, 0.08), (0.08, 0.095), (0.095, 0.11), (0.11, 0.17), (0.17, 0.23), (0.23, 0.5),
         (0.5, 0.7), (0.7, 1e9))
WAVE_HZ = 1.0 / 9.758065
#: (OpenFAST column, fowt channel, column of a 2-D fowt channel, scale of the fowt value to OpenFAST's unit)
CHANNELS = (("PtfmYaw_[deg]", "platform_yaw_deg", None, 1.0), ("PtfmRoll_[deg]", "platform_roll_deg", None, 1.0),
            ("PtfmSway_[m]", "platform_sway_m", None, 1.0), ("TwrBsMzt_[kN-m]", "tower_base_mz_Nm", None, 1e-3),
            ("T[1]_[N]", "mooring_tension_N", 0, 1.0), ("T[2]_[N]", "mooring_tension_N", 1, 1.0),
            ("T[3]_[N]", "mooring_tension_N", 2, 1.0))


def window(t, x, t0=100.0, t1=300.0):
    m = (t >= t0) & (t <= t1)
    return t[m], np.asarray(x, dtype=float)[m]


def band_std(t, x):
    """STD of x in each of BANDS (and the total) from the one-sided periodogram of the windowed signal."""
    t, x = window(t, x)
    x = x - x.mean()
    n = x.size
    P = 2.0 * np.abs(np.fft.rfft(x)) ** 2 / n ** 2
    P[0] /= 2.0
    if n % 2 == 0:
        P[-1] /= 2.0
    f = np.fft.rfftfreq(n, float(np.median(np.diff(t))))
    return [float(np.sqrt(P[(f >= a) & (f < b)].sum())) for a, b in BANDS], float(np.sqrt(P.sum()))


def phasor(t, x, f=WAVE_HZ):
    """Complex amplitude z of the least-squares fit mean + Re(z e^{i 2 pi f t})."""
    t, x = window(t, x)
    A = np.column_stack([np.ones_like(t), np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)])
    c = np.linalg.lstsq(A, x, rcond=None)[0]
    return c[1] - 1j * c[2]


def report(label, t, series, pitch):
    zp = phasor(t, pitch)
    print(f"{label}: pitch amplitude at the wave frequency {abs(zp):.4f} deg")
    head = " ".join(f"{a:g}-{b:g}" if b < 1e8 else f">{a:g}" for a, b in BANDS)
    print(f"  {'channel':16s} {'STD':>10s} | band STDs ({head} Hz) | wave amplitude, phase to pitch")
    for name, x in series:
        bands, tot = band_std(t, x)
        z = phasor(t, x)
        print(f"  {name:16s} {tot:10.4g} | " + " ".join(f"{b:.4g}" for b in bands)
              + f" | {abs(z):.4g} {np.degrees(np.angle(z / zp)):+.1f} deg")


def main(argv=None) -> int:
    import pandas as pd

    from fowt.post.timeseries import read_run

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", help="fowt run files (run.h5)")
    ap.add_argument("--reference", required=True, help="the OpenFAST reference folder (case1_openfast_20Hz.csv)")
    a = ap.parse_args(argv)
    ref = pd.read_csv(Path(a.reference) / "case1_openfast_20Hz.csv")
    t = ref["Time_[s]"].to_numpy()
    report("OpenFAST", t, [(c, ref[c].to_numpy()) for c, *_ in CHANNELS], ref["PtfmPitch_[deg]"].to_numpy())
    for path in a.runs:
        r = read_run(path)
        tf = np.asarray(r.time)
        series = []
        for c, name, col, scale in CHANNELS:
            v = np.asarray(r.series[name], dtype=float)
            series.append((c, scale * (v[:, col] if col is not None else v)))
        report(str(path), tf, series, np.asarray(r.series["platform_pitch_deg"], dtype=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
