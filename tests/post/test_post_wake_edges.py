"""The inflow reference from the run's wind, stations beyond the field or in an outlet relaxation layer, the TI
floor of the ratio maps, cell-value resampling of refined meshes and the wave mark of a run without waves."""

import numpy as np
import pytest
import pyvista as pv

from fowt.post.fields import RectField, dataset_to_rect
from fowt.post.wake import RotorFrame, centreline, inflow_profile, ratio_map, wake_plane

D = 126.0
HUB = (0.0, 0.0, 90.0)
FRAME = RotorFrame(D, HUB)


def _sheared_field(u0=11.4, alpha=0.14, zref=90.0, deficit=0.3, meta=None):
    """u = u0 (z/zref)^alpha (1 - deficit(x, y, z)), a Gaussian deficit downstream of the hub; no stresses."""
    x = np.arange(-2.0, 6.0 + 1e-9, 0.25) * D
    y = np.arange(-2.0, 2.0 + 1e-9, 0.125) * D
    z = np.linspace(6.0, 300.0, 50)
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    ud = np.where(X > 0, deficit, 0.0) * np.exp(-((Y - HUB[1]) ** 2 + (Z - HUB[2]) ** 2) / (2 * (0.35 * D) ** 2))
    u = u0 * (Z / zref) ** alpha * (1.0 - ud)
    arrays = {"UMean": np.stack([u, 0 * u, 0 * u], axis=-1)}
    return RectField(x, y, z, arrays, meta=dict(meta or {})), ud


def test_sheared_inflow_from_the_case_wind_is_not_a_deficit():
    meta = {"wind.speed_mps": 11.4, "wind.shear_exponent": 0.14, "wind.reference_height_m": 90.0}
    fld, ud = _sheared_field()
    ref, text = inflow_profile(fld, FRAME, meta=meta)
    assert text.startswith("u_in(z) = 11.4 m/s (z / 90 m)^0.14")
    wp = wake_plane(fld, FRAME, "vertical", meta=meta)
    j = int(np.argmin(np.abs(fld.y - HUB[1])))
    assert np.max(np.abs(wp.deficit - ud[:, j, :])) < 1e-12      # the deficit alone, at every height
    assert wp.meta["u_in"] == text
    # the same field against the speed alone (no shear in the metadata) shows the shear as a deficit
    wu = wake_plane(fld, FRAME, "vertical", meta={"wind.speed_mps": 11.4})
    k = int(np.argmin(np.abs(fld.z - 300.0)))
    assert wu.deficit[0, k] < -0.1 and wu.meta["u_in"].startswith("u_in = 11.4 m/s")


def test_stations_beyond_the_field_are_null_with_a_note_and_the_sponge_is_flagged():
    fld, _ = _sheared_field(alpha=0.0, meta={"u_inf_mps": 11.4, "sponge_start_m": 4.5 * D})
    wp = wake_plane(fld, FRAME, "hub")
    rows = {r["x_over_D"]: r for r in centreline(wp, range(1, 9), outside="null")}
    assert sorted(rows) == list(range(1, 9))
    for k in (1, 2, 3, 4):
        assert "note" not in rows[k] and rows[k]["deficit"] == pytest.approx(0.3, abs=1e-12)
    for k in (5, 6):                                   # inside the field, in the relaxation layer: kept, flagged
        assert rows[k]["deficit"] == pytest.approx(0.3, abs=1e-12) and "relaxation layer" in rows[k]["note"]
    for k in (7, 8):                                   # beyond x = 6 D: no value, the reason
        assert rows[k]["deficit"] is None and rows[k]["ti"] is None
        assert "outside the flow field" in rows[k]["note"] and "x/D = -2 .. 6" in rows[k]["note"]
    assert [r["x_over_D"] for r in centreline(wp, range(1, 9))] == [1, 2, 3, 4, 5, 6]   # default: skipped


