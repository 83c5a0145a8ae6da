"""The default LES case's wake can be post-processed over x/D = 1..8 (issue 17): ``fowt run CASE -o d && fowt wake
d --plane hub --json`` on the default case (its 11 D box, 240 s, time means over 120-240 s, floating platform,
controllers, elastic blades) returns a time-mean deficit and a TI at every station, none inside the outlet sponge,
and the wake's deficit recovers downstream of its maximum. To stay affordable as a test the grid is R/4
(``les.yaml``). The wake is an annulus around the hub jet of the unloaded blade roots (the line kernel puts the
thrust where the blades carry it; the root cylinders inside r ~ 11 m carry no lift), so the wake's deficit is
the cross profile's maximum (``peak_deficit``): it peaks in the near wake and recovers downstream, while the
hub-height axis deficit builds as the annulus closes onto it. Measured at R/4 (this test, 2026-12-22): peak
deficit 0.33 at 1 D, maximum 0.38 at 4 D, 0.28 at 8 D; axis deficit 0.06 at 1 D to 0.17 at 8 D; TI 0.005-0.047.
The R/8 default, timed with the same two commands
by ``benchmarks/les_default_run.py`` (docs/les.md): peak deficit 0.39 at 1 D, maximum 0.47 at 4 D, 0.28 at
8 D; axis deficit 0.015 at 1 D, maximum 0.279 at 7 D, 0.271 at 8 D."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

SRC = str(Path(__file__).resolve().parents[2] / "src")


def _fowt(*args, cwd):
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-m", "fowt", *args], env=env, cwd=cwd, capture_output=True, text=True,
                       timeout=1800)
    assert p.returncode == 0, p.stderr[-3000:]
    return p.stdout


def test_default_case_wake_has_deficit_and_ti_from_1_to_8_D_and_recovers(tmp_path):
    from fowt.coupling.les import default_les_case

    default_les_case().write(tmp_path / "case")
    (tmp_path / "case" / "les.yaml").write_text("cells_per_radius: 4\n")
    _fowt("run", str(tmp_path / "case"), "-o", str(tmp_path / "d"), "--no-progress", cwd=tmp_path)
    out = json.loads(_fowt("wake", str(tmp_path / "d"), "--plane", "hub", "--json", cwd=tmp_path))
    rows = {round(r["x_over_D"], 6): r for r in out["centreline"]}
    stations = [float(k) for k in range(1, 9)]
    for x in stations:
        r = rows[x]
        assert r["deficit"] is not None and r["ti"] is not None, r
        assert "note" not in r, r                         # inside the field and upstream of the sponge
        assert 0.0 < r["ti"] < 0.5
    d = np.array([rows[x]["deficit"] for x in stations])
    print(dict(zip(stations, d.round(3))), [rows[x]["ti"] for x in stations])
    assert np.all((d > 0.02) & (d < 0.9))                # a wake at every station (time means, not a snapshot)
    assert d[4:].mean() > d[:2].mean()                   # the centreline deficit builds behind the hub
    peak = np.array([w["peak_deficit"] for w in out["wake"]])
    print("peak", peak.round(3))
    k = int(np.argmax(peak))
    assert 0.25 < peak[k] < 0.9 and k + 1 <= 5             # the wake's near-wake maximum ...
    assert peak[-1] < 0.9 * peak[k]                        # ... and its recovery downstream
    assert np.all(np.diff(peak[k:]) < 0.01)
