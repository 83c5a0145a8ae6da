"""The OC3 sweep: case directories, parallel runs, summary table and figures; the Slurm job-array script."""

import csv

import pytest

pytest.importorskip("fowt.alm.line")

from fowt.cases.case import load_case  # noqa: E402
from fowt.coupling.sweep import run_sweep, write_slurm_script  # noqa: E402


@pytest.mark.slow
def test_sweep_writes_summary_and_figures(tmp_path):
    s = run_sweep(tmp_path, [1, 2], duration=0.2, jobs=2, progress=False, window=(0.0, 0.2))
    assert s["errors"] == {} and s["cases"] == [1, 2]
    rows = list(csv.DictReader(open(tmp_path / "summary.csv")))
    chans = {r["channel"] for r in rows}
    assert {"cp", "ct", "gen_power_W", "rotor_power_W", "platform_surge_m"} <= chans
    assert {r["controllers"] for r in rows} == {"on", "off"}
    md = (tmp_path / "summary.md").read_text()
    assert "| 1 | 11.4 | 5 | on |" in md and "1/2" in md
    assert set(s["ratios"]["1/2"]) >= {"cp", "ct", "platform_surge_m"}
    for name in ("inflow_speed_pitch.png", "torque_power.png", "ratios_vs_wind.png", "ratios_vs_sea_state.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_slurm_script(tmp_path):
    path = write_slurm_script(tmp_path / "sw", [3, 4], time_limit="01:00:00")
    text = path.read_text()
    assert "#SBATCH --array=3,4" in text and 'c="case${SLURM_ARRAY_TASK_ID}"' in text
    assert 'fowt run "$c" --restart' in text and 'fowt run "$c" --no-progress' in text
    assert load_case(tmp_path / "sw" / "case4").control.enabled is False
