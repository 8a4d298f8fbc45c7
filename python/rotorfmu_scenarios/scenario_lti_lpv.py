"""LTI against gain-scheduled (LPV) H-infinity control at two speeds: thesis 3.6.3, Fig. 3.25
(SPEC 11). The hard LTI design for 151 rad/s of the first reading of the weights, on the inner
sensors (target/ssp/rig_hinf_hard_static.ssp), and the hard LPV
design scheduled on the speed over [0, 628] rad/s (target/ssp/rig_lpv.ssp), each at 151 rad/s
(the LTI design speed) and at 314 rad/s, take the same impulsive force at the non-driven-end
disk; libcosim, loaded from the SSP archives (docs/SYSTEMS.md).

The thesis: "An impulsive force f_z(t) = delta(t) 1000 N was applied at the non-driven end disk
node of a linearised simulation model. The resulting displacement response was calculated at the
same node. [...] the LTI controller derived for 151 rad/s was used for a rotor with a speed of
314 rad/s. The system became unstable although the initial response is almost identical. The
gain-scheduled controller performs equally well at both speeds."

The pulse. The thesis's node is the non-driven-end disk, disk4 (node 14, overhung; docs/RIG.md),
and the rotor FMU has a free force input there, disk4.Fz, which this script pulses (libcosim's
override manipulator: PULSE for PULSE_LENGTH, then 0). A delta of 1000 N s would throw the
rotor far past its 0.825 mm auxiliary bearing and 1.2 mm air gap, where the linearised model
the thesis used no longer applies and the FMUs' bearings are nonlinear; the default pulse is
1000 N for 1 ms, 1 N s (1/1000 of the thesis's impulse; the shape of a linear response does not
depend on the scale). 1 ms is short against the closed loop's modes: the pulse's spectrum
|sinc(f T)| is within 2 % of a delta's up to 100 Hz and 6 % at the 147 Hz mode that the LTI
design destabilises at 314 rad/s. The first swing then peaks near 0.4 mm at node 15, half of its
clearance, and 0.13 mm at the magnet, a tenth of its air gap. (The thesis's other impulse, 400 N
for 15 ms by the NDE magnet, scripts/scenario_impulse.py, is thesis 3.4.1's experiment: 6 N s,
not a delta against the 25 Hz mode.)

The speed is held on every speed input of the system: the rotor's Omega and, in rig_lpv, the LPV
controller's own Omega, its scheduling parameter (rig_scenarios.OpenedSystem.set_speed).

    .venv/bin/python scripts/scenario_lti_lpv.py [--duration 1] [--pulse 1000] [--pulse-length 0.001]
        [--speeds 151 314] [--out target/scenario-lti-lpv]

Writes lti_lpv.csv (one row per controller and speed: status stable/unstable and why, peak orbit
radius and its time, residual at the end and envelope growth rate at the NDE stations amb_nde,
nde and disk4, contact at the node-15 auxiliary bearing, and the linear model's slowest closed-loop
pole from the designs' reports docs/rig-hinf-hard-static.json, docs/rig-lpv-hard.json), lti_lpv.png
(disk4.rz over time, one panel per speed, as Fig. 3.25) and lti_lpv_stations.png (amb_nde.rz and
nde.rz), and prints its output folder and a summary line per run.
"""

import argparse
import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import rig_scenarios

# label: system (target/ssp/<system>.ssp). The LTI design is the first reading's, on the inner
# sensors (configs/rig-hinf-hard-static.toml), the one that fails at 314 rad/s as the thesis's
# did; the eight-signal rig_hinf_hard is stable on all of [0, 628] rad/s (docs/CONTROL.md), so it
# cannot show Fig. 3.25's contrast.
CONTROLLERS = {"LTI": "rig_hinf_hard_static", "LPV": "rig_lpv"}
PULSE_STATION = "disk4"  # the non-driven-end disk node (thesis 3.6.3)
PULSE, PULSE_LENGTH = 1000.0, 1e-3  # [N], [s]: see the module doc
REPORTED_STATIONS = ["amb_nde", "nde", "disk4"]  # the NDE magnet, node 15 (auxiliary bearing), the disk
EXTRA_OUTPUTS = ["disk4.rz", "disk4.ry"]  # recorded besides rig_scenarios.COLUMNS
COLUMNS = rig_scenarios.COLUMNS + EXTRA_OUTPUTS
DEFAULT_OUT = rig_scenarios.ROOT / "target" / "scenario-lti-lpv"
ENVELOPE_WINDOW = 0.025  # [s] the envelope: the largest orbit radius in each window (>= 3 periods of the 147 Hz mode, 0.6 of the 25 Hz one)
# The designs' reports (rotorfmu design hinf / design lpv --report): the linear closed loop on the
# 40-mode check model at a grid of speeds.
REPORTS = {"rig_hinf_hard_static": rig_scenarios.ROOT / "docs" / "rig-hinf-hard-static.json",
           "rig_lpv": rig_scenarios.ROOT / "docs" / "rig-lpv-hard.json"}
