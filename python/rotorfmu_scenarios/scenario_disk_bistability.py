"""Bistability of the disk system with an auxiliary bearing (thesis 4.4, Figs. 4.11-4.13; SPEC
9 and 11): the 50 kg disk on its linear bearing (K = 1 MN/m, D = 1400 N s/m) with the auxiliary
bearing integrated in the rotor FMU (target/fmu/disk_contact_rotor.fmu, configs/disk-contact.toml:
s_c = 0.8 mm, mu = 0.15, beta = 0.98) spins at Omega = 180 rad/s while the unbalance
eccentricity eps is ramped linearly from 0 to 0.4 mm in 8 s and back to 0 in another 8 s.

Contact-free, the orbit is the synchronous circle |w| = |F_d| / |K_w|, F_d = M eps Omega^2,
K_w = K - Omega^2 M + j Omega D (rotating frame, (4.11)-(4.12)), which reaches the clearance at
eps_c = s_c |K_w| / (M Omega^2) = 0.3305 mm. On the way up the disk stays contact-free until
then; on the way down it stays in contact below eps_c (the hysteresis of thesis 4.4, which puts
the smallest unbalance for a contact mode at eps = 0.133 mm).

One FMU, no co-simulation partner: run through fmpy's FMU2Slave at a fixed step (default 1e-4 s,
so a single impact, about 0.6 ms long, spans several communication points; contact between
points is still integrated inside the FMU, only its report is sampled).

    .venv/bin/python scripts/scenario_disk_bistability.py [--duration 16] [--step 1e-4] [--omega 180]
        [--eps-max 0.4e-3] [--out target/scenario-disk-bistability]

(--duration is the whole up-and-down ramp.) Writes bistability.csv (time, eps, orbit radius,
radial contact force, in contact), bistability.png (orbit radius against eps, up and down, with
the contact-free closed form and the clearance) and prints first and last contact.
"""

import argparse
import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import ROOT

FMU = ROOT / "target" / "fmu" / "disk_contact_rotor.fmu"
DESCRIPTION = ROOT / "configs" / "disk-contact.toml"
DEFAULT_OUT = ROOT / "target" / "scenario-disk-bistability"
THESIS_MIN_CONTACT_ECCENTRICITY = 0.133e-3  # [m] thesis 4.4: "the smallest unbalance for which contact is possible"


def disk_parameters(description=DESCRIPTION):
    """(M, D, K, s_c) from the description the FMU is built from."""
    with open(description, "rb") as fh:
        model = tomllib.load(fh)["model"]
    (disk,), (bearing,), (contact,) = model["disks"], model["bearings"], model["contacts"]
    return float(disk["mass"]), float(bearing["d"]), float(bearing["k"]), float(contact["clearance"])


def rotating_stiffness(omega, description=DESCRIPTION):
    """K_w = K - Omega^2 M + j Omega D, (4.12), and B_w = D + 2 j Omega M."""
    m, d, k, _ = disk_parameters(description)
    return k - omega ** 2 * m + 1j * omega * d, d + 2j * omega * m


def contact_free_radius(eps, omega, eps_rate=0.0, description=DESCRIPTION):
    """The contact-free orbit radius |w| for an unbalance F_d = M eps Omega^2: the synchronous
    steady state F_d / K_w, and for a linearly ramped eps (rate eps_rate) the exact particular
    solution of M w'' + B_w w' + K_w w = F_d(t) in the rotating frame, w = (F_d - B_w F_d' / K_w) / K_w
    (w'' = 0 for a ramp)."""
    m = disk_parameters(description)[0]
    k_w, b_w = rotating_stiffness(omega, description)
    force, force_rate = m * np.asarray(eps) * omega ** 2, m * eps_rate * omega ** 2
    return np.abs((force - b_w * force_rate / k_w) / k_w)


def contact_threshold(omega, description=DESCRIPTION):
    """eps_c: |F_d| = s_c |K_w| (thesis 4.4, SPEC 9)."""
    m, _, _, s_c = disk_parameters(description)
    return s_c * abs(rotating_stiffness(omega, description)[0]) / (m * omega ** 2)


@dataclass
class BistabilityRun:
    omega: float
    eps_max: float
    duration: float
    step: float
    time: np.ndarray
    eps: np.ndarray  # held over each step
    radius: np.ndarray  # disk orbit radius at the end of each step
    contact_force: np.ndarray  # aux.Fr
    in_contact: np.ndarray  # aux.in_contact
    status: str = "ok"
    reason: str = ""

    @property
    def up(self):
        return self.time <= self.duration / 2

    def first_contact(self):
        """eps at the first communication point in contact (NaN: none)."""
        hits = np.nonzero(self.in_contact & self.up)[0]
        return float(self.eps[hits[0]]) if len(hits) else float("nan")

    def last_contact(self):
        """eps at the last communication point in contact on the way down (NaN: none)."""
        hits = np.nonzero(self.in_contact & ~self.up)[0]
        return float(self.eps[hits[-1]]) if len(hits) else float("nan")


