"""The default LES case's wake can be post-processed over x/D = 1..8 (issue 17): ``fowt run CASE -o d && fowt wake
d --plane hub --json`` on the default case (its 11 D box, 240 s, time means over 120-240 s, floating platform,
controllers, elastic blades) returns a deficit and a TI at every station, none inside the outlet sponge, and the
deficit recovers downstream of its maximum. To stay affordable as a test the grid is R/4 (``les.yaml``); the
R/8 default itself is timed, with the same two commands, by ``benchmarks/les_default_run.py`` (docs/les.md)."""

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
    from fowt.coupling.builtin import default_les_case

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
    k = int(np.argmax(d))
    print(dict(zip(stations, d.round(3))), [rows[x]["ti"] for x in stations])
    assert 0.1 < d[k] < 0.9 and k < len(d) - 1           # a wake with its maximum inside 1..7 D
    assert d[-1] < 0.8 * d[k]                            # recovered by 8 D
    assert np.all(np.diff(d[k:]) < 0.01)                 # and recovering all the way downstream of the maximum
