"""What the terminal shows is read by a person: ``fowt tune`` gives every gain with its unit, and the 6 x 6
stiffness and restoring matrices carry no round-off noise (1e-7, -0.0000) while the real couplings stay."""

import json
import re

import numpy as np

from fowt.cli import drop_noise, main

_NUMBER = r"-?\d+(?:\.\d+)?(?:e[+-]?\d+)?"


def test_tune_prints_every_gain_with_its_unit(capsys):
    assert main(["tune", "--zeta", "0.7", "--omega", "0.6"]) == 0
    out = capsys.readouterr().out
    # this tuning and the baseline controller's line: KP in s, KI in rad/rad (Jonkman et al. 2009: KP
    # 0.01882681 s, KI 0.008068634 on the generator-speed error), theta_K in deg
    for gain, unit in (("KP", "s"), ("KI", "rad/rad"), ("theta_K", "deg")):
        found = re.findall(rf"{gain} = ({_NUMBER}) (\S+)", out)
        assert len(found) == 2, out
        assert all(u.rstrip(",") == unit for _, u in found), out
    ki_baseline = float(re.findall(rf"KI = ({_NUMBER})", out)[1])
    assert abs(ki_baseline - 0.008068634) < 1e-8
    assert main(["tune", "--json"]) == 0
    units = json.loads(capsys.readouterr().out)["units"]
    assert units["kp"] == "s" and units["ki"] == "rad/rad" and units["theta_k_deg"] == "deg"


def _stiffness_rows(text):
    rows = [line.split() for line in text.splitlines()[-6:]]
    assert all(len(r) == 6 for r in rows), text
    return rows


def test_mooring_stiffness_prints_without_noise(capsys):
    assert main(["mooring", "--stiffness"]) == 0
    out = capsys.readouterr().out
    assert "-0" not in out.replace("e-0", "e_0") and "0.0000" not in out
    K = np.array([[float(x) for x in r] for r in _stiffness_rows(out)])
    # OC3-Hywind at the origin (Jonkman 2010, Table 5-1 rounded): K11 = K22 = 41,180 N/m, K33 = 11,940 N/m,
    # K15 = -K24 = -2,816 kN/rad, K44 = K55 = 311,100 kN m/rad, K66 = 11,560 kN m/rad; every other entry is
    # exactly 0 by the three-fold symmetry of the lines
    ref = np.zeros((6, 6))
    ref[0, 0] = ref[1, 1] = 41180.0
    ref[2, 2] = 11940.0
    ref[0, 4] = ref[4, 0] = -2.816e6
    ref[1, 3] = ref[3, 1] = 2.816e6
    ref[3, 3] = ref[4, 4] = 3.111e8
    ref[5, 5] = 1.156e7
    assert np.all((K == 0) == (ref == 0)), K
    assert np.allclose(K, ref, rtol=2e-3)
    assert "force (N): 0, 0, " in out and "moment (N m): 0, 0, 0" in out


def test_offset_stiffness_keeps_every_real_coupling(capsys):
    assert main(["mooring", "--stiffness", "--offset", "10,5,0,0,3,0", "--json"]) == 0
    K = np.array(json.loads(capsys.readouterr().out)["stiffness"])
    assert np.count_nonzero(K) == 36   # nothing is symmetric any more: no entry is dropped


def test_hydrostatic_restoring_without_noise(capsys):
    assert main(["hydrostatics", "--json"]) == 0
    C = np.array(json.loads(capsys.readouterr().out)["restoring"])
    nonzero = {(i, j) for i, j in zip(*np.nonzero(C))}
    assert nonzero == {(2, 2), (3, 3), (4, 4)}   # heave, roll, pitch of an axisymmetric hull


def test_drop_noise_is_relative_to_the_row_and_column_scale():
    K = np.array([[1e4, 1e-3, -3e5], [-1e-3, 1e4, 0.0], [-3e5, 0.0, 1e8]])
    clean = drop_noise(K)
    assert clean[0, 1] == 0 and clean[1, 0] == 0 and not np.signbit(clean[1, 0])
    assert clean[0, 2] == -3e5 and clean[2, 2] == 1e8