def test_ti_ratio_is_left_out_where_neither_run_has_turbulence():
    fld, _ = _sheared_field(alpha=0.0, meta={"u_inf_mps": 11.4})
    X = np.meshgrid(fld.x, fld.y, fld.z, indexing="ij")[0]
    stress = np.zeros(fld.shape + (6,))
    for scale, name in ((1.0, "a"), (1.21, "b")):
        s = stress.copy()
        s[..., 0] = np.where(X > 2 * D, scale * (0.05 * 11.4) ** 2, (1e-4 * 11.4) ** 2)
        fld.arrays[f"UPrime2Mean_{name}"] = s
    planes = []
    for name in ("a", "b"):
        f = RectField(fld.x, fld.y, fld.z, {"UMean": fld.arrays["UMean"], "UPrime2Mean":
                                            fld.arrays[f"UPrime2Mean_{name}"]}, meta=fld.meta)
        planes.append(wake_plane(f, FRAME, "hub"))
    rm = ratio_map(planes[0], planes[1], "ti")
    far = rm.s1 > 2 * D
    assert np.allclose(rm.ratio[far], 1 / 1.1, rtol=1e-12)       # sqrt(1 / 1.21)
    assert np.all(np.isnan(rm.ratio[~far]))                       # TI 0.01 % in both runs: no ratio
    assert rm.ti_floor == pytest.approx(0.02 * 0.05 * 1.1) and rm.ti_floor_fraction == 0.02
    full = ratio_map(planes[0], planes[1], "ti", ti_floor=0.0)
    assert np.allclose(full.ratio[~far], 1.0, rtol=1e-12)


def test_refined_mesh_cell_data_resampled_as_cell_values_at_the_finest_cell_centres():
    """A 2 m box with its middle refined to 1 m cells (not a tensor product): each node of the uniform 1 m
    resampling takes exactly the value of the cell holding it, the finest cell size is the default spacing."""
    coarse = pv.ImageData(dimensions=(9, 5, 5), spacing=(2.0, 2.0, 2.0), origin=(0.0, 0.0, 0.0))
    fine = pv.ImageData(dimensions=(5, 9, 9), spacing=(1.0, 1.0, 1.0), origin=(6.0, 0.0, 0.0))
    cc = coarse.cast_to_unstructured_grid()
    keep = np.nonzero(~((cc.cell_centers().points[:, 0] > 6.0) & (cc.cell_centers().points[:, 0] < 10.0)))[0]
    mesh = cc.extract_cells(keep).merge(fine.cast_to_unstructured_grid())
    centres = mesh.cell_centers().points
    mesh.cell_data["U"] = np.stack([centres[:, 0] ** 2, centres[:, 1], centres[:, 2]], axis=1)
    fld = dataset_to_rect(mesh)
    assert fld.meta["resampled_spacing_m"] == pytest.approx(1.0)
    assert np.allclose(fld.x, np.arange(16) + 0.5) and np.allclose(fld.z, np.arange(8) + 0.5)
    X = np.meshgrid(fld.x, fld.y, fld.z, indexing="ij")[0]
    in_fine = (X > 6.0) & (X < 10.0)
    # in the refined part each node is a cell centre: its value is that cell's x_c^2, not an average
    assert np.allclose(fld.arrays["U"][..., 0][in_fine], X[in_fine] ** 2, rtol=0, atol=1e-9)
    # in the coarse part the value of the 2 m cell holding the node (its centre at 2 floor(x/2) + 1)
    xc = 2.0 * np.floor(X / 2.0) + 1.0
    assert np.allclose(fld.arrays["U"][..., 0][~in_fine], xc[~in_fine] ** 2, rtol=0, atol=1e-9)


def test_no_wave_mark_when_the_wave_elevation_is_constant(tmp_path):
    from fowt.post.timeseries import read_run, wave_frequency
    from post_synthetic import write_run

    path = write_run(tmp_path / "run.h5")
    run = read_run(path)
    assert wave_frequency(run) == pytest.approx(1 / 9.7)
    run.channels["wave_elevation_m"] = np.zeros_like(run.channels["wave_elevation_m"])
    assert wave_frequency(run) is None                 # a bottom-fixed turbine: no waves reach the run