def run_bistability(omega=180.0, eps_max=0.4e-3, duration=16.0, step=1e-4, fmu=FMU):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    if not Path(fmu).is_file():
        raise FileNotFoundError(f"{fmu}: no such FMU (scripts/build-fmus writes it)")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="disk")
    slave.instantiate()
    slave.setReal([vr["Omega"]], [omega])
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    steps = int(round(duration / step))
    half = duration / 2
    mid = (np.arange(steps) + 0.5) * step
    eps = eps_max * np.where(mid <= half, mid / half, (duration - mid) / half)  # the ramp at each step's midpoint
    radius, force = np.full(steps, np.nan), np.full(steps, np.nan)
    contact = np.zeros(steps, bool)
    status, reason, done = "ok", "", 0
    outputs = [vr["disk.rz"], vr["disk.ry"], vr["aux.Fr"]]
    try:
        for k in range(steps):
            slave.setReal([vr["disk.eps"]], [float(eps[k])])
            try:
                slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            except Exception as error:  # fmpy raises on fmi2Discard / fmi2Error
                status, reason = "failed", f"step at t = {k * step:.4f} s: {error}"
                break
            rz, ry, fr = slave.getReal(outputs)
            radius[k], force[k] = math.hypot(rz, ry), fr
            contact[k] = slave.getBoolean([vr["aux.in_contact"]])[0]
            done = k + 1
    finally:
        slave.terminate()
        slave.freeInstance()
    times = step * np.arange(1, done + 1)
    return BistabilityRun(omega, eps_max, duration, step, times, eps[:done], radius[:done], force[:done], contact[:done], status, reason)


def write_csv(run, path):
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["time", "eps_m", "radius_m", "Fr_N", "in_contact"])
        for row in zip(run.time, run.eps, run.radius, run.contact_force, run.in_contact):
            writer.writerow([f"{row[0]:.6f}", f"{row[1]:.6e}", f"{row[2]:.6e}", f"{row[3]:.4f}", int(row[4])])
    return path


def plot(run, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s_c = disk_parameters()[3]
    eps_c = contact_threshold(run.omega)
    fig, (ax, fx) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    thin = max(1, len(run.time) // 40000)  # keep the PNG small
    for mask, label, color in [(run.up, "eps up", "C0"), (~run.up, "eps down", "C1")]:
        ax.plot(run.eps[mask][::thin] * 1e3, run.radius[mask][::thin] * 1e3, ",", color=color, label=label)
        fx.plot(run.eps[mask][::thin] * 1e3, run.contact_force[mask][::thin] / 1e3, ",", color=color, label=label)
    grid = np.linspace(0, run.eps_max, 200)
    ax.plot(grid * 1e3, contact_free_radius(grid, run.omega) * 1e3, "k--", lw=0.8, label="contact-free |F_d| / |K_w|")
    ax.axhline(s_c * 1e3, color="r", ls=":", lw=0.8, label="clearance s_c")
    for a in (ax, fx):
        a.axvline(eps_c * 1e3, color="k", ls=":", lw=0.8)
        a.axvline(THESIS_MIN_CONTACT_ECCENTRICITY * 1e3, color="g", ls=":", lw=0.8)
    ax.text(eps_c * 1e3, 0.05, " eps_c", fontsize=8)
    ax.text(THESIS_MIN_CONTACT_ECCENTRICITY * 1e3, 0.05, " thesis: smallest eps with contact", fontsize=8, color="g")
    ax.set_ylabel("orbit radius [mm]")
    ax.legend(fontsize=8, loc="upper left", markerscale=20)
    fx.set_ylabel("radial contact force [kN]")
    fx.set_xlabel("unbalance eccentricity eps [mm]")
    fig.suptitle(f"Disk system, Omega = {run.omega:g} rad/s, eps 0 -> {run.eps_max * 1e3:g} mm -> 0 in {run.duration:g} s", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--omega", type=float, default=180.0, help="[rad/s] (default: %(default)s)")
    ap.add_argument("--eps-max", type=float, default=0.4e-3, help="[m] (default: %(default)s)")
    ap.add_argument("--duration", type=float, default=16.0, help="the whole ramp, up and down [s] (default: %(default)s)")
    ap.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default: %(default)s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run = run_bistability(args.omega, args.eps_max, args.duration, args.step)
    write_csv(run, out / "bistability.csv")
    plot(run, out / "bistability.png")
    eps_c = contact_threshold(args.omega)
    print(f"output folder: {out}")
    if run.status != "ok":
        print(f"FAILED: {run.reason}")
        return 1
    print(f"contact-free threshold eps_c = s_c |K_w| / (M Omega^2) = {eps_c * 1e3:.4f} mm")
    print(f"first contact on the way up at eps = {run.first_contact() * 1e3:.4f} mm ({run.first_contact() / eps_c - 1:+.2%} of eps_c)")
    print(f"last contact on the way down at eps = {run.last_contact() * 1e3:.4f} mm "
          f"({run.last_contact() / eps_c:.2f} eps_c; thesis's smallest eps with a contact mode {THESIS_MIN_CONTACT_ECCENTRICITY * 1e3:g} mm)")
    print(f"in contact at {run.in_contact.mean():.1%} of the communication points; largest radial force {np.nanmax(run.contact_force):.0f} N")
    return 0

