"""A run records what was run (issue 15, "Defaults and records"): the duration and window in run.h5 and the
report, the case in the run directory, the blade-root loads from t = 0, every element of 2-D channels in
``fowt stats``. Short engineering-model runs of OC3 case 1 (2 s of simulated time)."""

from __future__ import annotations

import re

import h5py
import numpy as np
import pytest
import yaml

from fowt.cases.case import load_case
from fowt.cli import main
from fowt.coupling.output import read_run

pytest.importorskip("fowt.alm.line")

DURATION = 2.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """OC3 case 1 (a 300 s case file) run for --duration 2 into its own directory."""
    d = tmp_path_factory.mktemp("records") / "case1"
    assert main(["new", "oc3", "--case", "1", "-o", str(d)]) == 0
    assert load_case(d).duration == 300.0
    assert main(["run", str(d), "--duration", f"{DURATION:g}", "--no-progress"]) == 0
    return d


def test_run_file_records_the_duration_run(run_dir):
    """`--duration 2` on a 300 s case: run.h5 says 2 s, in its own attribute and in the case it stores."""
    with h5py.File(run_dir / "run.h5", "r") as h5:
        assert float(h5.attrs["duration_s"]) == DURATION
        stored = yaml.safe_load(h5.attrs["case"])
        n = h5["time_s"].shape[0]
    assert stored["duration_s"] == DURATION
    r = read_run(run_dir)
    assert n == round(DURATION / 0.01) and r.time[-1] == pytest.approx(DURATION - 0.01)


def test_report_records_duration_and_window_and_ignores_an_exported_csv(run_dir, tmp_path, capsys):
    """`fowt export --csv` writes run.csv beside run.h5; `fowt report` on the directory then reports the run
    (not a sweep of a 6000-column 'summary'), says 2 s were simulated (the case file says 300) and states the
    statistics window."""
    assert main(["export", str(run_dir), "--csv"]) == 0
    assert (run_dir / "run.csv").read_text().startswith("time_s,")
    from fowt.post.report import discover

    src = discover(run_dir)
    assert src.summary is None and not src.is_sweep and [p.name for p in src.runs] == ["run.h5"]
    out = tmp_path / "rep"
    assert main(["report", str(run_dir), "-o", str(out), "--t-start", "0.5"]) == 0
    md = (out / "report.md").read_text()
    assert re.search(r"\| simulated \(s\) \| 2 \(t = 0 \.\. 1\.99\) \|", md), md[:2000]
    assert re.search(r"\| statistics and spectra window \(s\) \| 0\.5 \.\. 1\.99 \|", md)
    assert re.search(r"^\| duration_s \| 2 \|$", md, re.M) and "| duration_s | 300 |" not in md
    assert "Sweep" not in md and "run.csv" not in md
    assert (out / "index.html").stat().st_size < 2_000_000
    # the time-series CSV named on its own is refused with the reason, not read as a summary
    capsys.readouterr()
    assert main(["report", str(run_dir / "run.csv"), "-o", str(tmp_path / "rep2")]) == 2
    err = capsys.readouterr().err
    assert "time series" in err and "Traceback" not in err
    assert not (tmp_path / "rep2" / "index.html").exists()


def test_blade_root_moments_start_with_the_initial_loads(run_dir):
    """The t = 0 sample of the elastic blades' root moments is the root equilibrium of the initial (static)
    state, not 0: it differs from the next sample by no more than the steps after it differ from each other
    (no spike), for every blade, out of plane and in plane."""
    r = read_run(run_dir)
    for name in ("root_oop_moment_Nm", "root_ip_moment_Nm"):
        x = r[name]
        assert np.all(np.abs(x[0]) > 0.05 * np.abs(x[1:50]).mean(axis=0)), (name, x[:2])
        jump = np.abs(x[1] - x[0])
        later = np.abs(np.diff(x[1:51], axis=0)).max(axis=0)
        assert np.all(jump <= later), (name, jump, later)
    # the out-of-plane moment at rated is ~10 MN m (NREL 5-MW RootMyc at 11.4 m/s); the start sits in it
    assert np.all((r["root_oop_moment_Nm"][0] > 5e6) & (r["root_oop_moment_Nm"][0] < 15e6))


def test_stats_prints_every_blade_and_line(run_dir, capsys):
    """`fowt stats` prints one line per element of a 2-D channel (three mooring lines, three blades), each
    with that element's statistics."""
    capsys.readouterr()
    assert main(["stats", str(run_dir), "--channels", "mooring_tension_N,root_oop_moment_Nm"]) == 0
    out = capsys.readouterr().out
    r = read_run(run_dir)
    for name in ("mooring_tension_N", "root_oop_moment_Nm"):
        x = r[name]
        assert x.shape[1] == 3
        for i in range(3):
            line = next(ln for ln in out.splitlines() if ln.startswith(f"{name}[{i}] "))
            mean = float(line.split()[1])
            assert mean == pytest.approx(x[:, i].mean(), rel=1e-4), line
    assert len(re.findall(r"^\S+\[\d\] ", out, re.M)) == 6


def test_run_without_a_case_writes_it_into_the_output(tmp_path, monkeypatch):
    """`fowt run -o X` without a case runs the default case in X and leaves X/case.yaml (the case as run,
    with --model and --duration), nothing in ./fowt-default; `fowt run X --restart --duration` continues it."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "-o", "X", "--model", "engineering", "--duration", "0.5", "--no-progress"]) == 0
    assert not (tmp_path / "fowt-default").exists()
    case = load_case(tmp_path / "X")
    assert case.name == "oc3_case1_les" and case.model == "engineering" and case.duration == 0.5
    assert main(["run", "X", "--restart", "--duration", "1", "--no-progress"]) == 0
    r = read_run(tmp_path / "X")
    np.testing.assert_allclose(np.diff(r.time), case.dt, rtol=1e-9)
    assert r.time[-1] == pytest.approx(1.0 - case.dt) and float(r.attrs["duration_s"]) == 1.0
