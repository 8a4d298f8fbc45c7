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

Independent check: the synchronous response of the linear PD loop (rig_scenarios.pd_loop_response:
the free rotor's receptances from `rotorfmu frf`, closed by hand with the
sampled PD law, the bearing's low-pass and the co-simulation holds) at each speed of a grid,
m eps Omega^2 |H(Omega)|.

The same run-up under the H-infinity controllers (thesis 3.7.2, Fig. 3.28): `--system rig_lpv`
(the hard gain-scheduled design, its controller FMU scheduled on its own Omega input, set with the
rotor's at every step: rig_scenarios.OpenedSystem.set_speed) or `--system rig_hinf_hard` (the
hard LTI design for 151 rad/s, stable on the linear model only in 111-193 rad/s). Their linear
check is the same synchronous response with the controller's sampled law, K(e^{j w T_s}) from its
Phi, Gamma, C, D at each grid speed (for the LPV design the combination of the discretised
vertices at that speed), read from the description inside the SSP's controller FMU
(rig_scenarios.sampled_law, law_loop_response); the H-infinity laws couple the axes, so the
orbit is an ellipse and the amplitude its mean radius over a revolution.

    .venv/bin/python scripts/scenario_runup.py [--system rig_pd] [--systems rig_pd,rig_lpv]
        [--start-hz 2] [--stop-hz 30] [--duration 28] [--unbalance-gcm 200] [--grid-hz 0.5]
        [--out target/scenario-runup]

Writes runup.csv (per grid speed: simulated and linear orbit radius at s11, amb_nde and the
non-driven end nde; with --systems one block of rows per system, a `system` column first),
runup.png (amplitude against speed) and prints the peaks. A run that leaves the air gap stops
there ("unstable", rig_scenarios.record_steps): the script prints the time and speed, keeps the
rows up to that speed, and returns 1.
"""

import argparse
import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import rig_scenarios

# The names --system takes (target/ssp/<name>.ssp): PD, the LPV design, the eight-signal LTI
# designs of 151 rad/s and the first reading's (inner sensors only; docs/CONTROL.md).
SYSTEMS = ("rig_pd", "rig_lpv", "rig_hinf_hard", "rig_hinf_soft", "rig_hinf_hard_static")
TITLES = {"rig_pd": "PD", "rig_lpv": "LPV H-infinity (hard)", "rig_hinf_hard": "LTI H-infinity (hard, 151 rad/s)",
          "rig_hinf_soft": "LTI H-infinity (soft, 151 rad/s)", "rig_hinf_hard_static": "LTI H-infinity (hard, first reading, 151 rad/s)"}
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


def system_path(system):
    """target/ssp/<name>.ssp for a name of SYSTEMS, else the path as given."""
    return rig_scenarios.SSP_DIR / f"{system}.ssp" if system in SYSTEMS else Path(system)


def linear_amplitudes(speeds_hz, unbalance=UNBALANCE_KG_M, stations=REPORTED_STATIONS, description=None):
    """Synchronous orbit radius of the linear loop at each speed. Without `description`, the PD
    loop: m eps Omega^2 |H|, H the forward receptance from disk4 at f = Omega / 2 pi and speed
    Omega (pd_loop_response). With a controller description (parsed toml), the loop closed with
    its sampled law at that speed (rig_scenarios.sampled_law, law_loop_response): m eps Omega^2
    times the mean radius of the orbit per newton. {station: array}."""
    out = {s: np.zeros(len(speeds_hz)) for s in stations}
    for i, f in enumerate(speeds_hz):
        omega = 2 * math.pi * f
        if description is None:
            response = rig_scenarios.pd_loop_response(np.array([f]), omega, rig_scenarios.MASS_LOSS_DISK, stations)
            for s in stations:
                out[s][i] = unbalance * omega ** 2 * abs(response[s][0])
        else:
            law = rig_scenarios.sampled_law(description, omega)
            response = rig_scenarios.law_loop_response(np.array([f]), omega, rig_scenarios.MASS_LOSS_DISK, stations, law)
            for s in stations:
                out[s][i] = unbalance * omega ** 2 * rig_scenarios.mean_orbit_radius(*response[s])[0]
    return out


def system_linear_amplitudes(system, speeds_hz, unbalance=UNBALANCE_KG_M, stations=REPORTED_STATIONS):
    """linear_amplitudes for a system of SYSTEMS (or an SSP path): the PD reference for rig_pd (as
    before), else the sampled law of the controller description inside the SSP's controller FMU."""
    if Path(system).stem == "rig_pd" or system == "rig_pd":
        return linear_amplitudes(speeds_hz, unbalance, stations)
    _, description = rig_scenarios.controller_description_in_ssp(system_path(system))
    return linear_amplitudes(speeds_hz, unbalance, stations, description)


def grid(start_hz, stop_hz, step_hz):
    """The comparison speeds: from the first whole step 1 Hz after the start (the start-up
    transient of the unbalance switched on at t = 0 has died out by then) to the stop."""
    first = math.ceil((start_hz + 1.0) / step_hz) * step_hz
    return np.arange(first, stop_hz - BIN_HZ / 2 + 1e-9, step_hz)


# The linear model's stable band of an LTI design (its design report, `stability_onset`); outside
# it the linear loop has no steady synchronous response to compare with (NaN in the table).
STABLE_BAND_REPORTS = {name: rig_scenarios.ROOT / "docs" / f"{name.replace('_', '-')}.json"
                       for name in ("rig_hinf_hard", "rig_hinf_soft", "rig_hinf_hard_static")}


def mask_outside_stable_band(system, speeds_hz, linear):
    """NaN in `linear` at the speeds outside the system's linear stable band (LTI designs only)."""
    report = STABLE_BAND_REPORTS.get(Path(str(system)).stem)
    if report is None:
        return linear
    import json

    band = json.loads(report.read_text())["stability_onset"]
    omega = 2 * math.pi * np.asarray(speeds_hz)
    # No onset on a side: the check speeds found the loop stable there (an eight-signal design).
    outside = (omega < band.get("below_design_speed_rad_s", -math.inf)) | (omega > band.get("above_design_speed_rad_s", math.inf))
    return {s: np.where(outside, np.nan, a) for s, a in linear.items()}


def compare(run, speeds_hz, linear, system=None):
    rows = []
    for i, f in enumerate(speeds_hz):
        row = {} if system is None else {"system": system}
        row.update({"speed_hz": f"{f:.3f}", "speed_rad_s": f"{2 * math.pi * f:.2f}"})
        for s in linear:
            simulated = run.amplitude(s, [f])[0]
            row[f"{s}_sim_um"] = f"{simulated * 1e6:.3f}"
            row[f"{s}_linear_um"] = f"{linear[s][i] * 1e6:.3f}"
            row[f"{s}_deviation"] = f"{simulated / linear[s][i] - 1:+.4f}"
        rows.append(row)
    return rows


def plot_systems(results, path):
    """Orbit radius against speed at the NDE auxiliary bearing (nde) and magnet (amb_nde), one
    panel each, every run's co-simulation (line) and its linear loop (markers): Fig. 3.28's layout."""
    plt = rig_scenarios._pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True)
    for ax, station in zip(axes, ("nde", "amb_nde")):
        for i, (run, speeds_hz, linear) in enumerate(results):
            label = TITLES.get(run.system, run.system)
            ax.plot(run.speed, run.radius(station) * 1e6, lw=0.5, color=f"C{i}", label=f"{label}, co-simulation"
                    + ("" if run.status == "ok" else f" (unstable, stopped at {run.speed[-1]:.0f} rad/s)"))
            ax.plot(np.asarray(speeds_hz) * 2 * math.pi, linear[station] * 1e6, "o", ms=3, mfc="none", color=f"C{i}",
                    label=f"{label}, linear loop")
        reached = max((np.nanmax(run.radius(station)) for run, _, _ in results if len(run.time)), default=0.0)
        if station == rig_scenarios.AUX_BEARING and reached > 0.4 * rig_scenarios.AUX_CLEARANCE:  # else it flattens the curves
            ax.axhline(rig_scenarios.AUX_CLEARANCE * 1e6, color="r", ls=":", lw=0.8, label="auxiliary-bearing clearance")
        if any(run.status != "ok" for run, _, _ in results):
            ax.set_yscale("log")  # a diverging run spans decades
            ax.set_ylim(bottom=0.1)  # [um] below it only the unbalance's first revolutions
        ax.set_xlabel("Omega [rad/s]")
        ax.set_ylabel("orbit radius [um]")
        unbalance_gcm = results[0][0].eccentricity * rig_scenarios.disk_mass(rig_scenarios.MASS_LOSS_DISK) * 1e5
        ax.set_title(f"{station}: {unbalance_gcm:.0f} g cm on disk4, {results[0][0].start_hz:g}-{results[0][0].stop_hz:g} Hz "
                     f"in {results[0][0].duration:g} s", fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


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
    unbalance_gcm = run.eccentricity * rig_scenarios.disk_mass(rig_scenarios.MASS_LOSS_DISK) * 1e5
    ax.set_title(f"{TITLES.get(run.system, run.system).split(' (')[0]} run-up {run.start_hz:g}-{run.stop_hz:g} Hz in {run.duration:g} s, "
                 f"{unbalance_gcm:.0f} g cm on disk4", fontsize=10)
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


def stop_speed(run):
    """[rad/s] the speed of the last step the run completed."""
    return float(run.speed[-1]) if len(run.speed) else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--system", default="rig_pd", help=f"one of {', '.join(SYSTEMS)} or an SSP path (default: %(default)s)")
    ap.add_argument("--systems", help="comma-separated systems run one after another into one CSV and plot (overrides --system)")
    ap.add_argument("--start-hz", type=float, default=2.0, help="(default: %(default)s)")
    ap.add_argument("--stop-hz", type=float, default=30.0, help="(default: %(default)s)")
    ap.add_argument("--duration", type=float, default=28.0, help="length of the ramp [s] (default: %(default)s, 1 Hz/s)")
    ap.add_argument("--grid-hz", type=float, default=0.5, help="spacing of the linear comparison [Hz] (default: %(default)s)")
    ap.add_argument("--unbalance-gcm", type=float, default=UNBALANCE_KG_M * 1e5,
                    help="unbalance on disk4 [g cm] (default: %(default)g, thesis 3.4.3)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    systems = [s.strip() for s in args.systems.split(",") if s.strip()] if args.systems else [args.system]
    for system in systems:
        if not system_path(system).is_file():
            ap.error(f"--system {system}: no SSP archive {system_path(system)} (scripts/build-fmus writes target/ssp/)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"output folder: {out}")
    results, rows, failed = [], [], False
    for system in systems:
        unbalance = args.unbalance_gcm * 1e-5  # [kg m]: 1 g cm = 1e-3 kg x 1e-2 m
        run = run_runup(system_path(system), start_hz=args.start_hz, stop_hz=args.stop_hz, duration=args.duration,
                        unbalance=unbalance, progress=not args.no_progress)
        speeds = grid(args.start_hz, args.stop_hz, args.grid_hz)
        if run.status != "ok":
            failed = True
            print(f"{run.system}: UNSTABLE: {run.reason}; the ramp was at {stop_speed(run):.1f} rad/s "
                  f"({stop_speed(run) / (2 * math.pi):.2f} Hz) after {run.time[-1] if len(run.time) else 0:.3f} s")
            speeds = speeds[speeds * 2 * math.pi <= stop_speed(run) - math.pi * BIN_HZ]  # the bins the run completed
            if len(speeds) == 0:
                results.append((run, speeds, {s: np.zeros(0) for s in REPORTED_STATIONS}))
                continue
        linear = mask_outside_stable_band(system, speeds, system_linear_amplitudes(system, speeds, unbalance))
        rows += compare(run, speeds, linear, system if args.systems else None)
        results.append((run, speeds, linear))
        print(f"{run.system}: {run.time[-1] if len(run.time) else 0:g} s simulated in {run.wall_seconds:.1f} s wall clock; "
              f"{rig_scenarios.contact_summary(run.time, run.contact_force)}")
        for s in linear:
            sim_f, sim_a = simulated_peak(run, s)
            lin_f, lin_a = peak(speeds, linear[s])
            worst = np.nanmax([abs(float(r[f"{s}_deviation"])) for r in rows if r.get("system", system) == system] + [np.nan])
            print(f"  {s:>7}: peak {sim_a * 1e6:.1f} um at {sim_f * 2 * math.pi:.1f} rad/s (linear loop {lin_a * 1e6:.1f} um at "
                  f"{lin_f * 2 * math.pi:.1f} rad/s); largest deviation from the linear loop {worst:.1%}")
    if rows:
        with open(out / "runup.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    if len(results) == 1 and results[0][0].status == "ok":
        plot(*results[0], out / "runup.png")
    else:
        plot_systems(results, out / "runup.png")
    return 1 if failed else 0

