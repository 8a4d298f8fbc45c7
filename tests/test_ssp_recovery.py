"""target/ssp/rig_recovery.ssp (configs/systems/rig_recovery.toml): the thesis rig with its
node-15 auxiliary bearing, PD control and contact recovery through the node-12 bearing
(thesis 5.3.3, docs/RECOVERY.md), at 151 rad/s with 0.4 mm on disk4.

The unbalance alone touches the bearing once in the run-in and then settles on the contact-free
orbit (0.63 mm, inside the 0.825 mm clearance: the system is bistable). One period of a 20 Hz,
0.4 mm housing shake at 0.25 s (as scripts/scenario_recovery.py) throws it into persistent
contact, from which the recovery controller must bring it out. The shake goes in through
`rotorfmu simulate --change` and through libcosim's override manipulator; the two runs must be
the same to rounding. fmpy's simulate_ssp, which takes no time-varying inputs, runs the first
0.2 s without the shake against the project's runner.
"""

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
from rotorfmu_scenarios import rig_scenarios
SSP = ROOT / "target" / "ssp" / "rig_recovery.ssp"
RUNNER = ROOT / "target" / "release" / "rotorfmu"
STEP = 1e-4
STOP = 3.5
CLEARANCE, THRESHOLD = 0.825e-3, 0.75e-3
RECORDED = ["rotor.nde.rz", "rotor.nde.ry", "controller.recovery.state", "controller.recovery.force", "controller.recovery.attempts"]
STATES = ["idle", "detecting", "estimating", "recovering", "recovered", "failed"]


def shake():
    """(time, base.rz, base.vz) changes: one period of 0.4 mm at 20 Hz from 0.25 s, on a 1 ms grid."""
    w = 2 * math.pi * 20.0
    out = []
    for k in range(51):
        s = k * 1e-3
        on = k < 50
        out.append((round(0.25 + s, 4), 0.4e-3 * math.sin(w * s) if on else 0.0, 0.4e-3 * w * math.cos(w * s) if on else 0.0))
    return out


def run_runner(tmp_path, stop, with_shake=True):
    out = tmp_path / f"runner-{stop}-{with_shake}.csv"
    args = [str(RUNNER), "simulate", str(SSP), "--stop", str(stop), "--out", str(out), "--record", ",".join(RECORDED)]
    if with_shake:
        for t, rz, vz in shake():
            args += ["--change", f"{t}:rotor.base.rz={rz!r}", "--change", f"{t}:rotor.base.vz={vz!r}"]
    subprocess.run(args, check=True, capture_output=True)
    return np.loadtxt(out, delimiter=",", skiprows=1)


def run_libcosim(stop):
    """The shaken run in libcosim: (time, RECORDED) after every step."""
    changes = {int(round(t / STEP)): [("rotor.base.rz", rz), ("rotor.base.vz", vz)] for t, rz, vz in shake()}
    steps = int(round(stop / STEP))
    rows, _ = rig_scenarios.run_in_libcosim(SSP, steps, RECORDED, changes)
    return np.column_stack([STEP * np.arange(1, steps + 1), rows])


@pytest.fixture(scope="module")
def recovery_run(tmp_path_factory):
    return run_runner(tmp_path_factory.mktemp("rig_recovery"), STOP)


def test_libcosim_runs_the_same_recovery(recovery_run):
    reference = run_libcosim(STOP)
    ours = recovery_run[1:]  # row 0 is the state after initialisation
    assert ours.shape == reference.shape
    for column, name in enumerate(RECORDED, start=1):
        scale = max(np.abs(reference[:, column]).max(), 1e-300)
        # Same FMUs, same Jacobi scheme and time arithmetic (docs/SYSTEMS.md): 1e-12.
        assert np.abs(ours[:, column] - reference[:, column]).max() <= 1e-12 * scale, name


def test_fmpy_simulate_ssp_runs_the_run_in(tmp_path):
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(SSP), stop_time=0.2, step_size=STEP, parameter_set=rig_scenarios.ssd_parameter_set(SSP))
    ours = run_runner(tmp_path, 0.2, with_shake=False)[1:]
    for column, name in enumerate(["rotor.nde.rz", "rotor.nde.ry"], start=1):
        scale = np.abs(ours[:, column]).max()
        assert scale > 5e-4  # the run-in reaches the bearing: the comparison is not of zeros
        # The first contact amplifies rounding (fmpy's loop orders its calls differently): 1e-6.
        assert np.abs(result[name][: len(ours)] - ours[:, column]).max() <= 1e-6 * scale, name


def test_the_shake_starts_persistent_contact_and_the_controller_recovers(recovery_run):
    t = recovery_run[:, 0]
    radius = np.hypot(recovery_run[:, 1], recovery_run[:, 2])
    state, force, attempts = recovery_run[:, 3], recovery_run[:, 4], recovery_run[:, 5]
    recovering = t[np.argmax(state == STATES.index("recovering"))]
    recovered = np.nonzero(state == STATES.index("recovered"))[0]
    assert len(recovered) > 0, f"never recovered: states {sorted(set(state))}"
    t_recovered = t[recovered[0]]
    print(f"recovering from {recovering:.3f} s, recovered at {t_recovered:.3f} s with {force[-1]:.0f} N, attempts {attempts[-1]:.0f}")
    # In contact between the shake and the recovery force (every 0.1 s window reaches the bearing).
    for start in np.arange(0.35, recovering - 0.1, 0.1):
        window = (t > start) & (t <= start + 0.1)
        assert radius[window].max() > CLEARANCE, start
    # Recovered at the first attempt, with a force inside the limit, and then contact-free: the
    # orbit stays below the detection threshold over the last second.
    assert attempts[-1] == 1 and np.all(state[recovered[0]:] == STATES.index("recovered"))
    assert 0 < force[-1] < 1000.0
    assert radius[t > STOP - 1.0].max() < THRESHOLD


