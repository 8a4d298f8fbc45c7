"""Writes FMI cross-check reference data for the default FMUs with fmpy, for `rotorfmu verify --ref`
and tests/test_regression.py: per FMU <Model>_in.csv (inputs), <Model>_ref.opt (StartTime, StopTime,
StepSize, RelTol) and <Model>_ref.csv (fmpy's simulate_fmu result with those inputs).

    .venv/bin/python scripts/make_reference.py --all            # every scenario of SCENARIOS
    .venv/bin/python scripts/make_reference.py --name rig_pd    # one of them
        [--fmu-dir target/fmu] [--out-dir tests/regression]

Each scenario (the SCENARIOS table below) runs target/fmu/<name>.fmu and writes
tests/regression/<name>/. What each one exercises: tests/regression/README.md. Regenerate only
when the FMU's behaviour is meant to change; the committed data is the regression reference.

The amb scenario is the original one of this script, unchanged (tests/test_verify.py checks it bit
for bit): 20 ms at the 8192 Hz DefaultExperiment step, a 1 A step of i_z at 5 ms (a time event:
the repeated time row), a ramp of i_y to -0.5 A between 10 and 15 ms (interpolated by fmpy at
every communication point) and a displacement rz of 0.1 mm from 12 ms, so every input path and
both outputs move.
"""

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv

from rotorfmu_scenarios import ROOT

REL_TOL = 1e-6
CONTROLLER_STEP = 1.0 / 8192.0   # the controllers' sample rate: one sample per communication step
ROTOR_STEP = 1.0 / 2048.0        # coarser than the 8192 Hz default: the rotor step is exact for held inputs


def table(names, rows):
    """Input table: rows of (time, *values); a repeated time is a time event (value before, after)."""
    return np.array(rows, dtype=[(n, np.float64) for n in ["time", *names]])


def events_table(names, initial, events, stop_time):
    """Piecewise-constant inputs: initial values, then (time, input, value) events, sorted by
    time, each a repeated time row (before, after); held to stop_time. Events at or past
    stop_time are left out."""
    values = dict(initial)
    rows = [(0.0, *(values[n] for n in names))]
    for t, name, value in sorted(events, key=lambda e: e[0]):
        if t >= stop_time:
            continue
        rows.append((t, *(values[n] for n in names)))
        values[name] = value
        rows.append((t, *(values[n] for n in names)))
    rows.append((stop_time, *(values[n] for n in names)))
    return table(names, rows)


def sampled(names, times, functions):
    """Input table sampled from functions of time (fmpy interpolates linearly between the rows)."""
    return table(names, [(t, *(f(t) for f in functions)) for t in times])


def smooth_step(t0, rise, height):
    """0 before t0, height after t0 + rise, a linear ramp between."""
    return lambda t: height * min(max((t - t0) / rise, 0.0), 1.0)


def amb_inputs():
    rows = [
        # time, i_z, i_y, rz, ry
        (0.0, 0.0, 0.0, 0.0, 0.0),
        (0.005, 0.0, 0.0, 0.0, 0.0),
        (0.005, 1.0, 0.0, 0.0, 0.0),
        (0.010, 1.0, 0.0, 0.0, 0.0),
        (0.012, 1.0, -0.2, 0.0, 0.0),
        (0.012, 1.0, -0.2, 1e-4, 0.0),
        (0.015, 1.0, -0.5, 1e-4, 0.0),
        (0.020, 1.0, -0.5, 1e-4, 0.0),
    ]
    return table(["i_z", "i_y", "rz", "ry"], rows)


def contact_inputs(clearance):
    """The journal on a polygonal path into the ring and out again, velocities the matching
    slopes (a time event at each corner), so the penetration rate acts in the damping term:
    approach to 50 um short of the clearance at 4 ms, press in to 40 um beyond it in z at 8 ms,
    slide along -y to 300 um at 14 ms (the contact angle turns, the penetration grows), withdraw
    to 150 um inside the clearance at 20 ms (contact lost on the way). Omega 150 rad/s, reversed
    to -150 rad/s at 11 ms while in contact (the friction force changes sign)."""
    corners = [  # time, rz, ry
        (0.0, 0.0, 0.0),
        (0.004, clearance - 50e-6, 0.0),
        (0.008, clearance + 40e-6, 0.0),
        (0.014, clearance + 40e-6, -300e-6),
        (0.020, clearance - 150e-6, -300e-6),
    ]
    rows = []
    for (t0, z0, y0), (t1, z1, y1) in zip(corners, corners[1:]):
        vz, vy = (z1 - z0) / (t1 - t0), (y1 - y0) / (t1 - t0)
        rows += [(t0, z0, y0, vz, vy), (t1, z1, y1, vz, vy)]   # t1 repeats at the next segment: an event
    reversal = 0.011
    rows = [(t, z, y, vz, vy, 150.0 if t < reversal else -150.0) for t, z, y, vz, vy in rows]
    i = next(k for k, row in enumerate(rows) if row[0] > reversal)   # inside the slide segment
    t0, z0, y0, vz, vy, _ = rows[i - 1]
    at = (reversal, z0 + vz * (reversal - t0), y0 + vy * (reversal - t0), vz, vy)
    rows[i:i] = [(*at, 150.0), (*at, -150.0)]
    return table(["rz", "ry", "vz", "vy", "Omega"], rows)


