"""The impulse experiment of thesis 3.4.1 (Figs. 3.13, 3.14; SPEC 11): a force of 400 N for
0.015 s applied by the non-driven-end magnetic bearing (station amb_nde, node 12), PD against the
hard and soft H-infinity controllers, and the hard gain-scheduled (LPV) H-infinity controller
(thesis 3.7.1, Fig. 3.26), each loop loaded from its SSP archive in libcosim
(target/ssp/rig_pd.ssp, rig_hinf_hard_0.ssp, rig_hinf_soft_0.ssp, rig_hinf_hard.ssp,
rig_hinf_soft.ssp, rig_lpv.ssp).

The pulse is an extra force on the rotor's `amb_nde.Fz` input, which the bearing FMU drives:
libcosim's scenario manager adds it to the connected value (action "bias") for the pulse's steps
and removes it ("reset"), so the bearing's own force still reaches the rotor unchanged.

The thesis ran it with the rotor at rest, with its nominal designs of 0 rad/s (3.3.3): at rest
the script runs rig_hinf_hard_0 and rig_hinf_soft_0 (the eight-signal designs of 0 rad/s,
docs/CONTROL.md), and at --spin-speed the designs of 151 rad/s (rig_hinf_hard, rig_hinf_soft).
The LPV design is stable at every speed of [0, 628] rad/s; its speed (rotor and controller
schedule) is set for every run, 0 included (rig_lpv.ssp starts at 151).

    .venv/bin/python scripts/scenario_impulse.py [--duration 0.5] [--pulse 400] [--pulse-length 0.015]
        [--spin-speed 151] [--out target/scenario-impulse]

Writes impulse.csv (one row per controller and speed: status, peak orbit radius and its time at
the magnet amb_nde and at the non-driven end nde, the settling time, the residual at the end,
contact at the node-15 auxiliary bearing: steps, first time, peak force),
impulse_rest.png and impulse_<speed>.png (rz over time at both stations), and prints the PD
loop's linear reference (rig_scenarios.pd_loop_response) next to the run at rest.
"""

import argparse
import csv
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import rig_scenarios

SYSTEMS = ["rig_pd", "rig_hinf_hard", "rig_hinf_soft", "rig_lpv"]  # at --spin-speed
REST_SYSTEMS = ["rig_pd", "rig_hinf_hard_0", "rig_hinf_soft_0", "rig_lpv"]  # at rest: the 0 rad/s designs
PULSE_STATION = "amb_nde"  # the non-driven-end magnetic bearing applies the pulse (thesis 3.4.1)
REPORTED_STATIONS = ["amb_nde", "nde"]  # the thesis's "non-driven end magnetic and auxiliary bearing"
DEFAULT_OUT = rig_scenarios.ROOT / "target" / "scenario-impulse"
SETTLED_FRACTION = 0.05  # settling time: the last time the orbit radius exceeds 5 % of its peak


@dataclass
class ImpulseRun:
    system: str
    omega: float
    pulse: float  # [N] along z
    pulse_length: float  # [s]
    duration: float
    time: np.ndarray
    values: np.ndarray  # rows of rig_scenarios.COLUMNS
    status: str
    reason: str
    wall_seconds: float
    contact_force: object = None  # [N] radial force at the node-15 auxiliary bearing per step; None without one

    def column(self, name):
        return self.values[:, rig_scenarios.COLUMNS.index(name)]

    def radius(self, station):
        return np.hypot(self.column(f"{station}.rz"), self.column(f"{station}.ry"))

    def peak(self, station):
        return float(self.radius(station).max())

    def peak_time(self, station):
        return float(self.time[int(self.radius(station).argmax())])

    def settling_time(self, station):
        """The last time the orbit radius is above SETTLED_FRACTION of its peak; the run's end
        if it is still above at the end (not settled)."""
        above = np.nonzero(self.radius(station) > SETTLED_FRACTION * self.peak(station))[0]
        return float(self.time[above[-1]])

    @property
    def verdict(self):
        """"unstable" (stopped: beyond the air gap, non-finite, an fmi error), "settled" (every
        reported station below SETTLED_FRACTION of its peak over the last 10 % of the run) or
        "not settled" (still ringing, or a limit cycle the bearing's current limits hold)."""
        if self.status != "ok":
            return "unstable"
        return "settled" if all(self.residual(s) < SETTLED_FRACTION for s in REPORTED_STATIONS) else "not settled"

    def residual(self, station):
        """The largest orbit radius over the last 10 % of the run, over the peak."""
        tail = self.time > self.time[-1] - 0.1 * self.duration
        return float(self.radius(station)[tail].max()) / self.peak(station)


