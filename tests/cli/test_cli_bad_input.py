"""Bad input never answers with a traceback (issue 15): each case exits with code 2, names the file, field or
value and what was expected, and changes no file."""

import hashlib
import shutil
from pathlib import Path

import pytest

from fowt.cases.presets import data_dir
from fowt.cli import main


def snapshot(*roots: Path) -> dict:
    """Every file under roots with its SHA-256 (to show that nothing changed)."""
    out = {}
    for root in roots:
        for p in sorted(Path(root).rglob("*")):
            if p.is_file():
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def refused(argv, capsys, *words, roots=()):
    """Run ``fowt argv``: exit code 2, an 'error:' line holding every word, no traceback, no file changed."""
    before = snapshot(*roots)
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "error:" in err and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
    assert snapshot(*roots) == before
    return err


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A real 0.2 s run of OC3 case 1 (run.h5, checkpoint.h5, case.yaml)."""
    d = tmp_path_factory.mktemp("run") / "c1"
    assert main(["new", "oc3", "--case", "1", "--duration", "0.2", "-o", str(d)]) == 0
    assert main(["run", str(d), "--no-progress"]) == 0
    return d


@pytest.fixture
def blocker(tmp_path):
    """A regular file: any path under it can be neither created nor written, even by root."""
    f = tmp_path / "a-file"
    f.write_text("not a directory\n")
    return f


# -- -o to a path that cannot be written ------------------------------------------------------------------------
def test_new_to_unwritable_output(blocker, capsys, tmp_path):
    refused(["new", "oc3", "--case", "1", "-o", blocker / "case1"], capsys, "'-o'", "a-file/case1",
            "Not a directory", roots=[tmp_path])


def test_sweep_to_unwritable_output(blocker, capsys, tmp_path):
    refused(["sweep", "oc3", "--cases", "1", "--duration", "1", "-o", blocker / "sweep"], capsys, "'-o'",
            "a-file/sweep", roots=[tmp_path])


def test_run_to_unwritable_output(blocker, capsys, tmp_path):
    case = tmp_path / "case1"
    assert main(["new", "oc3", "--case", "1", "--duration", "0.2", "-o", str(case)]) == 0
    capsys.readouterr()
    refused(["run", case, "-o", blocker / "out", "--no-progress"], capsys, "'-o'", "a-file/out",
            roots=[tmp_path])


def test_export_to_unwritable_output(finished_run, blocker, capsys, tmp_path):
    refused(["export", finished_run, "-o", blocker / "run.csv"], capsys, "'-o'", "a-file/run.csv",
            roots=[tmp_path, finished_run])


# -- --restart from damaged files --------------------------------------------------------------------------------
def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def test_restart_from_truncated_checkpoint(finished_run, tmp_path, capsys):
    d = tmp_path / "c1"
    shutil.copytree(finished_run, d)
    truncate(d / "checkpoint.h5")
    refused(["run", d, "--restart", "--duration", "0.4", "--no-progress"], capsys, "'checkpoint'",
            "checkpoint.h5", "truncated", roots=[d])


def test_restart_from_truncated_run_file(finished_run, tmp_path, capsys):
    d = tmp_path / "c1"
    shutil.copytree(finished_run, d)
    truncate(d / "run.h5")
    refused(["run", d, "--restart", "--duration", "0.4", "--no-progress"], capsys, "run.h5", "truncated",
            roots=[d])
    assert not (d / "run.h5.part").exists()


def test_export_of_truncated_run_file(finished_run, tmp_path, capsys):
    d = tmp_path / "c1"
    shutil.copytree(finished_run, d)
    truncate(d / "run.h5")
    refused(["export", d / "run.h5"], capsys, "run.h5", roots=[d])


# -- broken OpenFAST decks ------------------------------------------------------------------------------------
ED = "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat"


@pytest.fixture
def deck(tmp_path):
    dst = tmp_path / "deck"
    shutil.copytree(data_dir("nrel5mw"), dst)
    return dst


def test_elastodyn_value_not_a_number(deck, capsys):
    ed = deck / ED
    lines = ed.read_text().splitlines(keepends=True)
    i = next(k for k, s in enumerate(lines) if s.split()[1:2] == ["TipRad"])
    lines[i] = lines[i].replace(lines[i].split()[0], "abc", 1)
    ed.write_text("".join(lines))
    refused(["bem", "--turbine", deck / "NREL-5MW.fst"], capsys, ED, "'TipRad'", "'abc'", "a number",
            roots=[deck])


def test_empty_elastodyn_file(deck, capsys):
    (deck / ED).write_text("")
    refused(["bem", "--turbine", deck / "NREL-5MW.fst"], capsys, ED, "empty", roots=[deck])


@pytest.mark.parametrize("text", ["", "hello world\nthis is not an OpenFAST deck\n", "\x00\x01\x02garbage" * 50])
def test_garbage_main_file(deck, capsys, text):
    (deck / "NREL-5MW.fst").write_text(text)
    refused(["bem", "--turbine", deck / "NREL-5MW.fst"], capsys, "NREL-5MW.fst", roots=[deck])


# -- an LES grid that does not fit in memory -------------------------------------------------------------------
def test_les_grid_too_big_for_memory_is_refused_before_allocating(tmp_path, capsys):
    d = tmp_path / "les"
    assert main(["new", "default", "--duration", "0.1", "-o", str(d)]) == 0
    capsys.readouterr()
    text = (d / "case.yaml").read_text().replace("model: engineering", "model: les", 1)
    (d / "case.yaml").write_text(text)
    (d / "les.yaml").write_text("cells_per_radius: 400\n")       # ~2e10 cells, ~6 TiB
    err = refused(["run", d, "--no-progress"], capsys, "les.yaml", "'cells_per_radius'", "400", "GiB",
                  "available", roots=[d])
    assert "cells need about" in err


def test_les_memory_estimate():
    from fowt.coupling.les import LES_BYTES_PER_CELL, LESSettings, check_les_memory
    from fowt.errors import InputError
    from fowt.solver.grid import Grid

    g = Grid.uniform(98, 48, 38, 980.0, 480.0, 380.0)
    need = check_les_memory(g, LESSettings(), available=10**12)
    assert need == 100 * 50 * 40 * LES_BYTES_PER_CELL[False]
    with pytest.raises(InputError, match="cells_per_radius"):
        check_les_memory(g, LESSettings(), available=need - 1)


@pytest.mark.slow
def test_les_memory_estimate_bounds_the_measured_peak():
    """The per-cell constant holds: tracemalloc's peak of building and stepping a small LES stays below the
    estimate and above half of it (numpy reports its allocations to tracemalloc)."""
    import tracemalloc

    import numpy as np

    from fowt.coupling.les import LESSettings, build_les_flow, check_les_memory

    from fowt.cases.presets import turbine

    t = turbine("nrel5mw")
    st = LESSettings(cells_per_radius=8.0, average_start=0.0)
    pts = np.array([[0.0, 0.0, 90.0], [0.0, 10.0, 90.0]])

    def build_and_step():
        f = build_les_flow(t, wind_speed=11.4, settings=st)
        f.spread(pts, np.ones((2, 3)), 5.0)
        f.advance(0.05)
        f.advance(0.05)
        f.sample(pts)
        return f

    # compile every kernel the measured steps call (numba's compiler allocates through Python, and a cold
    # cache would count it), then measure a second, identical build and steps
    build_and_step()
    tracemalloc.start()
    f = build_and_step()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    need = check_les_memory(f.solver.grid, st, available=10**15)
    assert 0.5 * need < peak <= need, (peak, need)
