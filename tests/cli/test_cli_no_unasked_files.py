"""Commands write files only where -o or a flag asks: ``fowt operate --json`` and ``fowt decay --json`` leave
the current directory as it was; ``--png`` writes the figure. ``fowt decay`` shows progress (on stderr, so
the JSON on stdout stays clean)."""

import json

from fowt.cli import main


def test_operate_json_writes_nothing_into_the_cwd(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["operate", "--wind", "8,14", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plot"] is None and len(out["points"]) == 2
    assert list(tmp_path.iterdir()) == []
    assert main(["operate", "--wind", "8,14"]) == 0  # the text table neither
    assert list(tmp_path.iterdir()) == []


def test_operate_png_flag_writes_the_figure(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["operate", "--wind", "8,14", "--json", "--png"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [p.name for p in tmp_path.iterdir()] == [out["plot"]]
    assert out["plot"].startswith("operating_curve_") and (tmp_path / out["plot"]).stat().st_size > 1000


def test_decay_json_writes_nothing_and_shows_progress(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["decay", "--dof", "heave", "--duration", "80", "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["png"] is None and 25.0 < out["period_s"] < 35.0   # OC3-Hywind heave 0.0324 Hz
    assert list(tmp_path.iterdir()) == []
    assert "decay heave" in cap.err and "100%" in cap.err   # the progress bar went to stderr
    assert main(["decay", "--dof", "heave", "--duration", "80", "--json", "--no-progress", "--png"]) == 0
    cap = capsys.readouterr()
    assert "decay heave" not in cap.err
    assert [p.name for p in tmp_path.iterdir()] == ["decay_heave.png"]
