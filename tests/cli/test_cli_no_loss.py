"""Nothing is lost (issue 15): `fowt run` and `fowt sweep` refuse to replace an existing result -- exit 2, one
line naming what exists and --overwrite, every byte of every file as it was -- and replace it with
--overwrite; a sweep summary refuses runs of mixed durations; after Ctrl-C or a guard stop `fowt run` prints
the checkpoint and the command that resumes, and that command resumes. Engineering model, 1-2 s runs."""

from __future__ import annotations

import hashlib
import os
import re
import shlex
import signal

import h5py
import numpy as np
import pytest

from fowt.cli import main
from fowt.coupling.output import read_run

pytest.importorskip("fowt.alm.line")


def checksums(root) -> dict[str, str]:
    """sha256 of every file under ``root`` (relative path -> digest)."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def refused(capsys, argv, *expect) -> str:
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "already holds" in err and "--overwrite replaces it" in err and "Traceback" not in err, err
    for text in expect:
        assert text in err, err
    return err


@pytest.fixture()
def case1(tmp_path):
    d = tmp_path / "case1"
    assert main(["new", "oc3", "--case", "1", "--duration", "1", "-o", str(d)]) == 0
    return d


def test_run_into_a_directory_holding_a_run(case1, tmp_path, capsys):
    assert main(["run", str(case1), "--no-progress"]) == 0
    before = checksums(tmp_path)
    refused(capsys, ["run", str(case1), "--no-progress"], "run.h5", "checkpoint.h5", "case oc3_case1", "1 s",
            "--restart continues it")
    refused(capsys, ["run", str(case1), "--duration", "0.5", "--no-progress"])
    assert checksums(tmp_path) == before
    assert main(["run", str(case1), "--duration", "0.5", "--overwrite", "--no-progress"]) == 0
    assert float(read_run(case1).attrs["duration_s"]) == 0.5
    assert read_run(case1).time.size == 50


def test_run_over_an_unrelated_run_file(case1, tmp_path, capsys):
    """-o DIR holding someone else's run.h5 (and their case.yaml): refused, untouched; --overwrite replaces."""
    other = tmp_path / "other"
    other.mkdir()
    with h5py.File(other / "run.h5", "w") as h5:
        h5["time_s"] = np.arange(5.0)
        h5.attrs["case_name"] = "someone_else"
    (other / "case.yaml").write_text("name: someone_else\nduration_s: 5\n")
    before = checksums(tmp_path)
    refused(capsys, ["run", str(case1), "-o", str(other), "--no-progress"], "run.h5", "someone_else",
            "case.yaml of another case")
    assert checksums(tmp_path) == before
    # a directory holding only another case's case.yaml is not overwritten either
    (other / "run.h5").unlink()
    before = checksums(tmp_path)
    refused(capsys, ["run", str(case1), "-o", str(other), "--no-progress"], "case.yaml of another case")
    assert checksums(tmp_path) == before
    assert main(["run", str(case1), "-o", str(other), "--overwrite", "--no-progress"]) == 0
    assert read_run(other).attrs["case_name"] == "oc3_case1"
    assert "name: oc3_case1" in (other / "case.yaml").read_text()


def test_sweep_into_an_existing_sweep(tmp_path, capsys):
    """A second sweep into a sweep directory is refused with every byte kept; --overwrite replaces the sweep
    whole; the summary states each row's duration and window and refuses runs of mixed durations."""
    sw = tmp_path / "sweep"
    base = ["sweep", "oc3", "-o", str(sw), "--jobs", "1", "--no-progress"]
    assert main(base + ["--cases", "1", "--duration", "1"]) == 0
    md = (sw / "summary.md").read_text()
    assert "simulated (s) | window (s)" in md
    assert re.search(r"^\| 1 \| 11\.4 \| 5 \| on \| 1 \| 0\.33 \.\. 0\.99 \|", md, re.M), md
    lines = (sw / "summary.csv").read_text().splitlines()
    assert "duration_s,window_start_s,window_end_s" in lines[0]
    # every mooring line and blade its own row, not element [0] only
    assert {f"mooring_tension_N[{i}]" for i in range(3)} | {f"root_oop_moment_Nm[{i}]" for i in range(3)} <= \
        {ln.split(",")[7] for ln in lines[1:]}
    before = checksums(tmp_path)
    refused(capsys, base + ["--cases", "1", "--duration", "0.5"], "case1/", "summary.csv")
    refused(capsys, base + ["--cases", "2", "--duration", "1"], "case1/")
    assert checksums(tmp_path) == before
    # a case run on its own for another duration: the summary refuses to mix it in, and writes nothing
    assert main(["new", "oc3", "--case", "2", "--duration", "0.5", "-o", str(sw / "case2")]) == 0
    assert main(["run", str(sw / "case2"), "--no-progress"]) == 0
    before = checksums(tmp_path)
    capsys.readouterr()
    assert main(["sweep", "oc3", "-o", str(sw), "--summarise"]) == 2
    err = capsys.readouterr().err
    assert "case 1: 1 s" in err and "case 2: 0.5 s" in err and "Traceback" not in err, err
    assert checksums(tmp_path) == before
    # --overwrite: the new sweep replaces the old one whole (no 1 s case 1 left beside it)
    assert main(base + ["--cases", "2", "--duration", "0.5", "--overwrite"]) == 0
    assert not (sw / "case1").exists()
    assert float(read_run(sw / "case2").attrs["duration_s"]) == 0.5
    assert re.search(r"^\| 2 \| 11\.4 \| 5 \| off \| 0\.5 \|", (sw / "summary.md").read_text(), re.M)