def _pulse_scenario(pulse, pulse_length, folder):
    """libcosim scenario: the pulse added to the rotor's amb_nde.Fz input, then removed."""
    variable = f"{PULSE_STATION}.Fz"
    scenario = {"description": f"{pulse} N at {PULSE_STATION} for {pulse_length} s",
                "events": [{"time": 0.0, "model": "rotor", "variable": variable, "action": "bias", "value": float(pulse)},
                           {"time": float(pulse_length), "model": "rotor", "variable": variable, "action": "reset"}]}
    path = Path(folder) / "pulse.json"
    path.write_text(json.dumps(scenario))
    return path


def run_impulse(system, omega=0.0, duration=0.5, pulse=400.0, pulse_length=0.015, progress=True, opened=None):
    """One impulse run; `system` an SSP path (or `opened` an OpenedSystem wired otherwise)."""
    from libcosimpy.CosimManipulator import CosimManipulator

    if opened is None:
        opened = rig_scenarios.open_ssp(system)
    if not 0 < pulse_length < duration:
        raise ValueError(f"the pulse of {pulse_length} s does not fit in the run of {duration} s")
    ex = opened.execution
    # Always set, 0 included: a system's SSD may start at another speed (rig_lpv.ssp: 151 rad/s),
    # and every speed input is set (rotor and an LPV controller's schedule, OpenedSystem.set_speed).
    speed = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=speed)
    opened.set_speed(speed, omega)
    scenario = CosimManipulator.create_scenario_manager()
    ex.add_manipulator(manipulator=scenario)
    with tempfile.TemporaryDirectory() as folder:
        if not ex.load_scenario(manipulator=scenario, scenario_file=str(_pulse_scenario(pulse, pulse_length, folder))):
            raise RuntimeError("libcosim refused the pulse scenario")
        steps = int(round(duration / opened.step_seconds))
        label = f"{opened.name} {omega:g} rad/s" if progress else None
        times, values, status, reason, wall, contact = rig_scenarios.record_steps(opened, steps, label=label)
    return ImpulseRun(opened.name, omega, pulse, pulse_length, duration, times, values, status, reason, wall, contact)


