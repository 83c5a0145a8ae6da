"""Sweep figures a person can read and a sweep report that shows every case: small multiples (one panel per
run or per on/off pair, shared axes) in natural order (case1, case2, ..., case10), every run's settings in
the report, and progress on stderr while the report is written."""

from pathlib import Path

import pytest

from fowt.cases.case import load_case
from fowt.cli import main
from fowt.coupling.sweep import figure_columns
from fowt.post import plots
from fowt.post import timeseries as ts
from fowt.post.report import natural_key

CASES = (1, 2, 10)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    for n in CASES:
        assert main(["new", "oc3", "--case", str(n), "-o", str(root / f"case{n}"), "--duration", "2"]) == 0
        assert main(["run", str(root / f"case{n}"), "--no-progress"]) == 0
    assert main(["sweep", "oc3", "-o", str(root), "--summarise"]) == 0
    return root


def test_natural_order():
    names = ["case10/run.h5", "case2/run.h5", "case1/run.h5", "case9/run.h5"]
    assert sorted(names, key=natural_key) == ["case1/run.h5", "case2/run.h5", "case9/run.h5", "case10/run.h5"]


def test_sweep_figure_columns_are_the_on_off_pairs_in_study_order():
    assert figure_columns([10, 2, 1]) == [("11.4 m/s, sea state 5", [1, 2]), ("11.4 m/s, sea state 7", [10])]
    cols = figure_columns(range(1, 11))
    assert [c[1] for c in cols] == [[1, 2], [3, 4], [5, 6], [7, 8], [9, 10]]   # two lines per panel
    assert cols[2][0] == "18 m/s, sea state 5"


def test_sweep_writes_its_small_multiple_figures(sweep):
    for name in ("inflow_speed_pitch.png", "torque_power.png"):
        assert (sweep / name).stat().st_size > 20_000


def test_small_multiples_one_panel_per_run_in_order(sweep, monkeypatch, tmp_path):
    runs = [ts.read_run(sweep / f"case{n}" / "run.h5") for n in CASES]
    captured = {}
    monkeypatch.setattr(plots, "_save", lambda fig, path: captured.setdefault("fig", fig) and Path(path))
    plots.plot_small_multiples(runs, "platform_pitch_deg", tmp_path / "x.png", labels=[f"case{n}" for n in CASES])
    axes = [ax for ax in captured["fig"].axes if ax.get_visible()]
    assert [ax.get_title(loc="left") for ax in axes] == ["case1", "case2", "case10"]
    assert all(len(ax.get_lines()) == 1 for ax in axes)            # one run per panel
    assert len({ax.get_ylim() for ax in axes}) == 1                # shared value axis: panels compare


def test_sweep_report_shows_every_case_in_natural_order(sweep, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", str(sweep), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "report: sweep table and figures" in err and "report: done" in err   # progress on stderr
    md = (out / "report.md").read_text()
    assert "| runs | 3: case1, case2, case10 |" in md
    assert "| setting | case1 | case2 | case10 |" in md
    # every case's own settings are in the report: in its column where they differ, once where common
    rows = {}
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) in (2, 4) and "." in cells[0]:
            rows[cells[0]] = cells[1:]
    for k, n in enumerate(CASES):
        case = load_case(sweep / f"case{n}")
        for section, values in case.to_dict().items():
            if not isinstance(values, dict):
                continue
            for key, value in values.items():
                got = rows[f"{section}.{key}"]
                cell = got[0] if len(got) == 1 else got[k]
                assert cell.lower() == str(value).lower() or float(cell) == pytest.approx(float(value)), \
                    (n, section, key, value, got)
    assert rows["waves.amplitude_m"][0] != rows["waves.amplitude_m"][2]   # sea state 5 vs 7 side by side
    figs = sorted(p.name for p in (out / "figures").glob("sweep_time_*.png"))
    assert "sweep_time_platform_pitch_deg.png" in figs and "sweep_time_rotor_speed_rpm.png" in figs
