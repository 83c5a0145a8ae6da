"""Wall time of the default run (issue 17): ``fowt run -o DIR`` (no case: the default OC3 case 1 on the built-in
LES, 240 s, dx = R/8, the 8.5 D wake box) followed by ``fowt wake DIR --plane hub --json``, both as the user runs
them (subprocesses of this Python, with this checkout's sources first on PYTHONPATH). Prints JSON: the wall and
CPU time of each command, the load average before and after (the machine is shared: say so), the grid, and
the wake's deficit and TI at x/D = 1..8 (on the rotor axis, and the hub-height profile's peak deficit) with the
rotor power and thrust means of the averaging window.

    PYTHONPATH=src python3 benchmarks/les_default_run.py [--out DIR] [--settings 'cells_per_radius: 12']
                                                         [--duration S]

``--settings``: YAML lines written to the default case's ``les.yaml`` (e.g. the finer grid of the in-box
convergence check); the case then runs from ``DIR/case``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _cmd(args, env, cwd):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "fowt", *args], env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"fowt {' '.join(args)} failed:\n{p.stderr[-4000:]}")
    return p.stdout, {"wall_s": wall, "cpu_s": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime),
                      "peak_rss_MB": r1.ru_maxrss / 1024.0}


def _dominant_period(t, x) -> float:
    """Period (s) of the largest peak of the Hann-windowed amplitude spectrum, refined by a parabola through the
    peak bin and its neighbours (the window holds ~12 periods: bins alone are 8 % apart)."""
    import numpy as np

    y = (np.asarray(x, dtype=float) - np.mean(x)) * np.hanning(len(x))
    amp = np.abs(np.fft.rfft(y))
    f = np.fft.rfftfreq(len(y), float(t[1] - t[0]))
    i = int(np.argmax(amp[1:])) + 1
    if 1 < i < len(amp) - 1:
        a, b, c = np.log(amp[i - 1:i + 2] + 1e-300)
        i = i + 0.5 * (a - c) / (a - 2 * b + c)
    return float(1.0 / (i * (f[1] - f[0])))


def _case_wave_period(out) -> float:
    import yaml

    return float(yaml.safe_load((out / "case.yaml").read_text())["waves"]["period_s"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="output directory (default: a temporary one)")
    ap.add_argument("--settings", default=None, help="les.yaml lines for the default case")
    ap.add_argument("--duration", type=float, default=None, help="simulated time (s; default: the case's 240 s)")
    args = ap.parse_args()
    src = str(Path(__file__).resolve().parents[1] / "src")
    env = dict(os.environ, PYTHONPATH=src + os.pathsep + os.environ.get("PYTHONPATH", ""))
    work = Path(args.out or tempfile.mkdtemp(prefix="fowt-default-"))
    work.mkdir(parents=True, exist_ok=True)
    out = work / "d"
    run_args = ["run", "-o", str(out), "--no-progress", "--json"]
    if args.duration:
        run_args += ["--duration", str(args.duration)]
    if args.settings:
        sys.path.insert(0, src)
        from fowt.coupling.les import default_les_case

        case_dir = work / "case"
        default_les_case().write(case_dir)
        (case_dir / "les.yaml").write_text(args.settings.replace("\\n", "\n") + "\n")
        run_args.insert(1, str(case_dir))
    load0 = os.getloadavg()
    stdout, run_t = _cmd(run_args, env, work)
    load1 = os.getloadavg()
    summary = json.loads(stdout)
    wake_out, wake_t = _cmd(["wake", str(out), "--plane", "hub", "--json"], env, work)
    wake = json.loads(wake_out)

    sys.path.insert(0, src)
    import numpy as np

    from fowt.coupling.output import read_run

    r = read_run(out / "run.h5")
    half = r.time >= 0.5 * (r.time[-1] + r.time[1] - r.time[0])
    peak = {round(w["x_over_D"], 6): w.get("peak_deficit") for w in wake["wake"]}
    rows = [dict(c, peak_deficit=peak.get(round(c["x_over_D"], 6)))
            for c in wake["centreline"] if 1.0 - 1e-9 <= c["x_over_D"] <= 8.0 + 1e-9]
    print(json.dumps({
        "command": "fowt run -o d && fowt wake d --plane hub --json" + (f" (les.yaml: {args.settings})"
                                                                        if args.settings else ""),
        "run": run_t, "wake": wake_t, "simulated_s": summary["simulated_s"],
        "realtime_factor": summary["simulated_s"] / run_t["wall_s"],
        "load_average_before": load0, "load_average_after": load1, "cpu_count": os.cpu_count(),
        "kernel": summary["les"]["kernel"] if summary.get("les") else None,
        "rotor_power_mean_W": float(np.mean(r["rotor_power_W"][half])),
        "rotor_thrust_mean_N": float(np.mean(r["rotor_thrust_N"][half])),
        "gen_power_mean_W": float(np.mean(r["gen_power_W"][half])),
        # the swings of the averaging window and their period (the regular sea's, OC3 case 1: docs/les.md)
        "swings": {name: {"min": float(np.min(r[name][half])), "max": float(np.max(r[name][half])),
                          "period_s": _dominant_period(r.time[half], r[name][half])}
                   for name in ("rotor_power_W", "rotor_thrust_N", "rotor_speed_rpm", "blade_pitch_deg",
                                "platform_pitch_deg", "platform_surge_m")},
        "wave_period_s": float(summary.get("wave_period_s") or _case_wave_period(out)),
        "centreline": rows, "output": str(out)}, indent=1))


if __name__ == "__main__":
    main()