# The controller descriptions the FMUs are built from (scripts/build-fmus): their sample rate
# turns the reports' sampled spectral radius into a rate.
CONTROLLER_DESCRIPTIONS = {"rig_hinf_hard_static": rig_scenarios.ROOT / "configs" / "rig-hinf-hard-static.toml",
                           "rig_lpv": rig_scenarios.ROOT / "configs" / "rig-lpv-hard.toml"}


@dataclass
class PulseRun:
    label: str  # "LTI", "LPV"
    system: str
    omega: float
    pulse: float
    pulse_length: float
    duration: float
    time: np.ndarray
    values: np.ndarray  # rows of COLUMNS
    status: str  # "ok" or "unstable" (stopped by rig_scenarios.record_steps)
    reason: str
    wall_seconds: float
    contact_force: object = None

    def column(self, name):
        return self.values[:, COLUMNS.index(name)]

    def radius(self, station):
        return np.hypot(self.column(f"{station}.rz"), self.column(f"{station}.ry"))

    def peak(self, station):
        return float(self.radius(station).max())

    def peak_time(self, station):
        return float(self.time[int(self.radius(station).argmax())])

    def first_swing_peak(self, station, until=0.05):
        """The largest orbit radius over the first `until` seconds: the response to the pulse
        before any instability has grown (the thesis's "initial response")."""
        return float(self.radius(station)[self.time <= until].max())

    def residual(self, station):
        """The largest orbit radius over the last 10 % of the recorded span, over the first
        swing's peak: below 1, the orbit ends smaller than the pulse made it."""
        tail = self.time > self.time[-1] - 0.1 * self.time[-1]
        return float(self.radius(station)[tail].max()) / self.first_swing_peak(station)

    def envelope(self, station):
        """(window centres, largest orbit radius in each ENVELOPE_WINDOW window)."""
        per = max(1, int(round(ENVELOPE_WINDOW / float(self.time[1] - self.time[0]))))
        count = len(self.time) // per
        radius = self.radius(station)[: count * per].reshape(count, per)
        return self.time[: count * per].reshape(count, per).mean(axis=1), radius.max(axis=1)

    def growth_rate(self, station):
        """The envelope's exponential rate [1/s]: a least-squares line through ln(envelope) over
        the second half of the recorded span (the pulse's first swing left out), or before the
        first contact with the auxiliary bearing if that comes earlier (the ring stops the
        growth). NaN with fewer than 3 windows."""
        centres, envelope = self.envelope(station)
        end = self.time[-1]
        if self.contact_force is not None and (self.contact_force > 0).any():
            end = min(end, float(self.time[np.argmax(self.contact_force > 0)]))
        use = (centres > 0.5 * end) & (centres + 0.5 * ENVELOPE_WINDOW <= end)
        if use.sum() < 3:
            return float("nan")
        return float(np.polyfit(centres[use], np.log(envelope[use]), 1)[0])

    @property
    def verdict(self):
        """(status, reason): "unstable" if the run was stopped (beyond the air gap, non-finite,
        a failed step: rig_scenarios.record_steps) or the orbit at the end is as large as the
        first swing at any reported station (growing); else "stable" (decayed below it)."""
        if self.status != "ok":
            return "unstable", self.reason
        grown = [s for s in REPORTED_STATIONS if self.residual(s) >= 1.0]
        if grown:
            return "unstable", f"orbit at the end at least the first swing's peak at {', '.join(grown)}"
        worst = max(REPORTED_STATIONS, key=self.residual)
        return "stable", f"bounded: the orbit over the last 10 % of the run at most {self.residual(worst):.2f} of the first swing ({worst})"