def controller_inputs():
    """Sensor displacements, each axis differently so the four channels can be told apart:
    s5.rz a 20 um step at 2 ms, s5.ry a 10 um sine at 150 Hz, s11.rz a -15 um step at 12 ms,
    s11.ry a 5 um sine at 60 Hz starting at 6 ms. The steps rise over 1 ms: a jump would give a
    derivative kick many times the rest of the signal, and the band (10 % of a signal's range)
    would then hide everything else. Sampled at the controller rate."""
    times = np.arange(0, 241) * CONTROLLER_STEP   # to 29.3 ms, past the 25 ms stop time
    return sampled(["s5.rz", "s5.ry", "s11.rz", "s11.ry"], times, [
        smooth_step(2e-3, 1e-3, 20e-6),
        lambda t: 10e-6 * np.sin(2 * np.pi * 150 * t),
        smooth_step(12e-3, 1e-3, -15e-6),
        lambda t: 5e-6 * np.sin(2 * np.pi * 60 * (t - 6e-3)) if t >= 6e-3 else 0.0,
    ])


def hinf_controller_inputs():
    """controller_inputs on the inner sensors, plus the rotor-end sensor planes the H-infinity
    controllers also read (docs/CONTROL.md, eight signals): coupling.rz an 8 um step at 4 ms,
    coupling.ry a 6 um sine at 40 Hz, nde.rz a -12 um step at 16 ms, nde.ry a 4 um sine at
    250 Hz from 8 ms (1 ms rises, as above)."""
    times = np.arange(0, 241) * CONTROLLER_STEP
    return sampled(["coupling.rz", "coupling.ry", "s5.rz", "s5.ry", "s11.rz", "s11.ry", "nde.rz", "nde.ry"], times, [
        smooth_step(4e-3, 1e-3, 8e-6),
        lambda t: 6e-6 * np.sin(2 * np.pi * 40 * t),
        smooth_step(2e-3, 1e-3, 20e-6),
        lambda t: 10e-6 * np.sin(2 * np.pi * 150 * t),
        smooth_step(12e-3, 1e-3, -15e-6),
        lambda t: 5e-6 * np.sin(2 * np.pi * 60 * (t - 6e-3)) if t >= 6e-3 else 0.0,
        smooth_step(16e-3, 1e-3, -12e-6),
        lambda t: 4e-6 * np.sin(2 * np.pi * 250 * (t - 8e-3)) if t >= 8e-3 else 0.0,
    ])


LPV_SPEEDS = (0.0, 628.0)  # configs/rig-lpv-hard.toml, [model.lpv] speeds: the vertices


def lpv_controller_inputs(base=None):
    """controller_inputs, plus the scheduling input Omega: at the 0 rad/s vertex until 4 ms, a
    ramp across the whole scheduling range to the 628 rad/s vertex by 14 ms, held to 19 ms, and a
    step back to 314 rad/s (the middle, theta = 0) at 19 ms. The sensor signals are unchanged, so
    what differs from rig_hinf_hard's reference is the controller and its schedule: the vertex
    controllers alone, their convex combination along the ramp, and a jump of the combination.
    `base`: the sensor signals (controller_inputs; hinf_controller_inputs for the eight-signal
    LPV designs)."""
    inputs = (base or controller_inputs)()
    low, high = LPV_SPEEDS
    ramp = [min(max((t - 4e-3) / 10e-3, 0.0), 1.0) for t in inputs["time"]]
    omega = np.array([low + (high - low) * r for r in ramp])
    rows = [(t, *(inputs[n][i] for n in inputs.dtype.names[1:]), omega[i]) for i, t in enumerate(inputs["time"])]
    # The step at 19 ms: a repeated time row (value before, after), between two sample rows.
    step_time = 19e-3
    at = int(np.searchsorted(inputs["time"], step_time))
    before = rows[at - 1]
    after_values = [float(np.interp(step_time, inputs["time"], inputs[n])) for n in inputs.dtype.names[1:]]
    stepped = [(step_time, *after_values, high), (step_time, *after_values, 0.5 * (low + high))]
    rows = rows[:at] + stepped + [(r[0], *r[1:-1], 0.5 * (low + high)) for r in rows[at:]]
    assert before[0] < step_time
    return table([*inputs.dtype.names[1:], "Omega"], rows)


