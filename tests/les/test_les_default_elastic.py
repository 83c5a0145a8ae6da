"""The default case (coarse OC3 case 1 on the LES) with elastic blades: no flow-step-rate oscillation.

Before the pitch-rate torsion damping and the multi-rate held sampling, elastic blades on this LES developed a
5 Hz (half the 10 Hz flow-step rate) oscillation from ~4 s on, the thrust swinging -400..+1000 kN by 10 s
(docs/les.md). 10 s of the default case (~80 s of wall time): the thrust and tip motion above 2 Hz stay small
and do not grow, and the tip deflections stay in their physical range at rated wind.
"""

import numpy as np
import pytest

pytestmark = pytest.mark.slow


def _high_pass_std(x, dt, f_cut=2.0):
    """Standard deviation above f_cut of a window, after removing a quadratic trend (the slow controller and
    platform swings of the start-up would otherwise leak into the high band)."""
    x = np.asarray(x, dtype=float)
    n = np.arange(x.size)
    x = x - np.polyval(np.polyfit(n, x, 2), n)
    spec = np.fft.rfft(x)
    spec[np.fft.rfftfreq(x.size, dt) < f_cut] = 0.0
    return float(np.std(np.fft.irfft(spec, x.size)))


def test_default_case_with_elastic_blades_has_no_flow_step_oscillation(tmp_path):
    from fowt.cases.case import load_case
    from fowt.coupling.les import default_les_case
    from fowt.coupling.components import build_simulation
    from fowt.coupling.loop import run_simulation
    from fowt.coupling.output import read_run

    case = default_les_case(duration=10.0)
    assert case.structure.elastic_blades
    case.write(tmp_path)
    # the reference study's 784 m box (6.2 D) as before issue 17: the flow-step oscillation lives at the rotor,
    # the 11 D wake box would only add cost
    (tmp_path / "les.yaml").write_text("domain_length_d: 6.222\n")
    sim = build_simulation(load_case(tmp_path))
    run_simulation(sim, tmp_path / "run.h5", progress=False)
    r = read_run(tmp_path / "run.h5")
    t, dt = np.asarray(r.time), case.dt
    windows = [(t >= a) & (t < a + 2.0) for a in (2.0, 4.0, 6.0, 8.0)]
    thrust = np.asarray(r["rotor_thrust_N"])
    flap = np.asarray(r["tip_flap_m"])
    flap = flap if flap.ndim == 1 else flap[:, 0]
    tors = np.asarray(r["tip_torsion_deg"])
    tors = tors if tors.ndim == 1 else tors[:, 0]
    hf_thrust = [_high_pass_std(thrust[w], dt) for w in windows]
    hf_flap = [_high_pass_std(flap[w], dt) for w in windows]
    hf_tors = [_high_pass_std(tors[w], dt) for w in windows]
    assert max(hf_thrust) < 5e3                  # N (measured 0.3-2 kN, as with rigid blades); the old 5 Hz
    assert hf_thrust[-1] < 3.0 * hf_thrust[0] + 2e3   # mode: hundreds of kN by 10 s
    assert max(hf_flap) < 0.1                    # m (measured 1-34 mm)
    assert max(hf_tors) < 0.05                   # deg (measured < 0.012 deg)
    assert 1.0 < flap[t > 2.0].mean() < 8.0      # m, out of plane downwind at rated (thrust ~0.5-0.8 MN)
    assert abs(tors[t > 2.0]).max() < 5.0         # deg
    assert np.isfinite(thrust).all() and 2e5 < thrust[t > 2.0].mean() < 1e6
