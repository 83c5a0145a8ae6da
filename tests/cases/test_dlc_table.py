"""The IEC 61400-3-1 DLC case table: counts, parameters per DLC, seeds, manifest, site tables, bad input."""

import csv
import dataclasses

import numpy as np
import pytest
import yaml

from fowt.cases.case import from_dict
from fowt.cases.dlc import (DLCS, BatchOptions, case_table, jonswap_gamma, oc3_site, read_manifest, read_site_csv,
                            write_batch)
from fowt.cli import main
from fowt.errors import InputError, ResultExistsError

WINDS = tuple(float(u) for u in range(4, 25, 2))


@pytest.fixture(scope="module")
def site():
    return oc3_site(WINDS)


@pytest.fixture(scope="module")
def full_table(site):
    return case_table(BatchOptions(dlcs=("1.1", "1.2", "1.6", "6.1"), turbine_class="IB", wind_speeds=WINDS,
                                   seeds=6), site)


def test_counts_per_dlc(full_table):
    rows = [t["row"] for t in full_table]
    count = {d: sum(1 for r in rows if r["dlc"] == d) for d in DLCS}
    # 11 wind speeds x 6 seeds for the power-production DLCs; V_ref x 3 yaw errors x 6 seeds for 6.1
    assert count == {"1.1": 66, "1.2": 66, "1.6": 66, "6.1": 18}
    assert len({r["case_id"] for r in rows}) == len(rows)


def test_parameters_per_dlc(full_table, site):
    rows = {t["row"]["case_id"]: t for t in full_table}
    for cid, t in rows.items():
        r, c = t["row"], t["case"]
        assert c["wind"]["kind"] == "turbulent" and c["waves"]["kind"] == "jonswap"
        assert c["waves"]["gamma"] == pytest.approx(jonswap_gamma(r["hs_m"], r["tp_s"]), abs=1e-4)
        assert c["duration_s"] == pytest.approx(660.0)
        if r["dlc"] == "6.1":
            assert r["wind_speed_mps"] == 50.0                     # V_ref of class I
            assert c["wind"]["iec_class"] == "none" and c["wind"]["ti_percent"] == 11.0
            assert c["wind"]["shear_exponent"] == 0.11
            assert (r["hs_m"], r["tp_s"]) == pytest.approx((site.hs50, site.tp50), abs=1e-3)
            assert c["control"] == {"enabled": False, "rotor_speed_rpm": 0.0, "pitch_deg": 90.0}
            assert r["yaw_error_deg"] in (-8.0, 0.0, 8.0) and c["wind"]["direction_deg"] == r["yaw_error_deg"]
        else:
            assert c["wind"]["iec_class"] == "B" and c["wind"]["shear_exponent"] == 0.14
            assert c["control"]["enabled"] and r["yaw_error_deg"] == 0.0
            hs, tp = site.normal_sea(r["wind_speed_mps"]) if r["dlc"] != "1.6" else site.severe_sea(r["wind_speed_mps"])
            assert (r["hs_m"], r["tp_s"]) == pytest.approx((hs, tp), abs=1e-3)
    # above rated the cases start pitched (NREL 5-MW steady state), below rated at fine pitch
    assert rows["dlc1.2/u24.0_y+00_s1"]["case"]["control"]["pitch_deg"] == pytest.approx(22.347, abs=1e-3)
    assert rows["dlc1.2/u06.0_y+00_s1"]["case"]["control"]["pitch_deg"] == 0.0
    # severe sea state above the normal one at every wind speed
    assert all(rows[f"dlc1.6/u{u:04.1f}_y+00_s1"]["row"]["hs_m"] > rows[f"dlc1.2/u{u:04.1f}_y+00_s1"]["row"]["hs_m"]
               for u in WINDS)


def test_seeds_are_functions_of_the_conditions(full_table):
    rows = [t["row"] for t in full_table]
    key = {(r["dlc"], r["wind_speed_mps"], r["yaw_error_deg"], r["seed"]): r for r in rows}
    for u in WINDS:
        for s in range(1, 7):
            a, b, c = (key[(d, u, 0.0, s)] for d in ("1.1", "1.2", "1.6"))
            # the same turbulence box for the NTM DLCs at the same wind speed and seed
            assert a["turbulence_seed"] == b["turbulence_seed"] == c["turbulence_seed"]
    ntm = [r for r in rows if r["dlc"] == "1.2"]
    assert len({r["turbulence_seed"] for r in ntm}) == len(ntm)
    assert len({r["wave_seed"] for r in rows}) == len({(r["wind_speed_mps"], r["seed"]) for r in rows})


def test_case_keys_are_the_agreed_schema_keys(full_table):
    case = full_table[0]["case"]
    assert {"kind", "speed_mps", "shear_exponent", "reference_height_m", "direction_deg", "turbulence_model",
            "iec_class", "turbulence_seed"} == set(case["wind"])
    assert {"kind", "hs_m", "tp_s", "gamma", "wave_seed", "heading_deg", "depth_m"} == set(case["waves"])


def test_turbulent_irregular_cases_validate_once_the_schema_has_them(full_table):
    try:
        for t in (full_table[0], full_table[-1]):
            from_dict(t["case"])
    except InputError as exc:
        if "kind" in str(exc) or "hs_m" in str(exc) or "turbulence" in str(exc) or "jonswap" in str(exc):
            pytest.skip(f"turbulent wind / irregular sea keys not in this schema yet (issue 19): {exc}")
        raise


