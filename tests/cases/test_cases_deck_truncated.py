"""No deck file can hang the reader: every file of the NREL 5-MW deck that ``fowt bem --turbine`` reads, cut
at several offsets, ends the command within 30 s with exit code 2 and a message naming the file (issue 15).

openfast-io's line readers loop for ever at the end of a file that ends early; fowt's loader reads the deck
through :class:`fowt.cases.openfast._GuardedFile`, which stops them. The cases run in-process (a SIGALRM
ends a call that would hang) plus one real subprocess for the command line as a user runs it.
"""

import contextlib
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from fowt.cases.openfast import read_fst
from fowt.cases.presets import data_dir
from fowt.cli import main

#: cut points as fractions of each file's size, all inside the content a reader needs (at 0.99 most files lose
#: only trailing comment lines, which leaves a complete deck)
FRACTIONS = (0.0, 0.1, 0.3, 0.5, 0.7, 0.9)
LIMIT_S = 30


@pytest.fixture(scope="module")
def deck(tmp_path_factory):
    dst = tmp_path_factory.mktemp("truncated") / "deck"
    shutil.copytree(data_dir("nrel5mw"), dst)
    return dst


def files_read(deck: Path) -> list[Path]:
    return [Path(p) for p in read_fst(deck / "NREL-5MW.fst")["_files_read"]]


@contextlib.contextmanager
def time_limit(seconds: int):
    def stop(signum, frame):
        raise TimeoutError(f"still reading after {seconds} s")

    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_the_reader_reads_the_whole_deck(deck):
    names = {p.name for p in files_read(deck)}
    assert {"NREL-5MW.fst", "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat", "DU21_A17.dat",
            "NRELOffshrBsline5MW_BeamDyn_Blade.dat", "NRELOffshrBsline5MW_AeroDyn_blade.dat"} <= names
    assert len(names) >= 20


def test_every_truncated_deck_file_ends_with_exit_code_2(deck, capsys):
    failures = []
    for path in files_read(deck):
        intact = path.read_bytes()
        try:
            for frac in FRACTIONS:
                path.write_bytes(intact[: int(len(intact) * frac)])
                with time_limit(LIMIT_S):
                    code = main(["bem", "--turbine", str(deck / "NREL-5MW.fst")])
                err = capsys.readouterr().err
                if code != 2 or "error:" not in err or "Traceback" in err:
                    failures.append((path.name, frac, code, err[-200:]))
                elif path.name not in err and path.suffix != ".fst":
                    failures.append((path.name, frac, "message does not name the file", err[-200:]))
        finally:
            path.write_bytes(intact)
    assert not failures, failures


def test_truncated_polar_on_the_command_line(tmp_path):
    """The issue's case: an airfoil polar cut mid-table used to loop for ever inside openfast-io."""
    deck = tmp_path / "deck"
    shutil.copytree(data_dir("nrel5mw"), deck)
    polar = deck / "Airfoils" / "DU21_A17.dat"
    text = polar.read_text()
    polar.write_text(text[: len(text) // 2])
    src = str(Path(__file__).resolve().parents[2] / "src")
    r = subprocess.run([sys.executable, "-m", "fowt", "bem", "--turbine", str(deck / "NREL-5MW.fst")],
                       capture_output=True, text=True, timeout=LIMIT_S,
                       env={**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")})
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert "DU21_A17.dat" in r.stderr and "line" in r.stderr and "truncated" in r.stderr