def linear_pd_impulse(times, pulse, pulse_length, stations, speed=0.0, period=2.0, max_hz=500.0):
    """The PD loop's linear response to the pulse at rest (z force, z response), by inverse FFT
    of the closed-loop receptance (rig_scenarios.pd_loop_response) times the pulse's spectrum,
    on a grid of `period` seconds (the response has decayed long before: the PD loop settles
    to 5 % in about 0.24 s) up to max_hz (there the pulse's spectrum is down to 4 % of its value at 0
    and the receptance, a mass line, to 2e-3 of that at the 20 Hz swing). Returns {station: rz
    at times}."""
    if speed != 0.0:
        raise ValueError("linear_pd_impulse: at speed a z force excites forward and backward whirl; only Omega = 0 is done")
    samples = int(round(period * 2 * max_hz))
    freqs = np.arange(1, int(round(max_hz * period)) + 1) / period
    response = rig_scenarios.pd_loop_response(freqs, 0.0, PULSE_STATION, stations)
    omega = 2 * np.pi * freqs
    spectrum = pulse * (1 - np.exp(-1j * omega * pulse_length)) / (1j * omega)
    grid = np.arange(samples) * period / samples
    out = {}
    for station in stations:
        # f = 0: the closed loop's static compliance times the pulse's area; the free rotor's
        # receptance is singular there, so it is extrapolated from the first two points
        # (the response is even in frequency: quadratic, no linear term).
        h0 = (4 * response[station][0] - response[station][1]) / 3
        spectrum_full = np.concatenate([[h0 * pulse * pulse_length], response[station] * spectrum])
        padded = np.zeros(samples // 2 + 1, complex)
        padded[: len(spectrum_full)] = spectrum_full
        out[station] = np.interp(times, grid, np.fft.irfft(padded, n=samples) * samples / period)
    return out


def write_table(runs, path):
    rows = []
    for run in runs:
        row = {"system": run.system, "omega_rad_s": run.omega, "pulse_N": run.pulse, "pulse_s": run.pulse_length,
               "status": run.verdict, "reason": run.reason}
        for station in REPORTED_STATIONS:
            ok = run.status == "ok"
            row[f"{station}_peak_um"] = f"{run.peak(station) * 1e6:.2f}" if ok else ""
            row[f"{station}_peak_time_s"] = f"{run.peak_time(station):.4f}" if ok else ""
            row[f"{station}_settling_s"] = f"{run.settling_time(station):.4f}" if ok else ""
            row[f"{station}_residual"] = f"{run.residual(station):.3g}" if ok else ""
        row.update(rig_scenarios.contact_columns(run.time, run.contact_force))
        rows.append(row)
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def plot_runs(runs, path, title, linear=None):
    """rz over time at the magnet and the non-driven end, one line per controller; an unstable
    run ends where it was stopped. `linear`: the PD loop's linear reference, dashed."""
    plt = rig_scenarios._pyplot()
    fig, axes = plt.subplots(len(REPORTED_STATIONS), 1, figsize=(8, 6), sharex=True)
    for ax, station in zip(axes, REPORTED_STATIONS):
        for i, run in enumerate(runs):
            label = run.system + ("" if run.verdict == "settled" else f" ({run.verdict})")
            ax.plot(run.time, run.column(f"{station}.rz") * 1e6, lw=0.8, color=f"C{i}", label=label)
        if linear is not None:
            ax.plot(runs[0].time, linear[station] * 1e6, "k--", lw=0.8, label="PD, linear reference")
        ax.set_ylabel(f"{station}.rz [um]")
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


def run_all(duration, pulse, pulse_length, spin_speed, out, systems=SYSTEMS, rest_systems=REST_SYSTEMS, progress=True):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    at_rest = [run_impulse(rig_scenarios.SSP_DIR / f"{name}.ssp", 0.0, duration, pulse, pulse_length, progress) for name in rest_systems]
    spinning = [run_impulse(rig_scenarios.SSP_DIR / f"{name}.ssp", spin_speed, duration, pulse, pulse_length, progress)
                for name in systems] if spin_speed else []
    linear = linear_pd_impulse(at_rest[0].time, pulse, pulse_length, REPORTED_STATIONS) if at_rest[0].status == "ok" else None
    write_table(at_rest + spinning, out / "impulse.csv")
    plot_runs(at_rest, out / "impulse_rest.png", f"Impulse {pulse:g} N for {pulse_length * 1e3:g} ms at {PULSE_STATION}, rotor at rest", linear)
    if spinning:
        plot_runs(spinning, out / f"impulse_{spin_speed:g}.png",
                  f"Impulse {pulse:g} N for {pulse_length * 1e3:g} ms at {PULSE_STATION}, Omega = {spin_speed:g} rad/s")
    return at_rest, spinning, linear


def summary(run, linear=None):
    line = f"{run.system}, Omega = {run.omega:g} rad/s, {run.verdict} ({rig_scenarios.contact_summary(run.time, run.contact_force)}): "
    if run.status != "ok":
        return line + run.reason
    parts = []
    for station in REPORTED_STATIONS:
        part = (f"{station} peak {run.peak(station) * 1e6:.1f} um at {run.peak_time(station) * 1e3:.1f} ms, "
                f"settled ({SETTLED_FRACTION:.0%}) at {run.settling_time(station):.3f} s, residual {run.residual(station):.2g}")
        if linear is not None:
            part += f" (linear reference peak {np.abs(linear[station]).max() * 1e6:.1f} um)"
        parts.append(part)
    return line + "; ".join(parts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=0.5, help="simulated time per run [s] (default: %(default)s)")
    ap.add_argument("--pulse", type=float, default=400.0, help="pulse force along z [N] (default: %(default)s)")
    ap.add_argument("--pulse-length", type=float, default=0.015, help="pulse length [s] (default: %(default)s)")
    ap.add_argument("--spin-speed", type=float, default=151.0, help="the second speed [rad/s]; 0: rest only (default: %(default)s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    at_rest, spinning, linear = run_all(args.duration, args.pulse, args.pulse_length, args.spin_speed, args.out, progress=not args.no_progress)
    print(f"output folder: {args.out}")
    for run in at_rest:
        print(summary(run, linear if run.system == "rig_pd" else None))
    for run in spinning:
        print(summary(run))
    return 0