def run_pulse(system, omega, duration=1.0, pulse=PULSE, pulse_length=PULSE_LENGTH, label=None, progress=True, opened=None):
    """One run: `system` an SSP path (or `opened` an OpenedSystem), every speed input held at
    `omega`, `pulse` N on disk4.Fz for `pulse_length` from t = 0."""
    from libcosimpy.CosimManipulator import CosimManipulator

    if opened is None:
        opened = rig_scenarios.open_ssp(system)
    if not 0 < pulse_length < duration:
        raise ValueError(f"the pulse of {pulse_length} s does not fit in the run of {duration} s")
    manipulator = CosimManipulator.create_override()
    opened.execution.add_manipulator(manipulator=manipulator)
    opened.set_speed(manipulator, omega)
    rotor, force = opened.index["rotor"], opened.refs["rotor"][f"{PULSE_STATION}.Fz"]
    dt = opened.step_seconds
    pulse_steps = int(round(pulse_length / dt))

    def before_step(k):
        if k in (0, pulse_steps):
            assert manipulator.slave_real_values(slave_index=rotor, variable_references=[force], values=[pulse if k == 0 else 0.0])

    steps = int(round(duration / dt))
    bar = f"{opened.name} {omega:g} rad/s" if progress else None
    times, values, status, reason, wall, contact = rig_scenarios.record_steps(opened, steps, before_step, bar,
                                                                              extra_rotor_outputs=EXTRA_OUTPUTS)
    return PulseRun(label or opened.name, opened.name, float(omega), pulse, pulse_length, duration, times, values, status, reason,
                    wall, contact)


def linear_model(system, omega):
    """(max Re of the closed-loop poles [1/s], the sampled loop's rate ln(rho) f_s [1/s]) of the
    linear loop on the 40-mode check model at `omega`, from the design's report: exact at the
    report's speeds (LTI: 0, 151, 314, 628 rad/s), linearly interpolated between them otherwise
    (LPV: 21 speeds, 31.4 rad/s apart). The sampled rate is ln(rho) f_s, f_s the controller's
    sample rate. Not the co-simulation: no 0.1 ms holds, the bearing linearised."""
    report = json.loads(Path(REPORTS[system]).read_text())
    rate = float(rig_scenarios._read_toml(CONTROLLER_DESCRIPTIONS[system])["model"]["sample_rate"])  # [Hz]
    if "hinf_checks" in report:  # rotorfmu design hinf
        checks = [(c["speed_rad_s"], c["max_real_part"]) for c in report["hinf_checks"] if c["modes"] == report["check_modes"]]
        sampled = [(s["speed_rad_s"], s["hinf"]) for s in report["sampled_loop_spectral_radius"]]
    else:  # rotorfmu design lpv
        checks = [(c["speed_rad_s"], c["check_modes_max_real_part"]) for c in report["checks"]]
        sampled = [(c["speed_rad_s"], c["sampled_spectral_radius"]) for c in report["checks"]]
    speeds, max_re = np.array(checks).T
    s_speeds, rho = np.array(sampled).T
    if not speeds.min() <= omega <= speeds.max():
        raise ValueError(f"{REPORTS[system]}: no check at {omega} rad/s (checked {speeds.min()}-{speeds.max()})")
    return float(np.interp(omega, speeds, max_re)), float(np.interp(omega, s_speeds, np.log(rho) * rate))


def write_table(runs, path):
    rows = []
    for run in runs:
        status, reason = run.verdict
        row = {"controller": run.label, "system": run.system, "omega_rad_s": run.omega, "pulse_N": run.pulse, "pulse_s": run.pulse_length,
               "status": status, "reason": reason, "simulated_s": f"{run.time[-1]:.4f}"}
        for station in REPORTED_STATIONS:
            row[f"{station}_first_swing_um"] = f"{run.first_swing_peak(station) * 1e6:.2f}"
            row[f"{station}_peak_um"] = f"{run.peak(station) * 1e6:.2f}"
            row[f"{station}_peak_time_s"] = f"{run.peak_time(station):.4f}"
            row[f"{station}_residual"] = f"{run.residual(station):.3g}"
            row[f"{station}_growth_per_s"] = f"{run.growth_rate(station):.2f}"
        row.update(rig_scenarios.contact_columns(run.time, run.contact_force))
        max_re, sampled = linear_model(run.system, run.omega)
        row["linear_max_re_per_s"] = f"{max_re:.3f}"
        row["linear_sampled_rate_per_s"] = f"{sampled:.3f}"
        rows.append(row)
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def _by_speed(runs):
    speeds = sorted({r.omega for r in runs})
    return speeds, {s: [r for r in runs if r.omega == s] for s in speeds}