def rig_rotor_inputs(force, until):
    """The free rig (no bearings, no gravity in the rotor FMU) at 151 rad/s, the H-infinity design
    speed: a force of `force` N on nde.Fz from 10 ms to `until` (time events), a force on
    amb_de.Fy from 20 ms, a mass loss on disk4 (eps 0 -> 0.1 mm at 40 ms, phase 0.5 rad), and a
    speed step to 160 rad/s at 70 ms (new exact matrices, the one-step angular acceleration)."""
    names = ["Omega", "disk4.eps", "disk4.eps_phase", "nde.Fz", "amb_de.Fy"]
    events = [  # (time, input, value after)
        (0.010, "nde.Fz", force), (until, "nde.Fz", 0.0), (0.020, "amb_de.Fy", -20.0),
        (0.040, "disk4.eps", 1e-4), (0.070, "Omega", 160.0)]
    return events_table(names, {"Omega": 151.0, "disk4.eps": 0.0, "disk4.eps_phase": 0.5, "nde.Fz": 0.0, "amb_de.Fy": 0.0},
                        events, 0.1)


def disk_rotor_inputs(eps_loss):
    """The disk system (50 kg on 1 MN/m, 22.5 Hz) at 180 rad/s: a 2 kN force pulse on disk.Fz from
    5 to 7 ms, a mass loss (disk.eps 0 -> eps_loss at 30 ms), a 0.1 mm housing step base.rz at
    90 ms (the direct feedthrough of the relative outputs) with base.vz zero, and aux.Fy -200 N
    from 110 ms."""
    names = ["Omega", "disk.eps", "disk.Fz", "aux.Fy", "base.rz"]
    events = [(0.005, "disk.Fz", 2000.0), (0.007, "disk.Fz", 0.0), (0.030, "disk.eps", eps_loss),
              (0.090, "base.rz", 1e-4), (0.110, "aux.Fy", -200.0)]
    return events_table(names, {"Omega": 180.0, "disk.eps": 0.0, "disk.Fz": 0.0, "aux.Fy": 0.0, "base.rz": 0.0}, events, 0.15)


def disk_contact_inputs():
    """The disk system with its 0.8 mm auxiliary bearing at 180 rad/s: a 5 kN force on disk.Fz
    from 5 ms (six times the 0.8 kN that takes the 1 MN/m suspension to the clearance: impacts
    settling into contact with friction) and a mass loss of 1 mm at 60 ms (three times the
    0.33 mm that reaches the clearance in steady state on its own). In contact over about 40 %
    of the run: a contact force nonzero in fewer than 10 % of the samples could never fail the
    band rule (more than 10 % outliers)."""
    names = ["Omega", "disk.eps", "disk.Fz"]
    events = [(0.005, "disk.Fz", 5000.0), (0.060, "disk.eps", 1e-3)]
    return events_table(names, {"Omega": 180.0, "disk.eps": 0.0, "disk.Fz": 0.0}, events, 0.15)


# The recovery controllers' synthetic contact mode (recovery_inputs). The state machine's timing
# (docs/RECOVERY.md): windows of 512 samples at 2048 Hz, [0.375 k, 0.375 k + 0.25) s, each
# evaluated at its end; nothing is sampled in the gaps, where the synthetic orbit changes.
RECOVERY_STEP = 1.0 / 2048.0     # one recovery sample per communication step (docs/RECOVERY.md: h <= 1/2048 s)
RECOVERY_STOP = 1.875            # window 5 ends at 1.75 s: recovered; then 0.125 s of the held force (whole steps)
CONTACT_PHASES = (0.6, 2.6)      # rotating-frame contact point [rad], before and after 0.6875 s
CONTACT_JUMP = 0.6875            # the middle of the gap after window 2 (0.625 .. 0.75 s)
CONTACT_END = 1.4375             # the middle of the gap after window 4 (1.375 .. 1.5 s)


