"""Issue 9 end to end on OpenFOAM: a coupled pimpleFoam run with fowt's actuator-line source (Debian's v1912 +
the fowt adapter), then ``fowt report`` and ``fowt wake`` on the OpenFOAM case directory.

The case (``fowt foam`` with its fowt side: the NREL 5-MW, rigid, bottom-fixed, 12.1 rpm, 0 deg, uniform 11.4
m/s): 24 m background cells, one refinement level (12 m) around the rotor and along the wake to 8 D
(``wake_length``), dt = 0.5 s, 150 s. The reference box (784 m) ends 4.7 D behind the rotor, short of the x/D =
1..8 stations, so the box is 11 D long (``domain_length`` 1386 m: the rotor a quarter of the length, 2.75 D, from
the inlet, 8.25 D before the outlet). fieldAverage starts at 120 s (``average_start``), after the wake front
(~10 m/s) has crossed the box; the means cover the last 30 s (six rotor revolutions).

What this wake does: the inflow is laminar, and the rotor is spread with the line kernel (eps = 24 m across the
blades, 6 m along them, sent through exchange protocol v2; issue 17). The NREL 5-MW blades carry no lift inside
r ~ 11 m (root cylinders: BEM axial induction 0.03-0.05 there, 0.24-0.31 outboard), so the near wake is an
annulus around a hub jet: the hub-height profile's maximum (``peak_deficit``) is off the axis and the axis
deficit is small at 1 D and grows downstream as the annulus spreads onto it. Measured (2026-12-22, this test,
x/D = 1..8):

    axis deficit  0.012 0.053 0.087 0.120 0.153 0.180 0.198 0.215
    peak deficit  0.547 0.520 0.506 0.502 0.481 0.468 0.440 0.383   (at |y| = 0.86 R at 1-2 D, 0.67 R at 3-7 D,
                                                                     0.48 R at 8 D)
    TI            1e-4  2e-4  4e-4  1.1e-3 3.2e-3 0.010 0.029 0.056

and the wake half-width sigma 47 m at 1 D to 37 m at 8 D. The annulus's peak falls slowly to 4 D and faster from
5 D, where the wake's shear layer goes unstable (the TI rising by two orders of magnitude); the mean deficit over
the rotor disc (read off the same field) is 0.40 at 1-3 D and 0.29 at 8 D. (Before issue 17 the isotropic 24 m
kernel, 0.38 R, smeared the inner blade loads over the hub and the axis carried the annulus's deficit, > 0.3 at
every station; ``tests/les/test_les_line_kernel.py`` measures that smear.) Asserted here: the wake behind the
rotor at every station, the hub jet at 1 D closed by the annulus downstream, the peak deficit recovering
downstream, the onset of wake turbulence downstream, and that the time-averaged field fowt reads back is
OpenFOAM's own: the fieldAverage mean at each probe's cell equals the mean of that probe's time series over the
averaging window. The recovery of the done-when list is also asserted on the built-in LES run
(``test_post_e2e_les.py``).

Skipped when OpenFOAM or the adapter is not installed (`.ci/setup.d/openfoam.sh` / `fowt foam build-adapter`).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from fowt.cli import main
from fowt.coupling.openfoam import openfoam_adapter

pytestmark = [pytest.mark.openfoam, pytest.mark.slow]

D = 126.0


INFO, WHY = openfoam_adapter()
if INFO is None:
    pytest.skip(f"OpenFOAM or the fowt adapter is not installed ({WHY})", allow_module_level=True)


def _spec():
    from fowt.cases.foam import FoamCaseSpec

    return FoamCaseSpec(cell_size=24.0, rotor_refinement=1, wake_length=8.0, domain_length=11.0 * D, dt=0.5,
                        n_steps=300, write_interval=300, average_start=120.0, timeout=120.0)


@pytest.fixture(scope="module")
def foam_case(tmp_path_factory):
    """One coupled run (serial, socket transport); the case directory holds the latest time with UMean and
    UPrime2Mean, the probes and fowt's run.h5."""
    from fowt.cases.foam import write_foam_case
    from fowt.coupling.openfoam import run_coupled, run_mesh

    case = write_foam_case(_spec(), tmp_path_factory.mktemp("foam_e2e") / "case")
    assert run_mesh(case) == "Mesh OK"
    summary = run_coupled(case, transport="socket", progress=False)
    assert summary["status"] == "ok", summary
    return case


def _png_has_content(path: Path) -> bool:
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))
    return img.shape[0] > 100 and img.shape[1] > 100 and float(np.std(img[..., :3])) > 0.01


