"""What the regression references of the recovery controllers exercise (tests/regression/
disk_recovery*, rig_recovery*; written by scripts/make_reference.py from the synthetic contact
mode `recovery_orbit`). tests/test_regression.py checks that the built FMUs reproduce these
files; this test checks the files against what the recovery logic must do with that input,
computed here from docs/RECOVERY.md and the thesis's equations, not from the FMU: the state
sequence at the window ends (512 samples at 2048 Hz, then a 256-sample gap), the force ramp
(25 N per 205 samples), the force phase (5.13), (5.14) or the known-unbalance rule, and the
station-frame force F_r e^{j phi} through the actuator's axes and k_i.
"""

import cmath
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

ROOT = Path(__file__).resolve().parents[1]
from rotorfmu_scenarios import make_reference as mr

# name: (controller description, design speed [rad/s], recovery sensor, output prefix)
CASES = {
    "disk_recovery": ("disk-recovery-controller.toml", 180.0, "aux", "disk"),
    "disk_recovery_300": ("disk-recovery-controller-300.toml", 300.0, "aux", "disk"),
    "rig_recovery": ("rig-recovery-controller.toml", 151.0, "nde", "amb_nde"),
    "rig_recovery_226": ("rig-recovery-controller-226.toml", 226.0, "nde", "amb_nde"),
}
RECOVERY_RATE = 2048.0
CONTROLLER_PERIOD = 1.0 / 8192.0
WINDOW, GAP = 512 / RECOVERY_RATE, 256 / RECOVERY_RATE
RAMP_INTERVAL = 205 / RECOVERY_RATE  # step_interval 0.1 s in whole recovery samples (docs/RECOVERY.md)


def window_end(k):
    """The time of the last sample of the k-th window (k = 1, 2, ...), where the state machine
    evaluates it. The FMU's output at a communication point t is that of the sample at t
    (docs/RECOVERY.md), so the reference row at this time already shows the new state."""
    return ((k - 1) * (WINDOW + GAP) * RECOVERY_RATE + 511) / RECOVERY_RATE


def load(name):
    folder = ROOT / "tests" / "regression" / name
    config = tomllib.loads((ROOT / "configs" / CASES[name][0]).read_text())
    return read_csv(str(folder / "controller_in.csv")), read_csv(str(folder / "controller_ref.csv")), config


def at(ref, t):
    """The reference row of the communication point nearest t."""
    return ref[int(np.argmin(np.abs(ref["time"] - t)))]


@pytest.mark.parametrize("name", CASES)
def test_the_input_is_a_contact_mode_that_moves_and_then_ends(name):
    """The rotating-frame input per window: points above s_t in windows 1-4 (a bounce: fewer than
    rub_fraction of the samples), at the contact point of CONTACT_PHASES (moved by 2 rad between
    windows 2 and 3), and none in window 5."""
    inputs, _, config = load(name)
    _, omega, sensor, _ = CASES[name]
    rec = config["model"]["recovery"]
    t = inputs["time"]
    w = (inputs[f"{sensor}.rz"] + 1j * inputs[f"{sensor}.ry"]) * np.exp(-1j * inputs["phi"])
    assert np.allclose(inputs["phi"], omega * t, rtol=0, atol=1e-9), "phi = Omega t at the design speed"
    for k in range(1, 6):
        sel = (t >= window_end(k) - WINDOW) & (t < window_end(k))
        above = np.abs(w[sel]) > rec["threshold"]
        if k == 5:
            assert not above.any(), "window 5 is contact free"
            continue
        # A bounce: 20 .. 40 % above s_t (28 % by construction), far from rub_fraction (0.9).
        assert 0.2 < above.mean() < 0.4, (k, above.mean())
        phases = np.angle(w[sel][above] * cmath.exp(-1j * mr.CONTACT_PHASES[0 if k <= 2 else 1]))
        assert np.abs(phases).max() <= 0.15 + 1e-9, "the contact points lie within the 0.15 rad wobble"


def expected_force_phase(config, contact_phase, force):
    """angle(F_r) of docs/RECOVERY.md: (5.13) with psi_bounce (the input is a bounce), (5.14) with
    x = |F_r| / |H_r|, or angle(F_d) + angle(H_r) + pi with the known unbalance phase."""
    rec = config["model"]["recovery"]
    h_abs, h_angle = rec.get("h_r", [1.0, 0.0])
    if "known_disturbance_phase" in rec:
        return rec["known_disturbance_phase"] + h_angle + math.pi
    if "psi_polynomial" in rec:
        a, b, c = rec["psi_polynomial"]
        x = force / h_abs
        return contact_phase + h_angle + a * x * x + b * x + c
    return contact_phase + h_angle - rec["psi_bounce"] + math.pi


