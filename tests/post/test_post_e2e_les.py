"""Issue 9 end to end on the built-in LES: ``fowt run`` of an NREL 5-MW rotor, then ``fowt report`` and
``fowt wake`` on the run directory (and ``fowt report --vs`` against a second run).

The runs: OC3 case 1 (controllers on, rated wind 11.4 m/s, shear 0.14) and case 2 (controllers off: 12.1 rpm,
0 deg pitch) on a bottom-fixed NREL 5-MW with rigid blades (the wake is the subject here, not the platform),
dx = R/4 (eps = 2 dx), 20 actuator points per blade, no tower or nacelle points, 180 s with the time averages
over the last 50 s (10 rotor revolutions). The box is 11 D long (the rotor 2 D from the inlet,
the outlet relaxation layer from 8.5 D): the default LES box since issue 17, set here explicitly with the LES
setting ``domain_length_d`` in ``les.yaml``. The wake front needs ~110 s to cross the box at the wake's convection
speed, so averaging starts at 130 s.

What the physics says about this wake: the inflow is laminar (the built-in LES has no inflow turbulence), and the
rotor is spread with the line kernel of the coupled LES (eps = 2 dx across the blades, dx / 2 along them, since
issue 17). The NREL 5-MW blades carry no lift inside r ~ 11 m (root cylinders: BEM axial induction 0.03-0.05
there, 0.24-0.31 outboard), so the near wake is an annulus around a hub jet: on the hub-height plane the deficit
peaks at |y| ~ 0.6-0.8 R and is small on the axis. The wake's own deficit (the profile's maximum,
``peak_deficit`` of ``fowt wake --json``) first grows while the near-wake pressure recovers, peaks at 4-5 D and
then recovers as the wake's shear layer goes unstable (the streamwise TI growing downstream), while the axis
deficit grows all the way to 8 D as the annulus closes onto it. Measured while writing this test (R/4, issue
17): peak deficit 0.33 at 1 D, 0.36 at 4-5 D, 0.32 at 8 D; axis deficit 0.04 at 1 D to 0.11 at 8 D; TI from
1e-4 at 1 D to 0.016 at 8 D. (With the isotropic kernel of eps = 2 dx = R/2, before issue 17, the inner blade
loads were smeared over the hub and the axis carried the annulus's deficit, 0.30 at 1 D; that smear, not the
rotor, was what the axis showed: ``tests/les/test_les_line_kernel.py`` measures it.)
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from fowt.cli import main

pytestmark = pytest.mark.slow

D = 126.0
BOX_LENGTH_D = 11.0          # inlet 2 D upstream of the rotor, outlet 9 D downstream
DURATION = 180.0
AVERAGE_START = 130.0


def _write_case(path: Path, case_number: int) -> Path:
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.les import default_les_case

    base = default_les_case(duration=DURATION)
    ref = oc3_case(case_number)
    case = dataclasses.replace(
        base, name=f"oc3_case{case_number}_les_fixed", dt=0.05,
        platform=dataclasses.replace(base.platform, name="fixed"), control=ref.control,
        structure=dataclasses.replace(base.structure, elastic_blades=False),
        aero=dataclasses.replace(base.aero, n_points=20, nacelle=False, tower=False),
        output=dataclasses.replace(base.output, checkpoint_every=0.0))
    case.write(path)
    (path / "les.yaml").write_text(f"cells_per_radius: 4\naverage_start: {AVERAGE_START}\n"
                                   f"domain_length_d: {BOX_LENGTH_D}\n")
    return path


@pytest.fixture(scope="module")
def les_runs(tmp_path_factory):
    """Two ``fowt run`` directories: controllers on (case 1) and off (case 2)."""
    root = tmp_path_factory.mktemp("les_e2e")
    runs = {}
    for label, number in (("on", 1), ("off", 2)):
        case = _write_case(root / f"controllers_{label}", number)
        assert main(["run", str(case), "--no-progress"]) == 0
        runs[label] = case
    return runs


def _png_has_content(path: Path) -> bool:
    """A real picture: more than a thumbnail and not one flat colour (pixel standard deviation)."""
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))
    return img.shape[0] > 100 and img.shape[1] > 100 and float(np.std(img[..., :3])) > 0.01


def _wake_json(run: Path, capsys, *extra) -> dict:
    capsys.readouterr()
    assert main(["wake", str(run), "--plane", "hub", "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_run_wrote_the_averaged_field_of_the_long_box(les_runs):
    from fowt.post.fields import read_field

    fld = read_field(les_runs["on"] / "flow.vtr")
    assert fld.has("UMean") and fld.has("UPrime2Mean")
    hub_x = fld.meta["hub_position_m"][0]
    # the box the test asked for (domain_length_d) and its outlet relaxation layer, named for fowt wake
    assert (fld.x[-1] - hub_x) / D == pytest.approx(BOX_LENGTH_D - 2.0, abs=0.1)
    assert (float(np.ravel(fld.meta["sponge_start_m"])[0]) - hub_x) / D == pytest.approx(BOX_LENGTH_D - 2.0 - 0.5, abs=0.1)


def test_report_renders_and_every_figure_is_a_picture(les_runs, tmp_path, capsys):
    out = tmp_path / "report"
    capsys.readouterr()
    assert main(["report", str(les_runs["on"]), "-o", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    assert {"Case", "Time histories", "Statistics", "Wake", "Vortices (Q-criterion)"} <= set(res["sections"])
    figures = [Path(f) for f in res["figures"]]
    assert {"wake_hub.png", "wake_vertical.png", "centreline.png", "profiles_hub.png", "q_criterion.png"} <= \
        {f.name for f in figures}
    html_refs = set(re.findall(r"<img src='([^']+)'", html))
    md_refs = set(re.findall(r"!\[[^]]*\]\(([^)]+)\)", md))
    for f in figures:
        rel = f.relative_to(out).as_posix()
        assert rel in html_refs and rel in md_refs, rel
        assert _png_has_content(f), f
    assert html_refs == md_refs == {f.relative_to(out).as_posix() for f in figures}
    assert "eps/dx" in md and "streamwise TI = sqrt(u'u')/u_in" in md
    assert "u_in(z) = 11.4 m/s (z / 90 m)^0.14" in md      # the sheared inflow, not a uniform 11.4 m/s
    assert (out / "q_isosurface.vtp").is_file()


def test_wake_deficit_peaks_in_the_near_wake_and_recovers_downstream(les_runs, capsys):
    res = _wake_json(les_runs["on"], capsys)
    rows = res["centreline"]
    assert [r["x_over_D"] for r in rows] == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    assert res["diameter_m"] == pytest.approx(D)
    assert all("note" not in r for r in rows)              # every station inside the 11 D box
    axis = np.array([r["deficit"] for r in rows])
    ti = np.array([r["ti"] for r in rows])
    assert [w["x_over_D"] for w in res["wake"]] == [r["x_over_D"] for r in rows]
    peak = np.array([w["peak_deficit"] for w in res["wake"]])
    assert np.all(peak > 0.25), peak                       # the rotor's wake at every station
    k = int(np.argmax(peak))
    assert rows[k]["x_over_D"] <= 5.0                       # the near-wake maximum ...
    assert np.all(np.diff(peak[k:]) < 0)                   # ... then recovery, station after station ...
    assert peak[-1] < 0.97 * peak[k]                       # ... by more than noise within the box
    # the hub jet of the unloaded blade roots, closed downstream by the annular wake
    assert axis[0] < 0.3 * peak[0] and np.all(axis > 0.02), axis
    assert np.all(np.diff(axis) > 0)
    assert np.all(np.isfinite(ti)) and np.all(ti > 0)
    assert ti[-1] > 5 * ti[0]                              # the wake's shear layer goes unstable downstream
    assert len(res["wake"]) == 8
    assert all(w["sigma_m"] is not None and 0.2 * D < w["sigma_m"] < 1.0 * D for w in res["wake"])


def test_wake_stations_beyond_the_box_are_null_with_a_reason(les_runs, capsys):
    res = _wake_json(les_runs["on"], capsys, "--x-over-d", "1:12")
    rows = {r["x_over_D"]: r for r in res["centreline"]}
    assert sorted(rows) == [float(k) for k in range(1, 13)]
    for k in (10.0, 11.0, 12.0):                               # the box ends 9 D behind the rotor
        assert rows[k]["deficit"] is None and rows[k]["ti"] is None
        assert "outside the flow field" in rows[k]["note"]
    assert all(rows[k]["deficit"] > 0 for k in range(1, 9))


def test_vs_renders_the_ratio_maps_with_the_r1_contour(les_runs, tmp_path, capsys):
    from fowt.post.fields import read_field
    from fowt.post.report import _meta_for_frame, discover
    from fowt.post.timeseries import read_run
    from fowt.post.wake import ratio_map, rotor_frame, wake_plane

    out = tmp_path / "report_vs"
    capsys.readouterr()
    assert main(["report", str(les_runs["on"]), "--vs", str(les_runs["off"]), "-o", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    names = {Path(f).name for f in res["figures"]}
    md = (out / "report.md").read_text()
    for q in ("u", "ti"):
        for plane in ("hub", "vertical"):
            f = out / "figures" / f"ratio_{q}_{plane}.png"
            assert f.name in names and _png_has_content(f)
            assert f"figures/{f.name}" in md
    # the ratio maps span R = 1 (so the contour is drawn) and say what the controllers do: with the controllers
    # on, the blades pitch ~3 deg to feather at rated wind, the thrust drops and the wake is faster than with
    # the controllers off (0 deg)
    planes = []
    for run in (les_runs["on"], les_runs["off"]):
        fld = read_field(run / "flow.vtr")
        meta = _meta_for_frame(discover(run), [read_run(run / "run.h5")], fld)
        planes.append(wake_plane(fld, rotor_frame(meta), "hub", meta=meta))
    rm = ratio_map(planes[0], planes[1], "u")
    assert np.nanmin(rm.ratio) < 1.0 < np.nanmax(rm.ratio)
    # in the wake annulus (r = 0.7 R: the axis is the hub jet of both runs; measured 1.13 at 3 D)
    j = int(np.argmin(np.abs(rm.s2 - (planes[0].hub_cross + 0.7 * D / 2))))
    i = int(np.argmin(np.abs(rm.s1 - (planes[0].frame.hub[0] + 3 * D))))
    assert rm.ratio[i, j] > 1.02
    on, off = read_run(les_runs["on"] / "run.h5"), read_run(les_runs["off"] / "run.h5")
    late = on.time > AVERAGE_START
    assert np.mean(on.channels["rotor_thrust_N"][late]) < np.mean(off.channels["rotor_thrust_N"][late])