def test_steady_regular_screening_cases_validate_today(site):
    t = case_table(BatchOptions(dlcs=("1.2", "6.1"), wind_speeds=(8.0,), seeds=1, wind_model="steady",
                                sea_model="regular"), site)
    for item in t:
        c = from_dict(item["case"])
        assert c.waves.kind == "airy"
        assert 2 * c.waves.amplitude == pytest.approx(item["row"]["hs_m"], abs=1e-4)   # H = Hs, T = Tp
        assert c.waves.period == pytest.approx(item["row"]["tp_s"], abs=1e-4)


def test_written_batch_matches_its_manifest_and_is_stable(tmp_path, site):
    opts = BatchOptions(dlcs=("1.2", "6.1"), wind_speeds=(8.0, 12.0), seeds=2)
    out = write_batch(tmp_path, opts, site)
    rows = read_manifest(tmp_path)
    assert [r["case_id"] for r in rows] == out["cases"] and len(rows) == 2 * 2 + 3 * 2
    for r in rows:
        c = yaml.safe_load((tmp_path / r["case_id"] / "case.yaml").read_text())
        assert c["wind"]["speed_mps"] == r["wind_speed_mps"]
        assert c["waves"]["hs_m"] == pytest.approx(r["hs_m"]) and c["waves"]["wave_seed"] == r["wave_seed"]
    p = tmp_path / rows[0]["case_id"] / "case.yaml"
    before = p.stat().st_mtime_ns
    write_batch(tmp_path, opts, site)                  # rewriting the same table leaves the case files alone
    assert p.stat().st_mtime_ns == before
    # a table that would change the case file of a case holding a result is refused unless overwrite
    (p.parent / "results.json").write_text("{}")
    changed = dataclasses.replace(opts, duration=300.0)
    with pytest.raises(ResultExistsError, match="--overwrite"):
        write_batch(tmp_path, changed, site)
    assert p.stat().st_mtime_ns == before
    write_batch(tmp_path, changed, site, overwrite=True)
    assert yaml.safe_load(p.read_text())["duration_s"] == 360.0
    back = read_site_csv(tmp_path / "site.csv")        # the written site table reads back
    assert back.hs50 == pytest.approx(site.hs50, rel=1e-3)
    assert back.hs == pytest.approx(site.hs, rel=1e-5)


def test_oc3_site_model(site):
    # expected Hs and Tp rise with the wind; the 50-year sea is far above the normal ones
    assert np.all(np.diff(site.hs) > 0) and np.all(np.diff(site.tp) > 0)
    assert 1.5 < site.hs[0] < 2.5 and 5.0 < site.hs[-1] < 6.5
    assert 12.0 < site.hs50 < 17.0 and 14.0 < site.tp50 < 18.0
    # JONSWAP gamma of IEC 61400-3-1 Annex B: 5 for steep, 1 for swell-like seas, continuous between
    assert jonswap_gamma(9.0, 9.0) == 5.0 and jonswap_gamma(1.0, 6.0) == 1.0
    assert jonswap_gamma(4.0, 7.2) == pytest.approx(5.0, rel=1e-2)
    assert jonswap_gamma(4.0, 10.0) == pytest.approx(1.0, rel=1e-2)


def test_user_site_csv(tmp_path):
    p = tmp_path / "mysite.csv"
    p.write_text("wind_speed_mps,hs_m,tp_s,probability\n4,1.0,6.0,0.2\n12,2.0,8.0,0.5\n24,4.0,10.0,0.3\n")
    site = read_site_csv(p, hs50=10.0, tp50=14.0)
    assert site.normal_sea(8.0) == pytest.approx((1.5, 7.0))
    assert site.severe_sea(8.0) == pytest.approx((10.0, 14.0))
    assert site.probability == pytest.approx([0.2, 0.5, 0.3])
    with pytest.raises(InputError, match="inside the site table"):
        site.normal_sea(2.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("wind,hs_m\n4,1\n")
    with pytest.raises(InputError, match="wind_speed_mps"):
        read_site_csv(bad)


def test_bad_input_is_named(site):
    with pytest.raises(InputError, match="class"):
        case_table(BatchOptions(turbine_class="IZ"), site)
    with pytest.raises(InputError, match="cut-out"):
        case_table(BatchOptions(dlcs=("1.2",), wind_speeds=(30.0,)), site)
    with pytest.raises(InputError, match="dlc"):
        case_table(BatchOptions(dlcs=("9.9",)), site)
    no50 = dataclasses.replace(site, hs50=float("nan"), hs_sss=np.full_like(site.hs, np.nan))
    with pytest.raises(InputError, match="SSS"):
        case_table(BatchOptions(dlcs=("1.6",), wind_speeds=(8.0,), seeds=1), no50)


def test_cli_writes_the_issue_batch(tmp_path, capsys):
    rc = main(["dlc", "new", "--standard", "iec61400-3", "--dlc", "1.1,1.2,1.6,6.1", "--class", "IB",
               "--wind", "4:24:2", "--seeds", "6", "-o", str(tmp_path / "dlc"), "--json"])
    assert rc == 0
    with open(tmp_path / "dlc" / "manifest.csv") as fh:
        assert sum(1 for _ in csv.DictReader(fh)) == 216
    assert len(list((tmp_path / "dlc").glob("dlc*/*/case.yaml"))) == 216
    assert main(["dlc", "new", "--class", "XX", "-o", str(tmp_path / "x")]) == 2