def recovery_orbit(t, omega):
    """(rz, ry, phi) at time t of a synthetic periodic contact mode seen by a recovery controller
    (a controller FMU alone sees only its inputs; no rotor, no closed loop). In the rotating frame
    w = (rz + j ry) e^{-j phi}, phi = omega t, the journal bounces against the bearing at a fixed
    contact point: |w| = 0.70 mm + 0.08 mm cos(2 pi 13 Hz t), above s_t = 0.75 mm for 28 % of
    the samples (a bounce, not a rub: rub_fraction is 0.9), at the angle CONTACT_PHASES +
    0.15 rad sin(2 pi 3.1 Hz t) (a spread sigma of about 0.1 rad, below sigma_max = 0.5). The
    contact point jumps by 2 rad (> 90 deg) at CONTACT_JUMP, as when a force of the wrong phase
    drives it round the bearing; from CONTACT_END the orbit is contact free (0.35 mm + 0.03 mm
    cos). What the state machine makes of it (docs/RECOVERY.md), by window end: 0.25 s detecting;
    0.625 s phase spread accepted, recovering, attempt 1, the force ramps 25 N per 0.1 s; 1.0 s the
    contact point moved by 2 rad: the force is removed, detecting; 1.375 s recovering, attempt 2,
    a new ramp at the new contact point; 1.75 s no contact in the window: recovered, force held."""
    if t < CONTACT_END:
        radius = 0.70e-3 + 0.08e-3 * np.cos(2 * np.pi * 13.0 * t)
    else:
        radius = 0.35e-3 + 0.03e-3 * np.cos(2 * np.pi * 13.0 * t)
    angle = (CONTACT_PHASES[0] if t < CONTACT_JUMP else CONTACT_PHASES[1]) + 0.15 * np.sin(2 * np.pi * 3.1 * t)
    phi = omega * t
    return radius * np.cos(phi + angle), radius * np.sin(phi + angle), phi


def recovery_inputs(sensor, omega):
    """The recovery sensor's station-frame rz, ry (axis_angle 0) and the rotor angle phi
    (continuous, omega t) of recovery_orbit, a row at every communication point (fmpy interpolates
    linearly between rows, which would cut the chord of the orbit) to past the stop time. Other
    inputs (the rig's s5, s11) stay 0: the PD part is covered by rig_pd's reference, and the
    amb_nde currents are then the recovery offset F_r / k_i alone."""
    times = np.arange(0, int(round(RECOVERY_STOP / RECOVERY_STEP)) + 2) * RECOVERY_STEP
    return table([f"{sensor}.rz", f"{sensor}.ry", "phi"], [(t, *recovery_orbit(t, omega)) for t in times])


RECOVERY_STATUS = ["recovery.state", "recovery.attempts", "recovery.force", "recovery.force_phase",
                   "recovery.contact_phase", "recovery.sigma"]


@dataclass
class Scenario:
    inputs: Callable[[], np.ndarray]
    stop_time: float
    step_size: Optional[float] = None     # None: the DefaultExperiment step
    outputs: Optional[list] = None        # None: every output


def rz_ry(*stations):
    return [f"{s}.{c}" for s in stations for c in ("rz", "ry")]


RIG_OUTPUTS = rz_ry("coupling", "amb_de", "s5", "s11", "amb_nde", "nde", "disk1", "disk4") + ["nde.vz", "nde.vy", "phi"]
CONTACT_CLEARANCE = {"contact": 0.825e-3, "contact_disk": 0.8e-3}   # configs/contact-rig-nde.toml, contact-disk.toml

