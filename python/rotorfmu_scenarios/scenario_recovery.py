"""Contact recovery scenarios of thesis chapter 5 (SPEC.md section 11), end to end in fmpy.

The rotor FMU with its auxiliary bearing integrated (configs/disk-contact.toml,
configs/rig-contact.toml) and the recovery controller FMU (configs/*-recovery-controller*.toml)
are wired by hand, stepped at 1/8192 s:

  rotor <sensor>.rz/.ry -> controller, rotor phi -> controller phi,
  disk:  controller disk.Fz/.Fy (a force actuator, output = "force") -> rotor disk.Fz/.Fy,
  rig:   rotor amb_*.rz/.ry -> amb FMUs, controller amb_*.i_z/.i_y -> amb FMUs -> rotor amb_*.F.

Scenarios (names for --only):
  disk180-known    Omega = 180 rad/s, eps = 0.266 mm known (its phase given to the controller), base shake
  disk180-unknown  eps 0.02 mm, mass loss +0.38 mm at t = 0.5 s (thesis 5.2.4)
  disk300-known    Omega = 300 rad/s, eps = 0.2 mm known, base shake
  disk300-unknown  eps 0.02 mm, mass loss +0.18 mm at t = 0.5 s, base shake at 0.75 s
  disk180-phase-error  as disk180-unknown with a deliberate phase error of 0.36 rad > e = 0.339 rad (5.7)
  rig151, rig226   the flexible rig (PD), eps 0.4 / 0.285 mm on disk4, base shake, force through amb_nde

Writes target/recovery/<scenario>.csv and .png. --duration shortens every run (CI).
"""
import argparse
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import ROOT

STEP = 1.0 / 8192.0
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"


def library(crate, env):
    """The FMU binary: $env, else the glibc-2.17 build of scripts/build-fmus, else target/release."""
    import os

    if os.environ.get(env):
        return Path(os.environ[env])
    for sub in ("x86_64-unknown-linux-gnu/release", "release"):
        path = ROOT / "target" / sub / f"lib{crate}.so"
        if path.exists():
            return path
    raise FileNotFoundError(f"lib{crate}.so: run scripts/build-fmus (or cargo build --release -p {crate.replace('_', '-')})")


CONTROLLER_SO = library("fmu_controller", "CONTROLLER_FMU_SO")
ROTOR_SO = library("fmu_rotor", "ROTOR_FMU_SO")
AMB_SO = library("fmu_amb", "AMB_FMU_SO")
STATE_NAMES = ["idle", "detecting", "estimating", "recovering", "recovered", "failed"]