def test_the_averages_cover_the_end_of_the_run_only(foam_case):
    text = (foam_case / "system" / "controlDict").read_text()
    assert re.search(r"timeStart\s+120(\.0*)?;", text)
    last = foam_case / "150"
    assert (last / "UMean").is_file() and (last / "UPrime2Mean").is_file()
    log = (foam_case / "log.pimpleFoam").read_text()
    # the averaged fields are initialised at the first step at or after timeStart, not at t = 0
    before, after = log.split("\nTime = 120\n", 1)
    assert "Reading/initialising field UMean" not in before and "Reading/initialising field UMean" in after


def test_report_on_the_openfoam_case(foam_case, tmp_path, capsys):
    out = tmp_path / "report"
    capsys.readouterr()
    assert main(["report", str(foam_case), "-o", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert {"Case", "Time histories", "Probes", "Wake", "Vortices (Q-criterion)"} <= set(res["sections"])
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    figures = [Path(f) for f in res["figures"]]
    assert {"wake_hub.png", "wake_vertical.png", "centreline.png", "probes_U.png", "q_criterion.png"} <= \
        {f.name for f in figures}
    refs_html = set(re.findall(r"<img src='([^']+)'", html))
    refs_md = set(re.findall(r"!\[[^]]*\]\(([^)]+)\)", md))
    assert refs_html == refs_md == {f.relative_to(out).as_posix() for f in figures}
    for f in figures:
        assert _png_has_content(f), f
    # the refined mesh is resampled at its finest cell (12 m), and the report says so
    m = re.search(r"\| resampled onto a uniform grid, spacing \(m\) \| ([0-9.]+) \|", md)
    assert m and float(m.group(1)) == pytest.approx(12.0, rel=0.02)


def test_wake_of_the_openfoam_case(foam_case, capsys):
    capsys.readouterr()
    assert main(["wake", str(foam_case), "--plane", "hub", "--json", "--x-over-d", "1:10"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["hub_m"] == pytest.approx([-5.0, 0.0, 90.0], abs=1e-5)   # the rotor apex: overhang upwind
    assert res["u_in"].startswith("u_in = 11.4 m/s")
    rows = {r["x_over_D"]: r for r in res["centreline"]}
    assert sorted(rows) == [float(k) for k in range(1, 11)]
    for k in (9.0, 10.0):                                  # the box ends 8.25 D behind the rotor
        assert rows[k]["deficit"] is None and "outside the flow field" in rows[k]["note"]
    inside = [rows[float(k)] for k in range(1, 9)]
    deficit = np.array([r["deficit"] for r in inside])
    ti = np.array([r["ti"] for r in inside])
    peak = np.array([w["peak_deficit"] for w in res["wake"][:8]])
    print("axis", deficit.round(3), "peak", peak.round(3), "ti", ti.round(4))
    assert np.all(peak > 0.3), peak                        # the rotor's wake at every station
    assert deficit[0] < 0.3 * peak[0] and np.all(deficit > 0.005), deficit   # the hub jet at 1 D ...
    assert np.all(np.diff(deficit) > 0)                    # ... closed by the annular wake downstream
    assert np.argmax(peak) <= 1 and peak[-1] < 0.8 * peak.max(), peak   # the annulus's deficit recovers
    assert np.all(np.isfinite(ti)) and np.all(ti > 0)
    assert ti[-1] > 30 * ti[0] and ti[-1] > 0.01           # the wake turns turbulent downstream
    assert all(w["sigma_m"] is not None and 0.2 * D < w["sigma_m"] < 0.5 * D for w in res["wake"][:8])


def test_the_mean_field_read_back_is_openfoams_fieldaverage(foam_case):
    """UMean at the cell of each probe equals the mean of the probe's U history over the averaging window
    (t >= 120 s, equal steps): the reader, the resampling at the finest cell and the time window are exact."""
    from fowt.post.fields import read_field, read_probes

    fld = read_field(foam_case)
    probe = read_probes(foam_case, "U")
    window = probe.time >= 120.0 - 1e-9
    assert window.sum() == 61
    mean = probe.values[window].mean(axis=0)
    h = fld.meta["resampled_spacing_m"]
    assert h == pytest.approx(12.0, rel=0.01)
    for loc, u in zip(probe.locations, mean):
        # the node(s) of the cell holding the probe (two when the probe sits on a cell face, as at y = 0)
        near = [np.nonzero(np.abs(ax - c) <= 0.5 * np.diff(ax).max() + 1e-6)[0] for ax, c in zip(fld.axes, loc)]
        cand = fld.arrays["UMean"][np.ix_(*near)].reshape(-1, 3)
        err = np.min(np.linalg.norm(cand - u, axis=1))
        assert err <= 1e-9 * np.linalg.norm(u), (loc, u, cand)
