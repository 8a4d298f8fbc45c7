"""The thesis rig in closed loop, in libcosim: the rotor FMU (rig_rotor.fmu), two nonlinear
bearing FMUs (amb.fmu, one per bearing) and the PD controller FMU (rig_pd.fmu), wired as on the
rig: sensor displacements -> controller -> coil currents -> bearings -> forces on the rotor.

Scenario (after thesis 3.4, SPEC 11 "Impulse"): the rotor levitated at rest, a force pulse of
0.015 s along z. The thesis applied 400 N through the non-driven-end bearing (node 12); here the
pulse acts at the non-driven end (station nde, node 15), the nearest station whose force input is
free in this wiring, and is 100 N by default: 400 N there would swing the NDE magnet's journal
to 1.19 of its 1.2 mm air gap (the auxiliary bearings that would catch it are not in this loop).
The rotor model has no gravity, so the bearings' gravity current i_g is 0 here and the rotor
floats at the centre.

    .venv/bin/python scripts/simulate_rig.py [--duration 0.5] [--csv target/rig-impulse.csv]

Prints the peak displacements, the residual at the end and the real-time factor (simulated
seconds per wall-clock second, libcosim included). The FMUs come from scripts/build-fmus.
"""

import argparse
import csv
import time
from pathlib import Path

from rotorfmu_scenarios import ROOT

FMUS = ROOT / "target" / "fmu"
STEP_NS = 100_000  # 10 kHz communication; the controller samples at its own 8192 Hz
OUTPUTS = ["nde.rz", "nde.ry", "amb_de.rz", "amb_nde.rz", "s11.rz"]


def wire_rig_by_hand(controller="rig_pd"):
    """The closed loop wired in Python, without the SSP: returns (execution, slave index by
    instance name, variable references by instance and name). The controller instance is "pd"."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=STEP_NS)
    slave = {}
    for name, fmu in [("rotor", "rig_rotor"), ("amb_de", "amb"), ("amb_nde", "amb"), ("pd", controller)]:
        slave[name] = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(FMUS / f"{fmu}.fmu"), instance_name=name))
    refs = {name: {v.name.decode(): v.reference for v in ex.slave_variables(index)} for name, index in slave.items()}

    def connect(a, out, b, inp):
        # libcosim returns its C status: 0 on success.
        assert ex.connect_real_variables(slave[a], refs[a][out], slave[b], refs[b][inp]) == 0, (a, out, b, inp)

    for bearing, sensor in [("amb_de", "s5"), ("amb_nde", "s11")]:
        for axis in ("z", "y"):
            connect("rotor", f"{bearing}.r{axis}", bearing, f"r{axis}")
            connect(bearing, f"F{axis}", "rotor", f"{bearing}.F{axis}")
            connect("rotor", f"{sensor}.r{axis}", "pd", f"{sensor}.r{axis}")
            connect("pd", f"{bearing}.i_{axis}", bearing, f"i_{axis}")
        assert ex.real_initial_value(slave[bearing], refs[bearing]["i_g"], 0.0)
    return ex, slave, refs


def simulate(duration=0.5, pulse=100.0, pulse_length=0.015, record=True):
    """Runs the closed loop; returns (times, rows of OUTPUTS + the four currents, wall seconds)."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    ex, slave, refs = wire_rig_by_hand()
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manipulator)
    currents = [("pd", f"{b}.i_{a}") for b in ("amb_de", "amb_nde") for a in ("z", "y")]

    steps = int(round(duration / (STEP_NS * 1e-9)))
    pulse_steps = int(round(pulse_length / (STEP_NS * 1e-9)))
    times, rows = [], []
    start = time.perf_counter()
    if not record:
        # Benchmark: the pulse, then the rest in one libcosim call (no Python per step).
        manipulator.slave_real_values(slave_index=slave["rotor"], variable_references=[refs["rotor"]["nde.Fz"]], values=[pulse])
        assert ex.step(step_count=pulse_steps)
        manipulator.slave_real_values(slave_index=slave["rotor"], variable_references=[refs["rotor"]["nde.Fz"]], values=[0.0])
        assert ex.step(step_count=steps - pulse_steps)
        wall = time.perf_counter() - start
        final = observer.last_real_values(slave_index=slave["rotor"], variable_references=[refs["rotor"][o] for o in OUTPUTS])
        return [duration], [final], wall
    for k in range(steps):
        if k in (0, pulse_steps):
            force = pulse if k == 0 else 0.0
            manipulator.slave_real_values(slave_index=slave["rotor"], variable_references=[refs["rotor"]["nde.Fz"]], values=[force])
        assert ex.step(step_count=1), f"step {k} failed"
        if record:
            values = observer.last_real_values(slave_index=slave["rotor"], variable_references=[refs["rotor"][o] for o in OUTPUTS])
            values += [observer.last_real_values(slave_index=slave[s], variable_references=[refs[s][v]])[0] for s, v in currents]
            times.append((k + 1) * STEP_NS * 1e-9)
            rows.append(values)
    wall = time.perf_counter() - start
    return times, rows, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--pulse", type=float, default=100.0, help="force of the pulse at nde [N]")
    ap.add_argument("--csv", default=str(ROOT / "target" / "rig-impulse.csv"))
    ap.add_argument("--benchmark", action="store_true", help="no recording: time libcosim alone")
    args = ap.parse_args()
    if args.benchmark:
        _, final, wall = simulate(args.duration, pulse=args.pulse, record=False)
        print(f"rig impulse, PD, libcosim, no recording: {args.duration} s simulated in {wall:.2f} s "
              f"({args.duration / wall:.1f}x real time); nde.rz at the end {final[0][0] * 1e6:.4f} um")
        return
    times, rows, wall = simulate(args.duration, pulse=args.pulse)
    header = OUTPUTS + ["amb_de.i_z", "amb_de.i_y", "amb_nde.i_z", "amb_nde.i_y"]
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time"] + header)
        for t, r in zip(times, rows):
            w.writerow([f"{t:.6f}"] + [f"{v:.9e}" for v in r])
    peak = max(abs(r[0]) for r in rows)
    print(f"rig impulse, PD, libcosim: peak nde.rz {peak * 1e6:.1f} um, at the end {rows[-1][0] * 1e6:.3f} um; "
          f"peak current {max(abs(c) for r in rows for c in r[5:]):.2f} A")
    print(f"{args.duration} s simulated in {wall:.2f} s wall clock ({args.duration / wall:.1f}x real time, "
          f"recording every step); wrote {args.csv}")