def _inject(monkeypatch, at_step: int, fault):
    """Make the next built simulation call ``fault(sim, vec)`` once, after its step ``at_step``."""
    from fowt.coupling import components

    real = components.build_simulation

    def build(case, **kw):
        sim = real(case, **{**kw, "fused": False})   # the per-step path, whose step the fault is injected into
        done = []

        def step_into(vec):
            sim._step_into(vec)
            if sim.step_index == at_step and not done:
                done.append(True)
                fault(sim, vec)

        sim.step_into = step_into
        return sim

    monkeypatch.setattr(components, "build_simulation", build)


def _resume_line(err: str) -> tuple[str, str]:
    m = re.search(r"^fowt run: checkpoint (\S+) \(t = ([0-9.]+) s\); resume with: (.+)$", err, re.M)
    assert m, err
    return m.group(1), m.group(3)


def test_ctrl_c_prints_the_command_that_resumes(tmp_path, monkeypatch, capsys):
    """Ctrl-C (a real SIGINT through the loop's handler) at t = 0.6 s of a default-case run into -o: exit 130,
    the checkpoint and `fowt run X --restart ...` printed; that command, run as printed, continues from the
    checkpoint to the end, and the result equals an uninterrupted run."""
    monkeypatch.chdir(tmp_path)
    argv = ["run", "-o", "X", "--model", "engineering", "--duration", "1.5", "--no-progress"]
    _inject(monkeypatch, 60, lambda sim, vec: os.kill(os.getpid(), signal.SIGINT))
    capsys.readouterr()
    assert main(argv) == 130
    ckpt, cmd = _resume_line(capsys.readouterr().err)
    assert ckpt == os.path.join("X", "checkpoint.h5") and os.path.exists(ckpt)
    assert not (tmp_path / "X" / "run.h5").exists() and (tmp_path / "X" / "run.h5.part").exists()
    words = shlex.split(cmd)
    assert words[:4] == ["fowt", "run", "X", "--restart"], cmd
    monkeypatch.undo()
    monkeypatch.chdir(tmp_path)
    assert main(words[1:] + ["--no-progress"]) == 0
    resumed = read_run(tmp_path / "X")
    assert main(["run", "-o", "ref", "--model", "engineering", "--duration", "1.5", "--no-progress"]) == 0
    ref = read_run(tmp_path / "ref")
    assert resumed.time.size == ref.time.size == 150
    for name in ("rotor_speed_rpm", "root_oop_moment_Nm", "platform_pitch_deg", "mooring_tension_N"):
        np.testing.assert_allclose(resumed[name], ref[name], rtol=1e-9, atol=1e-9 * np.abs(ref[name]).max(),
                                   err_msg=name)


def test_guard_stop_prints_the_command_that_resumes(case1, tmp_path, monkeypatch, capsys):
    """A guard stop (a non-finite channel) names the channel and the checkpoint of the last good state and
    prints the resume command; run as printed, it resumes and finishes."""
    def blow_up(sim, vec):
        vec[sim.row_layout().slices["rotor_thrust_N"][0]] = np.nan

    _inject(monkeypatch, 30, blow_up)
    capsys.readouterr()
    assert main(["run", str(case1), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "rotor_thrust_N" in err and "not finite" in err, err
    ckpt, cmd = _resume_line(err)
    assert ckpt == str(case1 / "checkpoint.h5")
    monkeypatch.undo()
    words = shlex.split(cmd)
    assert words == ["fowt", "run", str(case1), "--restart"]
    assert main(words[1:] + ["--no-progress"]) == 0
    assert read_run(case1).time.size == 100


def test_couple_resume_command_repeats_the_run_with_restart():
    """`fowt couple` prints the same kind of resume line after a fault or Ctrl-C (the OpenFOAM runs themselves
    are in tests/foam): parsed back, it is the original command plus --restart."""
    from fowt.cli import build_parser
    from fowt.cli.couple import resume_command

    parser = build_parser()
    argv = ["couple", "my case", "--np", "2", "--steps", "40", "--transport", "socket", "--out", "o", "--timeout",
            "30"]
    args = parser.parse_args(argv)
    again = parser.parse_args(shlex.split(resume_command(args))[1:])
    assert again.restart and not args.restart
    assert {k: v for k, v in vars(again).items() if k != "restart"} == \
        {k: v for k, v in vars(args).items() if k != "restart"}


def test_couple_into_a_directory_holding_a_run(tmp_path, capsys):
    """`fowt couple CASE_FOAM` over an earlier coupled run is refused before OpenFOAM starts, every byte kept
    (the refusal needs no OpenFOAM)."""
    case = tmp_path / "foam"
    assert main(["foam", "-o", str(case), "--steps", "5", "--json"]) == 0
    (case / "fowt_out").mkdir()
    with h5py.File(case / "fowt_out" / "run.h5", "w") as h5:
        h5["time_s"] = np.arange(3.0)
        h5.attrs["case_name"] = "earlier"
    before = checksums(tmp_path)
    refused(capsys, ["couple", str(case)], "fowt_out already holds a run: run.h5 (case earlier)",
            "--restart continues it")
    assert checksums(tmp_path) == before
