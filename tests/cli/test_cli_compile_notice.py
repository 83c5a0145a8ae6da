"""The first run after installing compiles fowt's numba kernels: the command says so, once, and a progress
bar's ETA counts the steps, not the compilation."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from tqdm import tqdm

from fowt import _jit

SRC = Path(__file__).resolve().parents[2] / "src"


def _fowt(args, cache, cwd):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(SRC))
    return subprocess.run([sys.executable, "-m", "fowt", *args], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=600)


def test_first_run_says_it_compiles_once_and_later_runs_do_not(tmp_path):
    cache = tmp_path / "numba_cache"   # an empty cache: numba must compile, as after a fresh install
    first = _fowt(["mooring", "--json"], cache, tmp_path)
    assert first.returncode == 0, first.stderr
    assert first.stderr.count(_jit.COMPILE_NOTICE) == 1, first.stderr
    assert "fowt: compiled " in first.stderr and "cached for later runs" in first.stderr
    assert first.stdout.lstrip().startswith("{")   # the JSON on stdout is untouched
    second = _fowt(["mooring", "--json"], cache, tmp_path)
    assert second.returncode == 0, second.stderr
    assert _jit.COMPILE_NOTICE not in second.stderr and "compiled" not in second.stderr
    assert second.stdout == first.stdout


class _Clock:
    t = 1000.0

    def __call__(self):
        return self.t


@pytest.mark.parametrize("restart", [True, False])
def test_eta_after_compile_counts_only_the_steps(restart, monkeypatch):
    clock = _Clock()
    bar = tqdm(total=1000, mininterval=0.0, smoothing=0.05, disable=False, file=open(os.devnull, "w"))
    bar._time = clock   # noqa: SLF001 - tqdm's clock, faked: 1 ms per step after a 50 s compile
    bar.start_t = bar.last_print_t = clock.t
    seen = _jit.compile_count()
    monkeypatch.setitem(_jit._COMPILES, "count", seen + 3)   # three kernels compiled in the first chunk
    clock.t += 50.0                                          # ... which took 50 s for its 100 steps
    if restart:
        seen = _jit.restart_eta_after_compile(bar, seen, 100)
    bar.update(100)
    for _ in range(4):                                       # then 100 steps every 0.1 s
        clock.t += 0.1
        bar.update(100)
    d = bar.format_dict
    remaining = (d["total"] - d["n"]) / d["rate"]
    bar.close()
    if restart:
        assert remaining == pytest.approx(0.5, rel=1e-6)     # 500 steps at 1000 steps/s
        assert seen == _jit.compile_count()
    else:
        assert remaining > 5.0   # the smoothed rate still carries the compile: the ETA the issue saw
