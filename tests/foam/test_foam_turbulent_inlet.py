"""`fowt foam` of a turbulent case writes the box as timeVaryingMappedFixedValue boundary data (foamlib), and
Debian's OpenFOAM v1912 reads it: after a short pimpleFoam run the inlet faces carry the box's wind at the inlet
plane (Taylor: tau = t - x_inlet / U), the same wind the engineering model samples."""

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("openfast_io.turbsim_file")

from fowt.cases.foam import FoamCaseSpec, spec_from_case, write_foam_case  # noqa: E402
from fowt.cases.oc3 import oc3_case  # noqa: E402
from fowt.wind.box import read_bts  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "coupling"))
from test_coupling_turbulent import _write_bts  # noqa: E402


def _case(tmp_path):
    cdir = tmp_path / "case"
    cdir.mkdir()
    _write_bts(cdir / "box.bts", 11.4)
    c = oc3_case(1, duration=2.0)
    w = dataclasses.replace(c.wind, kind="turbulent", turbulence_file="box.bts")
    c = c.replace(wind=w, file=str(cdir / "case.yaml"))
    spec = spec_from_case(c, FoamCaseSpec(actuator=False, domain_box=((-100.0, -100.0, 0.0), (100.0, 100.0, 200.0)),
                                          cell_size=20.0, rotor_refinement=0))
    return c, spec.with_(dt=0.5, n_steps=4, write_interval=2)


def test_turbulent_case_writes_the_box_as_inlet_boundary_data(tmp_path):
    c, spec = _case(tmp_path)
    root = write_foam_case(spec, tmp_path / "foam", case=c)
    base = root / "constant" / "boundaryData" / "inlet"
    from foamlib import FoamFile

    pts = np.asarray(FoamFile(base / "points")[None])
    box = read_bts(tmp_path / "case" / "box.bts")
    assert np.all(pts[:, 0] == -100.0)
    times = sorted(float(p.name) for p in base.iterdir() if p.is_dir())
    assert times[0] == 0.0 and times[-1] >= 2.0 and np.allclose(np.diff(times), box.dt)
    u = np.asarray(FoamFile(base / "1.3" / "U")[None])
    inside = (np.abs(pts[:, 1]) <= 80.0) & (pts[:, 2] <= 170.0)
    np.testing.assert_allclose(u[inside], box.velocity(pts[inside], 1.3), atol=1e-9)
    # outside the box's grid: the power-law mean wind, no turbulence
    z = pts[~inside, 2]
    np.testing.assert_allclose(u[~inside, 0], 11.4 * (z / 90.0) ** 0.14, rtol=1e-12)
    text = (root / "0.orig" / "U").read_text()
    assert "timeVaryingMappedFixedValue" in text


@pytest.mark.openfoam
def test_openfoam_inlet_faces_carry_the_box_wind(tmp_path):
    if shutil.which("pimpleFoam") is None:
        pytest.skip("OpenFOAM (pimpleFoam) is not installed")
    from foamlib import FoamFieldFile

    from fowt.coupling.openfoam import openfoam_env, run_mesh

    c, spec = _case(tmp_path)
    root = write_foam_case(spec, tmp_path / "foam", case=c)
    assert run_mesh(root) == "Mesh OK"
    r = subprocess.run(["pimpleFoam"], cwd=root, env=openfoam_env(), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:]
    u = np.asarray(FoamFieldFile(root / "1" / "U").boundary_field["inlet"]["value"])
    # inlet face centres of the 10 x 10 blockMesh faces (20 m cells); every centre is a boundaryData point
    yc, zc = np.meshgrid(-90.0 + 20.0 * np.arange(10), 10.0 + 20.0 * np.arange(10), indexing="ij")
    centres = np.column_stack([np.full(yc.size, -100.0), yc.ravel(order="F"), zc.ravel(order="F")])
    box = read_bts(tmp_path / "case" / "box.bts")
    inside = (np.abs(centres[:, 1]) <= 80.0) & (centres[:, 2] <= 170.0)
    # to 1e-3 m/s: pointToPointPlanarInterpolation perturbs the points by 1e-5 of the bounding box (~3 mm) to
    # triangulate the regular grid
    np.testing.assert_allclose(u[inside], box.velocity(centres[inside], 1.0), atol=1e-3)
    assert np.ptp(u[inside, 1]) > 1.0          # and the turbulence is there (v varies by metres per second)
