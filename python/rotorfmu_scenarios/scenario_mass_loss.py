"""The mass-loss experiment of thesis 3.4.2 for the four rig controllers: PD, hard and soft
H-infinity (LTI, designed for 151 rad/s) and the hard gain-scheduled (LPV) H-infinity
(target/ssp/rig_pd.ssp, rig_hinf_hard.ssp, rig_hinf_soft.ssp, rig_lpv.ssp), each loaded from its SSP
in libcosim, at 125 and 151 rad/s (held on the rotor and, for rig_lpv, on its controller's
schedule): 200 g cm lost at the non-driven-end disk at t = 0.5 s
(scripts/rig_scenarios.py runs one case).

    .venv/bin/python scripts/scenario_mass_loss.py [--duration 2] [--mass-loss-time 0.5]
        [--omega 125 151] [--out target/scenario-mass-loss]

Writes, per speed, mass_loss_<omega>.csv (one row per controller: status, steady orbit radius
over the last two revolutions and peak radius after the mass loss at the sensors s5, s11 and the
non-driven end, overshoot = peak / steady - 1, growth = how much the orbit still grew over the
last two revolutions; contact at the node-15 auxiliary bearing: steps, first time, peak force) and
mass_loss_<omega>.png (the comparison, and the non-driven end's orbit radius over time). The
H-infinity designs are stable only near 151 rad/s (docs/CONTROL.md): a run that diverges (beyond
the air gap, non-finite, an fmi error) is reported as "unstable", not raised.
"""

import argparse
import csv
from pathlib import Path

from rotorfmu_scenarios import rig_scenarios

SYSTEMS = ["rig_pd", "rig_hinf_hard", "rig_hinf_soft", "rig_lpv"]
REPORTED_STATIONS = ["s5", "s11", "nde"]
DEFAULT_OUT = rig_scenarios.ROOT / "target" / "scenario-mass-loss"


def result_row(run):
    row = {"system": run.system, "omega_rad_s": run.omega, "status": run.status, "reason": run.reason,
           "real_time_factor": f"{run.real_time_factor:.3f}"}
    for station in REPORTED_STATIONS:
        stable = run.status == "ok"
        row[f"{station}_steady_um"] = f"{run.steady_amplitude_after(station) * 1e6:.4f}" if stable else ""
        row[f"{station}_peak_um"] = f"{run.peak_after(station) * 1e6:.4f}" if stable else ""
        row[f"{station}_overshoot_percent"] = f"{run.overshoot(station) * 100:.1f}" if stable else ""
        row[f"{station}_growth_percent"] = f"{run.growth(station) * 100:.1f}" if stable else ""
    row.update(rig_scenarios.contact_columns(run.time, run.contact_force))
    return row


def write_table(rows, path):
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def plot_comparison(runs, omega, path):
    """Above, grouped bars: steady orbit radius (solid) and peak after the mass loss (outline) per
    station and controller; an unstable run is a labelled gap. Below, the non-driven end over time."""
    plt = rig_scenarios._pyplot()
    fig, (ax, history) = plt.subplots(2, 1, figsize=(8, 7))
    # Below: the orbit radius at the non-driven end over time, as thesis Fig. 3.15 shows the
    # response (an unstable run ends where it was stopped).
    for i, run in enumerate(runs):
        history.plot(run.time, run.radius("nde") * 1e6, lw=0.7, color=f"C{i}", label=f"{run.system}" + ("" if run.status == "ok" else f" ({run.status})"))
    history.axvline(runs[0].mass_loss_time, color="k", ls="--", lw=0.8)
    history.axhline(rig_scenarios.AIR_GAP * 1e6, color="r", ls=":", lw=0.8, label="air gap")
    history.axhline(rig_scenarios.AUX_CLEARANCE * 1e6, color="k", ls=":", lw=0.8, label="auxiliary bearing clearance")
    history.set_xlabel("time [s]")
    history.set_ylabel("non-driven end orbit radius [um]")
    history.legend(fontsize=8, loc="upper left")
    width = 0.8 / len(runs)
    for i, run in enumerate(runs):
        positions = [s + (i - (len(runs) - 1) / 2) * width for s in range(len(REPORTED_STATIONS))]
        if run.status != "ok":
            for x in positions:
                ax.text(x, 0, "unstable", rotation=90, ha="center", va="bottom", fontsize=8, color=f"C{i}")
            ax.bar(positions, [0] * len(positions), width, color=f"C{i}", label=f"{run.system} (unstable)")
            continue
        steady = [run.steady_amplitude_after(s) * 1e6 for s in REPORTED_STATIONS]
        peak = [run.peak_after(s) * 1e6 for s in REPORTED_STATIONS]
        ax.bar(positions, steady, width, color=f"C{i}", label=f"{run.system} steady")
        ax.bar(positions, peak, width, fill=False, edgecolor=f"C{i}", ls="--")
    ax.set_xticks(range(len(REPORTED_STATIONS)), ["sensor s5", "sensor s11", "non-driven end"])
    ax.set_ylabel("orbit radius [um]")
    ax.set_title(f"Mass loss 200 g cm on {rig_scenarios.MASS_LOSS_DISK}, Omega = {omega:g} rad/s: "
                 "steady (solid) and peak after the loss (dashed)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def run_all(omegas, duration, mass_loss_time, out, systems=SYSTEMS, progress=True):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for omega in omegas:
        runs = [rig_scenarios.run_mass_loss(rig_scenarios.SSP_DIR / f"{name}.ssp", omega, duration, mass_loss_time, progress=progress)
                for name in systems]
        tag = f"{omega:g}".replace(".", "_")
        write_table([result_row(r) for r in runs], out / f"mass_loss_{tag}.csv")
        plot_comparison(runs, omega, out / f"mass_loss_{tag}.png")
        results[omega] = runs
    return results


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--omega", type=float, nargs="+", default=[125.0, 151.0], help="speeds [rad/s] (default: 125 151)")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated time [s] (default: %(default)s)")
    ap.add_argument("--mass-loss-time", type=float, default=0.5, help="time of the mass loss [s] (default: %(default)s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    results = run_all(args.omega, args.duration, args.mass_loss_time, args.out, progress=not args.no_progress)
    print(f"output folder: {args.out}")
    for runs in results.values():
        for run in runs:
            print(rig_scenarios.summary(run))
    return 0

