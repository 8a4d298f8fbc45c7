#!/usr/bin/env python3
"""The run-up experiment of thesis 3.4.3 (Fig. 3.16; SPEC 11) with the PD controller: the rig
(target/ssp/rig_pd.ssp in libcosim) with 200 g cm of unbalance on the non-driven-end disk
(disk4.eps = 154 um from t = 0) runs up linearly from 2 to 30 Hz. The thesis calls its run-ups
"slow" and gives no rate; the default here is 1 Hz/s (28 s), slow against the loop's slowest
decay (the PD loop's least damped pole, -13.2 +- 118.9j 1/s at rest on the 40-mode model, has a
time constant of 0.08 s: docs/rig-hinf-hard.json, pd_checks), so the orbit follows
the synchronous steady state closely.

The speed is the rotor FMU's `Omega` input, set before every 0.1 ms step to the ramp's value at
the step's midpoint (libcosim's override manipulator); the unbalance force follows the rotor's
own angle phi = integral of Omega.

Independent check: the synchronous response of the linear PD loop (scripts/rig_scenarios.py,
pd_loop_response: the free rotor's receptances from `rotorfmu frf`, closed by hand with the
sampled PD law, the bearing's low-pass and the co-simulation holds) at each speed of a grid,
m eps Omega^2 |H(Omega)|.

    .venv/bin/python scripts/scenario_runup.py [--start-hz 2] [--stop-hz 30] [--duration 28]
        [--grid-hz 0.5] [--out target/scenario-runup]

Writes runup.csv (per grid speed: simulated and linear orbit radius at s5, s11, amb_nde and the
non-driven end nde), runup.png (amplitude against speed) and prints the peaks.
"""

import argparse
import csv
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import rig_scenarios

REPORTED_STATIONS = ["s11", "amb_nde", "nde"]  # the thesis measured at the NDE magnet and auxiliary bearing
DEFAULT_OUT = rig_scenarios.ROOT / "target" / "scenario-runup"
UNBALANCE_KG_M = rig_scenarios.MASS_LOSS_KG_M  # 200 g cm, as thesis 3.4.3
BIN_HZ = 0.1  # the simulated amplitude: mean orbit radius over speed bins of this width


@dataclass
class RunUp:
    system: str
    start_hz: float
    stop_hz: float
    duration: float
    eccentricity: float
    time: np.ndarray
    speed: np.ndarray  # [rad/s] held over each step
    values: np.ndarray
    status: str
    reason: str
    wall_seconds: float
    contact_force: object = None  # [N] radial force at the node-15 auxiliary bearing per step; None without one

    def radius(self, station):
        c = rig_scenarios.COLUMNS
        return np.hypot(self.values[:, c.index(f"{station}.rz")], self.values[:, c.index(f"{station}.ry")])

    def amplitude(self, station, speeds_hz):
        """Mean orbit radius in a BIN_HZ-wide bin around each speed (the orbit is a circle in
        steady state: isotropic bearings, no gravity); NaN outside the run."""
        hz = self.speed / (2 * math.pi)
        radius = self.radius(station)
        out = np.full(len(speeds_hz), np.nan)
        for i, f in enumerate(speeds_hz):
            in_bin = np.abs(hz - f) <= BIN_HZ / 2
            if in_bin.any():
                out[i] = radius[in_bin].mean()
        return out


def run_runup(system=rig_scenarios.DEFAULT_SYSTEM, start_hz=2.0, stop_hz=30.0, duration=28.0, unbalance=UNBALANCE_KG_M,
              progress=True, opened=None):
    from libcosimpy.CosimManipulator import CosimManipulator

    if opened is None:
        opened = rig_scenarios.open_ssp(system)
    if not 0 <= start_hz < stop_hz or duration <= 0:
        raise ValueError(f"run-up from {start_hz} to {stop_hz} Hz in {duration} s: need 0 <= start < stop and a positive duration")
    manipulator = CosimManipulator.create_override()
    opened.execution.add_manipulator(manipulator=manipulator)
    rotor, refs = opened.index["rotor"], opened.refs["rotor"]
    eccentricity = unbalance / rig_scenarios.disk_mass(rig_scenarios.MASS_LOSS_DISK)
    dt = opened.step_seconds
    steps = int(round(duration / dt))
    rate = 2 * math.pi * (stop_hz - start_hz) / duration  # [rad/s^2]
    speeds = 2 * math.pi * start_hz + rate * (np.arange(steps) + 0.5) * dt  # at each step's midpoint

    def before_step(k):
        if k == 0:
            assert manipulator.slave_real_values(slave_index=rotor, variable_references=[refs[f"{rig_scenarios.MASS_LOSS_DISK}.eps"]],
                                                 values=[eccentricity])
        opened.set_speed(manipulator, speeds[k])  # the rotor's Omega, and an LPV controller's with it

    label = f"{opened.name} run-up {start_hz:g}-{stop_hz:g} Hz" if progress else None
    times, values, status, reason, wall, contact = rig_scenarios.record_steps(opened, steps, before_step, label)
    return RunUp(opened.name, start_hz, stop_hz, duration, eccentricity, times, speeds[: len(times)], values, status, reason, wall,
                 contact)