SCENARIOS = {
    "amb": Scenario(amb_inputs, 0.02),
    "contact": Scenario(lambda: contact_inputs(CONTACT_CLEARANCE["contact"]), 0.02, 1e-4),
    "contact_disk": Scenario(lambda: contact_inputs(CONTACT_CLEARANCE["contact_disk"]), 0.02, 1e-4),
    "rig_pd": Scenario(controller_inputs, 0.025, CONTROLLER_STEP),
    "rig_hinf_hard": Scenario(hinf_controller_inputs, 0.025, CONTROLLER_STEP),
    "rig_hinf_soft": Scenario(hinf_controller_inputs, 0.025, CONTROLLER_STEP),
    "rig_hinf_hard_0": Scenario(hinf_controller_inputs, 0.025, CONTROLLER_STEP),
    "rig_hinf_soft_0": Scenario(hinf_controller_inputs, 0.025, CONTROLLER_STEP),
    # The first reading's designs on the inner sensors (configs/rig-hinf-*-static.toml).
    "rig_hinf_hard_static": Scenario(controller_inputs, 0.025, CONTROLLER_STEP),
    "rig_hinf_soft_static": Scenario(controller_inputs, 0.025, CONTROLLER_STEP),
    # The LPV controller (configs/rig-lpv-hard.toml) with its schedule Omega moving: lpv_controller_inputs.
    "rig_lpv": Scenario(lpv_controller_inputs, 0.025, CONTROLLER_STEP),
    # The eight-signal LPV designs (configs/rig-lpv8-*.toml): all eight sensor signals and Omega.
    "rig_lpv8_hard": Scenario(lambda: lpv_controller_inputs(hinf_controller_inputs), 0.025, CONTROLLER_STEP),
    "rig_lpv8_soft": Scenario(lambda: lpv_controller_inputs(hinf_controller_inputs), 0.025, CONTROLLER_STEP),
    # rig_rotor: a 100 N pulse of 2 ms; rig_contact_rotor: 2 kN held, pressing nde into its
    # 0.825 mm ring from 15 ms on (the free rotor has nothing else to hold it): repeated contact.
    "rig_rotor": Scenario(lambda: rig_rotor_inputs(100.0, 0.012), 0.1, ROTOR_STEP, RIG_OUTPUTS),
    "rig_contact_rotor": Scenario(lambda: rig_rotor_inputs(2000.0, 1.0), 0.1, ROTOR_STEP,
                                  RIG_OUTPUTS + ["nde.Fcz", "nde.Fcy", "nde.Fr", "nde.in_contact"]),
    "disk_rotor": Scenario(lambda: disk_rotor_inputs(1e-4), 0.15, ROTOR_STEP),
    "disk_contact_rotor": Scenario(disk_contact_inputs, 0.15, ROTOR_STEP),
    # The recovery controllers (docs/RECOVERY.md) at their design speeds; the rig's amb_de
    # currents are left out (their sensor s5 is not driven: constant 0).
    "disk_recovery": Scenario(lambda: recovery_inputs("aux", 180.0), RECOVERY_STOP, RECOVERY_STEP),
    "disk_recovery_300": Scenario(lambda: recovery_inputs("aux", 300.0), RECOVERY_STOP, RECOVERY_STEP),
    "rig_recovery": Scenario(lambda: recovery_inputs("nde", 151.0), RECOVERY_STOP, RECOVERY_STEP,
                             ["amb_nde.i_z", "amb_nde.i_y"] + RECOVERY_STATUS),
    "rig_recovery_226": Scenario(lambda: recovery_inputs("nde", 226.0), RECOVERY_STOP, RECOVERY_STEP,
                                 ["amb_nde.i_z", "amb_nde.i_y"] + RECOVERY_STATUS),
}


def write_reference(name, fmu, out):
    scenario = SCENARIOS[name]
    md = read_model_description(str(fmu))
    model = md.coSimulation.modelIdentifier
    step_size = scenario.step_size if scenario.step_size is not None else float(md.defaultExperiment.stepSize)
    outputs = scenario.outputs or [v.name for v in md.modelVariables if v.causality == "output"]
    inputs = scenario.inputs()

    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=scenario.stop_time, output_interval=step_size,
                          input=inputs, output=outputs, relative_tolerance=REL_TOL)
    # Booleans as 0/1: fmpy's read_csv (and the cross-check layout) expects numbers, not True/False.
    if any(result.dtype[n] == np.bool_ for n in result.dtype.names):
        result = result.astype([(n, np.float64) for n in result.dtype.names])
    out.mkdir(parents=True, exist_ok=True)
    write_csv(str(out / f"{model}_in.csv"), inputs)
    write_csv(str(out / f"{model}_ref.csv"), result)
    (out / f"{model}_ref.opt").write_text(
        f"StartTime, 0.0\nStopTime, {scenario.stop_time!r}\nStepSize, {step_size!r}\nRelTol, {REL_TOL!r}\n")
    print(f"wrote {out}/{model}_{{in,ref}}.csv, {model}_ref.opt: {len(result)} rows of {', '.join(outputs)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--all", action="store_true", help="every scenario")
    which.add_argument("--name", choices=sorted(SCENARIOS), help="one FMU's scenario")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    parser.add_argument("--out-dir", type=Path, default=ROOT / "tests" / "regression")
    args = parser.parse_args()
    for name in (sorted(SCENARIOS) if args.all else [args.name]):
        write_reference(name, args.fmu_dir / f"{name}.fmu", args.out_dir / name)

