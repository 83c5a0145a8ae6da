"""The coupled loop: exact restart, divergence guard, and the physics of the OC3 controller study."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("fowt.alm.aero")

from fowt.cases.oc3 import oc3_case  # noqa: E402
from fowt.coupling.checkpoint import read_checkpoint  # noqa: E402
from fowt.coupling.components import build_simulation  # noqa: E402
from fowt.coupling.loop import run_simulation  # noqa: E402
from fowt.coupling.output import read_run  # noqa: E402
from fowt.errors import DivergenceError  # noqa: E402


def _short(number, duration, **platform):
    c = oc3_case(number, duration=duration)
    out = dataclasses.replace(c.output, checkpoint_every=0.2)
    return dataclasses.replace(c, output=out, platform=dataclasses.replace(c.platform, **platform))


def test_restart_reproduces_the_continuous_run_bit_for_bit(tmp_path):
    case = _short(1, 0.5)
    run_simulation(build_simulation(case), tmp_path / "a" / "run.h5", progress=False)
    # the same run stopped at 0.3 s (checkpoint at 0.2 s and at the end), then restarted to 0.5 s
    run_simulation(build_simulation(case), tmp_path / "b" / "run.h5", duration=0.3, progress=False)
    _, attrs = read_checkpoint(tmp_path / "b" / "checkpoint.h5")
    assert attrs["time_s"] == pytest.approx(0.3)
    run_simulation(build_simulation(case), tmp_path / "b" / "run.h5", duration=0.5, restart=True, progress=False)
    a, b = read_run(tmp_path / "a" / "run.h5"), read_run(tmp_path / "b" / "run.h5")
    assert a.time.size == b.time.size == 50
    for name in a.channels:
        assert np.array_equal(a[name], b[name]), name


def test_divergence_names_channel_and_time_and_keeps_last_good_checkpoint(tmp_path):
    sim = build_simulation(_short(2, 0.6), fused=False)   # the per-step path, whose flow samples the fault
    sample = sim.flow.sample

    def bad(points):
        u = sample(points)
        return u * np.nan if sim.time >= 0.4 else u

    sim.flow.sample = bad
    with pytest.raises(DivergenceError) as err:
        run_simulation(sim, tmp_path / "run.h5", progress=False, guard_every=15)
    msg = str(err.value)
    assert "t = 0.4000 s" in msg and "channel '" in msg
    states, attrs = read_checkpoint(tmp_path / "checkpoint.h5")
    assert attrs["time_s"] <= 0.4 and int(states["loop"]["step_index"]) == 30
    assert np.isfinite(states["loop"]["rotor_speed"])


def test_blades_start_from_their_static_deflection(tmp_path):
    """No start-up jump: the elastic blades begin at the static deflection under the initial loads."""
    case = _short(2, 0.2)
    sim = build_simulation(case)
    if sim.blades is None:
        pytest.skip("fowt.struct.blades not installed")
    r = read_run(run_simulation(sim, tmp_path / "run.h5", progress=False))
    flap = r["tip_flap_m"]
    assert flap[0, 0] > 2.0                             # bent downwind at rated thrust (tip flap of metres)
    assert np.abs(np.diff(flap[:5], axis=0)).max() < 0.05 # and not released from zero


def test_ctrl_c_writes_a_checkpoint_that_restarts(tmp_path):
    import os
    import signal

    case = _short(2, 0.3, name="fixed")
    sim = build_simulation(case, fused=False)   # the per-step path, whose step sends the signal
    step = sim.step_into

    def interrupting_step(vec):
        step(vec)
        if sim.step_index == 12:
            os.kill(os.getpid(), signal.SIGINT)   # as Ctrl-C: the loop finishes the step, checkpoints, stops

    sim.step_into = interrupting_step
    with pytest.raises(KeyboardInterrupt):
        run_simulation(sim, tmp_path / "run.h5", progress=False)
    states, attrs = read_checkpoint(tmp_path / "checkpoint.h5")
    assert int(states["loop"]["step_index"]) == 12 and attrs["output_rows"] == 12
    assert (tmp_path / "run.h5.part").exists() and not (tmp_path / "run.h5").exists()
    run_simulation(build_simulation(case), tmp_path / "run.h5", restart=True, progress=False)
    assert read_run(tmp_path / "run.h5").time.size == 30