def _draw(ax, run, station, colour):
    status, _ = run.verdict
    ax.plot(run.time, run.column(f"{station}.rz") * 1e6, lw=0.8, color=colour, label=f"{run.label} ({status})")
    if run.status != "ok":
        ax.plot(run.time[-1], run.column(f"{station}.rz")[-1] * 1e6, "x", color=colour, ms=6)


def plot_fig_3_25(runs, path, station=PULSE_STATION):
    """rz at the disk over time, one panel per speed, LTI and LPV in each (thesis Fig. 3.25)."""
    plt = rig_scenarios._pyplot()
    speeds, groups = _by_speed(runs)
    fig, axes = plt.subplots(len(speeds), 1, figsize=(8, 3.2 * len(speeds)), sharex=True, squeeze=False)
    for ax, speed in zip(axes[:, 0], speeds):
        for i, run in enumerate(groups[speed]):
            _draw(ax, run, station, f"C{i}")
        ax.set_ylabel(f"{station}.rz [um]")
        ax.set_title(f"Omega = {speed:g} rad/s", fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    first = runs[0]
    fig.suptitle(f"LTI (151 rad/s) against LPV H-infinity: {first.pulse:g} N for {first.pulse_length * 1e3:g} ms at {PULSE_STATION}",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def plot_stations(runs, path, stations=("amb_nde", "nde")):
    """rz over time at the NDE magnet and node 15: a row per station, a column per speed."""
    plt = rig_scenarios._pyplot()
    speeds, groups = _by_speed(runs)
    fig, axes = plt.subplots(len(stations), len(speeds), figsize=(5 * len(speeds), 2.8 * len(stations)), sharex=True, squeeze=False)
    for j, speed in enumerate(speeds):
        for i, station in enumerate(stations):
            ax = axes[i, j]
            for c, run in enumerate(groups[speed]):
                _draw(ax, run, station, f"C{c}")
            if station == rig_scenarios.AUX_BEARING:
                for sign in (1, -1):
                    ax.axhline(sign * rig_scenarios.AUX_CLEARANCE * 1e6, color="k", ls=":", lw=0.7)
            ax.set_ylabel(f"{station}.rz [um]")
            ax.set_title(f"{station}, Omega = {speed:g} rad/s", fontsize=9)
            ax.legend(fontsize=7, loc="upper right")
        axes[-1, j].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


def run_all(duration, pulse, pulse_length, speeds, out, controllers=CONTROLLERS, progress=True):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [run_pulse(rig_scenarios.SSP_DIR / f"{system}.ssp", speed, duration, pulse, pulse_length, label, progress)
            for speed in speeds for label, system in controllers.items()]
    write_table(runs, out / "lti_lpv.csv")
    plot_fig_3_25(runs, out / "lti_lpv.png")
    plot_stations(runs, out / "lti_lpv_stations.png")
    return runs


def summary(run):
    status, reason = run.verdict
    max_re, sampled = linear_model(run.system, run.omega)
    parts = [f"{s} first swing {run.first_swing_peak(s) * 1e6:.1f} um, peak {run.peak(s) * 1e6:.1f} um at {run.peak_time(s):.4f} s, "
             f"residual {run.residual(s):.2g}, growth {run.growth_rate(s):+.1f} 1/s" for s in REPORTED_STATIONS]
    return (f"{run.label} ({run.system}) at {run.omega:g} rad/s: {status}, {reason}; {rig_scenarios.contact_summary(run.time, run.contact_force)}; "
            f"linear model: max Re {max_re:+.2f} 1/s, sampled {sampled:+.2f} 1/s\n  " + "\n  ".join(parts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time per run [s] (default: %(default)s)")
    ap.add_argument("--pulse", type=float, default=PULSE, help=f"pulse force along z at {PULSE_STATION} [N] (default: %(default)s)")
    ap.add_argument("--pulse-length", type=float, default=PULSE_LENGTH, help="pulse length [s] (default: %(default)s)")
    ap.add_argument("--speeds", type=float, nargs="+", default=[151.0, 314.0], help="held speeds [rad/s] (default: 151 314)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    args = ap.parse_args(argv)
    if any(not math.isfinite(s) or s < 0 for s in args.speeds):
        ap.error(f"--speeds: speeds must be finite and >= 0, got {args.speeds}")
    runs = run_all(args.duration, args.pulse, args.pulse_length, args.speeds, args.out, progress=not args.no_progress)
    print(f"output folder: {args.out}")
    for run in runs:
        print(summary(run))
    return 0