# --- The disk system: target/ssp/disk_recovery.ssp (configs/systems/disk_recovery.toml) ---
# 180 rad/s, 0.02 mm of unbalance, 0.38 mm more lost at 0.5 s (thesis 5.2.4, unknown unbalance):
# 0.4 mm gives 648 N against the 535 N contact-free limit, so contact is unavoidable until the
# recovery force cancels enough of the unbalance force.

DISK_SSP = ROOT / "target" / "ssp" / "disk_recovery.ssp"
DISK_STOP = 4.5
DISK_RECORDED = ["rotor.aux.rz", "rotor.aux.ry", "controller.recovery.state", "controller.recovery.force", "controller.recovery.attempts"]
DISK_CLEARANCE, DISK_THRESHOLD = 0.8e-3, 0.75e-3


@pytest.fixture(scope="module")
def disk_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("disk_recovery") / "disk.csv"
    subprocess.run([str(RUNNER), "simulate", str(DISK_SSP), "--stop", str(DISK_STOP), "--out", str(out), "--record", ",".join(DISK_RECORDED),
                    "--change", "0.5:rotor.disk.eps=4e-4"], check=True, capture_output=True)
    return np.loadtxt(out, delimiter=",", skiprows=1)


def test_disk_recovery_in_libcosim_equals_the_runner(disk_run):
    # The mass loss at t = 0.5 s: before step 5000.
    rows, _ = rig_scenarios.run_in_libcosim(DISK_SSP, int(round(DISK_STOP / STEP)), DISK_RECORDED, {5000: [("rotor.disk.eps", 4e-4)]})
    ours = disk_run[1:, 1:]
    assert ours.shape == rows.shape
    for column, name in enumerate(DISK_RECORDED):
        scale = max(np.abs(rows[:, column]).max(), 1e-300)
        assert np.abs(ours[:, column] - rows[:, column]).max() <= 1e-12 * scale, name


def test_disk_recovery_recovers_after_the_mass_loss(disk_run):
    t = disk_run[:, 0]
    radius = np.hypot(disk_run[:, 1], disk_run[:, 2])
    state, force, attempts = disk_run[:, 3], disk_run[:, 4], disk_run[:, 5]
    assert radius[t < 0.5].max() < 0.1e-3  # 0.02 mm of unbalance: a small contact-free orbit
    recovered = np.nonzero(state == STATES.index("recovered"))[0]
    assert len(recovered) > 0, f"never recovered: states {sorted(set(state))}"
    t_recovered = t[recovered[0]]
    recovering = t[np.argmax(state == STATES.index("recovering"))]
    print(f"disk: recovering from {recovering:.3f} s, recovered at {t_recovered:.3f} s with {force[-1]:.0f} N")
    # In contact from the mass loss until the force has grown (every 0.1 s window reaches the bearing).
    for start in np.arange(0.6, recovering, 0.1):
        window = (t > start) & (t <= start + 0.1)
        assert radius[window].max() > DISK_CLEARANCE, start
    assert attempts[-1] == 1 and np.all(state[recovered[0]:] == STATES.index("recovered"))
    # The force that leaves contact cancels most of the 648 N unbalance force, within the limit.
    assert 300.0 < force[-1] < 1000.0
    assert radius[t > DISK_STOP - 1.0].max() < DISK_THRESHOLD


def test_fmpy_simulate_ssp_runs_the_disk_system(tmp_path):
    """fmpy's simulate_ssp, with the SSD's start values and without the mass loss (it takes no
    time-varying inputs), against the project's runner: the disk's run-in from rest with 0.02 mm
    of unbalance, 0.2 s."""
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(DISK_SSP), stop_time=0.2, step_size=STEP, parameter_set=rig_scenarios.ssd_parameter_set(DISK_SSP))
    out = tmp_path / "disk.csv"
    subprocess.run([str(RUNNER), "simulate", str(DISK_SSP), "--stop", "0.2", "--out", str(out), "--record", "rotor.aux.rz,rotor.aux.ry"],
                   check=True, capture_output=True)
    ours = np.loadtxt(out, delimiter=",", skiprows=1)[1:]
    for column, name in enumerate(["rotor.aux.rz", "rotor.aux.ry"], start=1):
        scale = np.abs(ours[:, column]).max()
        assert scale > 1e-6  # the unbalance moved the disk: the comparison is not of zeros
        # No contact, a linear run: the same arithmetic in another order, 1e-9 of the orbit.
        assert np.abs(result[name][: len(ours)] - ours[:, column]).max() <= 1e-9 * scale, name