def linear_amplitudes(speeds_hz, unbalance=UNBALANCE_KG_M, stations=REPORTED_STATIONS):
    """Synchronous orbit radius of the linear PD loop at each speed: m eps Omega^2 |H|, H the
    forward receptance from disk4 at f = Omega / 2 pi and speed Omega. {station: array}."""
    out = {s: np.zeros(len(speeds_hz)) for s in stations}
    for i, f in enumerate(speeds_hz):
        omega = 2 * math.pi * f
        response = rig_scenarios.pd_loop_response(np.array([f]), omega, rig_scenarios.MASS_LOSS_DISK, stations)
        for s in stations:
            out[s][i] = unbalance * omega ** 2 * abs(response[s][0])
    return out


def grid(start_hz, stop_hz, step_hz):
    """The comparison speeds: from the first whole step 1 Hz after the start (the start-up
    transient of the unbalance switched on at t = 0 has died out by then) to the stop."""
    first = math.ceil((start_hz + 1.0) / step_hz) * step_hz
    return np.arange(first, stop_hz - BIN_HZ / 2 + 1e-9, step_hz)


def compare(run, speeds_hz, linear):
    rows = []
    for i, f in enumerate(speeds_hz):
        row = {"speed_hz": f"{f:.3f}", "speed_rad_s": f"{2 * math.pi * f:.2f}"}
        for s in linear:
            simulated = run.amplitude(s, [f])[0]
            row[f"{s}_sim_um"] = f"{simulated * 1e6:.3f}"
            row[f"{s}_linear_um"] = f"{linear[s][i] * 1e6:.3f}"
            row[f"{s}_deviation"] = f"{simulated / linear[s][i] - 1:+.4f}"
        rows.append(row)
    return rows


def plot(run, speeds_hz, linear, path):
    plt = rig_scenarios._pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    hz = run.speed / (2 * math.pi)
    for i, s in enumerate(linear):
        ax.plot(hz * 2 * math.pi, run.radius(s) * 1e6, lw=0.5, color=f"C{i}", label=f"{s}, co-simulation")
        ax.plot(np.asarray(speeds_hz) * 2 * math.pi, linear[s] * 1e6, "o", ms=3, mfc="none", color=f"C{i}", label=f"{s}, linear loop")
    ax.axhline(0.825e3, color="r", ls=":", lw=0.8, label="NDE auxiliary-bearing clearance")
    ax.set_xlabel("Omega [rad/s]")
    ax.set_ylabel("orbit radius [um]")
    ax.set_title(f"PD run-up {run.start_hz:g}-{run.stop_hz:g} Hz in {run.duration:g} s, 200 g cm on disk4", fontsize=10)
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


def peak(speeds_hz, amplitudes):
    """(speed, amplitude) of the largest amplitude on an even grid, refined by the parabola
    through it and its two neighbours (a resonance peak is smooth at this spacing)."""
    i = int(np.nanargmax(amplitudes))
    if 0 < i < len(amplitudes) - 1 and np.all(np.isfinite(amplitudes[i - 1:i + 2])):
        a, b, c = amplitudes[i - 1:i + 2]
        shift = 0.5 * (a - c) / (a - 2 * b + c)  # in grid steps, within (-0.5, 0.5) at a maximum
        step = speeds_hz[1] - speeds_hz[0]
        return float(speeds_hz[i] + shift * step), float(b - 0.25 * (a - c) * shift)
    return float(speeds_hz[i]), float(amplitudes[i])


def simulated_peak(run, station):
    """The run's peak on bins of BIN_HZ (every bin of the run), refined as peak() does."""
    hz = run.speed / (2 * math.pi)
    bins = np.arange(hz[0] + BIN_HZ, hz[-1] - BIN_HZ / 2, BIN_HZ)
    return peak(bins, run.amplitude(station, bins))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--start-hz", type=float, default=2.0, help="(default: %(default)s)")
    ap.add_argument("--stop-hz", type=float, default=30.0, help="(default: %(default)s)")
    ap.add_argument("--duration", type=float, default=28.0, help="length of the ramp [s] (default: %(default)s, 1 Hz/s)")
    ap.add_argument("--grid-hz", type=float, default=0.5, help="spacing of the linear comparison [Hz] (default: %(default)s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run = run_runup(start_hz=args.start_hz, stop_hz=args.stop_hz, duration=args.duration, progress=not args.no_progress)
    print(f"output folder: {out}")
    if run.status != "ok":
        print(f"UNSTABLE: {run.reason}")
        return 1
    speeds = grid(args.start_hz, args.stop_hz, args.grid_hz)
    linear = linear_amplitudes(speeds)
    rows = compare(run, speeds, linear)
    with open(out / "runup.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(run, speeds, linear, out / "runup.png")
    print(f"{run.duration:g} s simulated in {run.wall_seconds:.1f} s wall clock; "
          f"{rig_scenarios.contact_summary(run.time, run.contact_force)}")
    for s in linear:
        sim_f, sim_a = simulated_peak(run, s)
        lin_f, lin_a = peak(speeds, linear[s])
        worst = max(abs(float(r[f"{s}_deviation"])) for r in rows)
        print(f"  {s:>7}: peak {sim_a * 1e6:.1f} um at {sim_f * 2 * math.pi:.1f} rad/s (linear loop {lin_a * 1e6:.1f} um at "
              f"{lin_f * 2 * math.pi:.1f} rad/s); largest deviation from the linear loop {worst:.1%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