def wrapped(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.parametrize("name", CASES)
def test_the_reference_detects_ramps_fails_over_and_recovers(name):
    _, ref, config = load(name)
    rec = config["model"]["recovery"]
    step = 1.0 / RECOVERY_RATE  # the communication step: one recovery sample per row
    half = 0.5 * step
    # (time, state, attempts): window 1 detecting; window 2 accepted, recovering, attempt 1;
    # window 3 the contact point moved by 2 rad > 90 deg: force removed, detecting; window 4
    # recovering, attempt 2; window 5 contact free: recovered (final).
    expected = [(window_end(1) - step, 0, 0), (window_end(1), 1, 0), (window_end(2) - step, 1, 0),
                (window_end(2), 3, 1), (window_end(3), 1, 1), (window_end(4), 3, 2), (window_end(5) - step, 3, 2),
                (window_end(5), 4, 2), (mr.RECOVERY_STOP, 4, 2)]
    got = [(t, at(ref, t)["recovery.state"], at(ref, t)["recovery.attempts"]) for t, _, _ in expected]
    assert [(s, a) for _, s, a in got] == [(s, a) for _, s, a in expected], got
    # The state changes exactly at the window ends, nowhere else.
    changes = ref["time"][1:][np.diff(ref["recovery.state"]) != 0]
    assert np.allclose(changes, [window_end(k) for k in range(1, 6)], rtol=0, atol=1e-9), changes

    # The ramp: 0 at the start of an attempt, +force_step every 205 samples, removed when the
    # attempt fails, held once recovered. Jump times to one communication step.
    for start, stop in [(window_end(2), window_end(3)), (window_end(4), mr.RECOVERY_STOP + step)]:
        sel = (ref["time"] > start - half) & (ref["time"] < stop - half)
        assert ref["recovery.force"][sel][0] == 0.0, "an attempt starts at zero force"
        force = ref["recovery.force"][sel]
        steps = np.diff(force)
        assert set(np.round(steps[steps != 0], 9)) == {rec["force_step"]}, "increments of force_step"
        jumps = ref["time"][sel][1:][steps != 0] - start
        n = np.arange(1, len(jumps) + 1)
        assert np.abs(jumps - n * RAMP_INTERVAL).max() < 1e-9, jumps
        assert len(jumps) == 3  # 3 increments in the 0.375 s to the next window end
    assert at(ref, window_end(3))["recovery.force"] == 0.0, "the failed attempt's force is removed"
    held = ref["recovery.force"][ref["time"] > window_end(5) - half]
    assert np.all(held == 3 * rec["force_step"]), "recovered: the force is held"

    # Phase (5.13) / (5.14) / known: from the reported contact point, to rounding.
    on = ref["recovery.force"] > 0
    want = [expected_force_phase(config, c, f) for c, f in zip(ref["recovery.contact_phase"][on], ref["recovery.force"][on])]
    assert np.abs(wrapped(ref["recovery.force_phase"][on] - np.array(want))).max() < 1e-9
    # The contact point is the median of the window's phases: within the 0.15 rad wobble of
    # the constructed point, first attempt then second.
    assert abs(at(ref, window_end(2))["recovery.contact_phase"] - mr.CONTACT_PHASES[0]) < 0.15
    assert abs(at(ref, window_end(4))["recovery.contact_phase"] - mr.CONTACT_PHASES[1]) < 0.15
    assert 0.0 < at(ref, window_end(4))["recovery.sigma"] < rec["sigma_max"]


@pytest.mark.parametrize("name", CASES)
def test_the_actuator_output_is_the_rotating_force_in_the_station_frame(name):
    """F_z + j F_y = F_r e^{j (phi + Omega Ts / 2)} (docs/RECOVERY.md: the output of the sample at
    the communication point t is held over [t, t + Ts], phi advanced to the middle of the hold),
    through the actuator's axes F_1 = cos(a) F_z + sin(a) F_y, F_2 = -sin(a) F_z + cos(a) F_y
    and divided by k_i. The rig's sensors s5, s11 are not driven, so the amb_nde currents are
    the offset alone (zero PD current)."""
    _, ref, config = load(name)
    _, omega, _, prefix = CASES[name]
    rec = config["model"]["recovery"]
    names = (f"{prefix}.Fz", f"{prefix}.Fy") if prefix == "disk" else (f"{prefix}.i_z", f"{prefix}.i_y")
    axes = ref[names[0]] + 1j * ref[names[1]]
    station = rec["k_i"] * axes * cmath.exp(1j * rec["axis_angle"])  # back from the actuator's axes
    t = ref["time"]
    want = ref["recovery.force"] * np.exp(1j * (omega * (t + 0.5 * CONTROLLER_PERIOD) + ref["recovery.force_phase"]))
    # 1e-9 of the 75 N force: the angle Omega t ~ 400 rad carries rounding of 1e-13 rad, k_i and
    # the axis angle are printed to 7 digits in the description (used alike on both sides).
    assert np.abs(station - want).max() < 1e-9 * ref["recovery.force"].max()
    assert ref["recovery.force"].max() == 75.0