def export(config_text, out, binary, name="config.toml"):
    """Writes the description next to `out` and exports it with rotorfmu against `binary`."""
    out = Path(out)
    description = out.with_suffix(".toml")
    description.write_text(config_text)
    done = subprocess.run([str(ROTORFMU), "export", str(description), "-o", str(out), "--binary", str(binary)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"rotorfmu export {description} failed: {done.stderr.strip()}")
    return out


def disk_controller_text(speed=180, known_phase=None, phase_error=0.0, max_attempts=None):
    """The disk recovery controller description, optionally with known unbalance or an error."""
    name = "disk-recovery-controller.toml" if speed == 180 else "disk-recovery-controller-300.toml"
    text = (ROOT / "configs" / name).read_text()
    if known_phase is not None:
        lines = [l for l in text.splitlines() if not l.startswith(("psi_bounce", "psi_rub"))]
        lines.append(f"known_disturbance_phase = {known_phase!r}")
        text = "\n".join(lines) + "\n"
    if phase_error:
        text += f"phase_error = {phase_error!r}\n"
    if max_attempts is not None:
        text = text.replace("max_attempts = 3", f"max_attempts = {max_attempts}")
    return text


class Slave:
    def __init__(self, path, name):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def simulate_disk(rotor_fmu, controller_fmu, omega, eps0, eps_phase=0.0, eps_loss=0.0, t_loss=0.5,
                  shake=None, duration=5.0, record_every=8, step=STEP):
    """The disk system with recovery. `shake = (t0, amplitude [m], frequency [Hz])`: one period of
    a sine housing displacement along z (and its velocity). A mass loss adds `eps_loss` in phase
    with the initial eccentricity at `t_loss`. `step`: the communication step (the controller
    samples at 8192 Hz whatever it is). Returns a dict of recorded arrays."""
    rotor, ctrl = Slave(rotor_fmu, "rotor"), Slave(controller_fmu, "recovery")
    try:
        rotor.set(["Omega", "disk.eps", "disk.eps_phase"], [omega, eps0, eps_phase])
        rotor.fmu.enterInitializationMode()
        rotor.fmu.exitInitializationMode()
        q = rotor.get(["aux.rz", "aux.ry", "phi"])
        ctrl.set(["aux.rz", "aux.ry", "phi"], q)
        ctrl.fmu.enterInitializationMode()
        ctrl.fmu.exitInitializationMode()
        names = ["aux.rz", "aux.ry", "phi", "aux.Fr"]
        status = ["disk.Fz", "disk.Fy", "recovery.state", "recovery.attempts", "recovery.force", "recovery.force_phase",
                  "recovery.contact_phase", "recovery.sigma"]
        contact_ref = rotor.vr["aux.in_contact"]
        rec = {k: [] for k in ["t"] + names + status + ["in_contact"]}
        steps = int(round(duration / step))
        lost = False
        for k in range(steps):
            t = k * step
            if eps_loss and not lost and t >= t_loss:
                rotor.set(["disk.eps"], [eps0 + eps_loss])
                lost = True
            if shake is not None:
                t0, amp, freq = shake
                s = t - t0
                w = 2 * math.pi * freq
                on = 0.0 <= s <= 1.0 / freq
                rotor.set(["base.rz", "base.vz"], [amp * math.sin(w * s) if on else 0.0, amp * w * math.cos(w * s) if on else 0.0])
            out = ctrl.get(["disk.Fz", "disk.Fy"])
            rotor.set(["disk.Fz", "disk.Fy"], out)
            y = rotor.get(["aux.rz", "aux.ry", "phi"])
            ctrl.set(["aux.rz", "aux.ry", "phi"], y)
            rotor.fmu.doStep(t, step)
            ctrl.fmu.doStep(t, step)
            if k % record_every == 0:
                r = rotor.get(names)
                c = ctrl.get(status)
                rec["t"].append(t + step)
                for n, v in zip(names + status, list(r) + list(c)):
                    rec[n].append(v)
                rec["in_contact"].append(bool(rotor.fmu.getBoolean([contact_ref])[0]))
        return {k: np.array(v) for k, v in rec.items()}
    finally:
        rotor.close()
        ctrl.close()


def simulate_rig(rotor_fmu, amb_fmu, controller_fmu, omega, eps, shake=(0.25, 0.4e-3, 20.0), duration=4.0, record_every=8):
    """The rig (rotor with the node-15 auxiliary bearing, two AMB FMUs, the PD + recovery
    controller), `eps` on the non-driven-end disk (disk4), one period of base shake along z."""
    rotor, ctrl = Slave(rotor_fmu, "rotor"), Slave(controller_fmu, "recovery")
    ambs = {b: Slave(amb_fmu, b) for b in ("amb_de", "amb_nde")}
    sensors = ["s5.rz", "s5.ry", "s11.rz", "s11.ry", "nde.rz", "nde.ry", "phi"]
    currents = ["amb_de.i_z", "amb_de.i_y", "amb_nde.i_z", "amb_nde.i_y"]
    try:
        rotor.set(["Omega", "disk4.eps", "disk4.eps_phase"], [omega, eps, 0.0])
        for b, amb in ambs.items():
            # No gravity in the rotor model: no gravity-compensation current (as simulate_rig.py).
            amb.set(["i_g"], [0.0])
        for x in [rotor, *ambs.values()]:
            x.fmu.enterInitializationMode()
            x.fmu.exitInitializationMode()
        ctrl.set(sensors, rotor.get(sensors))
        ctrl.fmu.enterInitializationMode()
        ctrl.fmu.exitInitializationMode()
        status = ["recovery.state", "recovery.attempts", "recovery.force", "recovery.force_phase", "recovery.contact_phase",
                  "recovery.sigma"]
        names = ["nde.rz", "nde.ry", "nde.Fr"]
        contact_ref = rotor.vr["nde.in_contact"]
        rec = {k: [] for k in ["t"] + names + status + ["in_contact"]}
        for k in range(int(round(duration / STEP))):
            t = k * STEP
            t0, amp, freq = shake
            s = t - t0
            w = 2 * math.pi * freq
            on = 0.0 <= s <= 1.0 / freq
            rotor.set(["base.rz", "base.vz"], [amp * math.sin(w * s) if on else 0.0, amp * w * math.cos(w * s) if on else 0.0])
            i = ctrl.get(currents)
            for j, (b, amb) in enumerate(ambs.items()):
                amb.set(["i_z", "i_y", "rz", "ry"], [i[2 * j], i[2 * j + 1]] + list(rotor.get([f"{b}.rz", f"{b}.ry"])))
                rotor.set([f"{b}.Fz", f"{b}.Fy"], amb.get(["Fz", "Fy"]))
            ctrl.set(sensors, rotor.get(sensors))
            for x in [rotor, *ambs.values(), ctrl]:
                x.fmu.doStep(t, STEP)
            if k % record_every == 0:
                rec["t"].append(t + STEP)
                for n, v in zip(names + status, list(rotor.get(names)) + list(ctrl.get(status))):
                    rec[n].append(v)
                rec["in_contact"].append(bool(rotor.fmu.getBoolean([contact_ref])[0]))
        out = {k: np.array(v) for k, v in rec.items()}
        out["aux.rz"], out["aux.ry"], out["aux.Fr"] = out["nde.rz"], out["nde.ry"], out["nde.Fr"]
        return out
    finally:
        for x in [rotor, ctrl, *ambs.values()]:
            x.close()


def summary(rec, clearance=0.8e-3, tail=0.5):
    """Figures of a run: final state, attempts, final force, contact in the last `tail` s."""
    t = rec["t"]
    last = t >= t[-1] - tail
    r = np.hypot(rec["aux.rz"], rec["aux.ry"])
    return {
        "state": STATE_NAMES[int(rec["recovery.state"][-1])],
        "attempts": int(rec["recovery.attempts"][-1]),
        "force": float(rec["recovery.force"][-1]),
        "force_phase": float(rec["recovery.force_phase"][-1]),
        "contact_phase": float(rec["recovery.contact_phase"][-1]),
        "contact_in_tail": bool(rec["in_contact"][last].any()),
        "max_r_tail": float(r[last].max()),
        "contact_ever": bool(rec["in_contact"].any()),
        "clearance": clearance,
    }


def write(rec, stem):
    out = ROOT / "target" / "recovery"
    out.mkdir(parents=True, exist_ok=True)
    keys = list(rec)
    data = np.column_stack([rec[k].astype(float) for k in keys])
    np.savetxt(out / f"{stem}.csv", data, delimiter=",", header=",".join(keys), comments="")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    t = rec["t"]
    ax[0].plot(t, np.hypot(rec["aux.rz"], rec["aux.ry"]) * 1e3, lw=0.5)
    ax[0].axhline(0.8, color="k", ls="--", lw=0.8)
    ax[0].set_ylabel("|r| at the auxiliary bearing [mm]")
    ax[1].plot(t, rec["aux.Fr"], lw=0.5)
    ax[1].set_ylabel("contact force [N]")
    ax[2].plot(t, rec["recovery.force"])
    ax[2].set_ylabel("|F_r| [N]")
    ax[3].plot(t, rec["recovery.state"], drawstyle="steps-post")
    ax[3].set_yticks(range(6), STATE_NAMES)
    ax[3].set_xlabel("t [s]")
    fig.suptitle(stem)
    fig.tight_layout()
    fig.savefig(out / f"{stem}.png", dpi=100)
    plt.close(fig)
    return out / f"{stem}.csv"


SCENARIOS = {
    # name: (speed, eps0, eps_loss, shake (t0, amplitude, frequency), known unbalance, phase error)
    # Known unbalance: the eccentricities of thesis Table 5.1 (180 rad/s) and Figure 5.9 (300
    # rad/s), contact started by one period of base shake. Unknown: mass loss at t = 0.5 s as in
    # thesis 5.2.4; at 300 rad/s the mass loss alone does not reach the clearance in this model
    # (the linear orbit is 0.26 mm), so a base shake at 0.75 s starts the contact.
    "disk180-known": (180, 0.266e-3, 0.0, (0.5, 0.3e-3, 20.0), True, 0.0),
    "disk180-unknown": (180, 0.02e-3, 0.38e-3, None, False, 0.0),
    "disk300-known": (300, 0.2e-3, 0.0, (0.5, 0.6e-3, 20.0), True, 0.0),
    "disk300-unknown": (300, 0.02e-3, 0.18e-3, (0.75, 0.6e-3, 20.0), False, 0.0),
    # Thesis Figure 5.10: F_d estimated 0.36 rad off, beyond e = 0.339 rad (5.7, Table 5.2).
    "disk180-phase-error": (180, 0.02e-3, 0.38e-3, None, False, 0.36),
}


def run_scenario(name, duration, workdir, step=STEP):
    speed, eps0, eps_loss, shake, known, error = SCENARIOS[name]
    rotor = export((ROOT / "configs" / "disk-contact.toml").read_text(), Path(workdir) / "rotor.fmu", ROTOR_SO)
    # Known unbalance: F_d is the unbalance force, at angle eps_phase = 0 in the rotating frame.
    text = disk_controller_text(speed, known_phase=0.0 if known else None, phase_error=error, max_attempts=1 if error else None)
    ctrl = export(text, Path(workdir) / f"{name}.fmu", CONTROLLER_SO)
    return simulate_disk(rotor, ctrl, float(speed), eps0, eps_loss=eps_loss, shake=shake, duration=duration, step=step)


RIG_SCENARIOS = {
    # name: (speed, eps on disk4, controller description, base shake) -- thesis 5.3.3. The
    # shakes were chosen so that the PD-controlled rig stays in contact without recovery
    # (checked by tests/test_recovery.py); at 226 rad/s a 20 Hz shake only bounces it once.
    "rig151": (151.0, 0.4e-3, "rig-recovery-controller.toml", (0.25, 0.4e-3, 20.0)),
    "rig226": (226.0, 0.285e-3, "rig-recovery-controller-226.toml", (0.25, 0.6e-3, 36.0)),
}


def run_rig_scenario(name, duration, workdir, recovery=True):
    """`recovery=False`: the same controller with a threshold no orbit reaches (PD only)."""
    speed, eps, config, shake = RIG_SCENARIOS[name]
    text = (ROOT / "configs" / config).read_text()
    if not recovery:
        text = text.replace("threshold = 0.75e-3", "threshold = 1.0")
    rotor = export((ROOT / "configs" / "rig-contact.toml").read_text(), Path(workdir) / "rig_rotor.fmu", ROTOR_SO)
    amb = export((ROOT / "configs" / "thesis-amb.toml").read_text(), Path(workdir) / "amb.fmu", AMB_SO)
    ctrl = export(text, Path(workdir) / f"{name}-{recovery}.fmu", CONTROLLER_SO)
    return simulate_rig(rotor, amb, ctrl, speed, eps, shake=shake, duration=duration)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=7.0)
    ap.add_argument("--only", nargs="*", default=list(SCENARIOS) + list(RIG_SCENARIOS))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.only:
            rec = run_scenario(name, args.duration, tmp) if name in SCENARIOS else run_rig_scenario(name, args.duration, tmp)
            path = write(rec, name)
            print(name, summary(rec), "->", path)
    return 0

