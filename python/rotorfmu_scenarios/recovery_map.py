"""Recovery map of thesis Figure 5.11 (thesis 5.3.3): which synchronous force F_r, by amplitude
and phase, brings the PD-controlled flexible rig out of a stable contact mode at the non-driven-end
auxiliary bearing (node 15) at Omega = 151 rad/s, with F_r applied (a) at the contact node 15
(station `nde`) or (b) through the non-driven-end magnetic bearing, node 12 (station `amb_nde`).

One simulation per grid point (amplitude x phase x station), as in the thesis:

  t = 0            the rig (target/fmu/rig_contact_rotor.fmu, two amb.fmu, the PD controller
                   rig_pd.fmu, wired as sweep.unbalance_point), eps = 0.4 mm on disk4
                   (phase 0), starts centred; the orbit is just inside the clearance
  t = 0.25 s       one period of base shake, 0.4 mm, 20 Hz along z (RIG_SCENARIOS["rig151"] of
                   scripts/scenario_recovery.py): contact at node 15, a periodic contact mode
  0.75 s .. 1 s    the amplitude of F_r ramps linearly from 0 to |F_r|, then is held
  1.5 s .. 1.75 s  the motion is assessed: `recovered` if the rotor never touches the auxiliary
                   bearing in the window, else `contact`; `air_gap` if the journal at node 12 (or 4)
                   reaches the AMB air gap first (the AMB FMU then refuses the step and the run
                   ends): with one auxiliary bearing in the model this takes the place of the
                   thesis's "new contact at other nodes" classes

Phase convention (what the columns `phase` mean): the master adds to the rotor's force input at
the chosen station the station-frame force

    F_z + j F_y = A(t) e^{j (phi + Omega h / 2 + phase)},

phi being the rotor FMU's `phi` output at the start of the step (the force is held over the step
of h = 1/8192 s, so phi is advanced to the middle of the hold, as the recovery controller does,
docs/RECOVERY.md). `phase` is thus the angle of F_r in the rotating frame, measured from the rotor
angle phi, i.e. from the unbalance of disk4 (eps_phase = 0): its force is m eps Omega^2 e^{j phi}
(docs/ROTOR.md). The thesis quotes angle(F_r) relative to the disturbance F_d; in our model
F_d = (H_15,14 / H_15,15) F_u is at angle(F_d) = -0.017 rad from the unbalance at 151 rad/s
(computed by `prediction()` from the receptances of configs/rig-pd.toml), so the two references
differ by that much. Tests check the convention against the FMU's own unbalance and
against the receptances (tests/test_recovery_map.py).

Prediction (thesis (5.10), (5.11a)): F_r = -F_d at node 15, F_r = -H_r F_d through node 12, i.e.
phase = angle(F_d) + pi and angle(F_d) + angle(H_r) + pi; amplitudes |F_d| and |H_r| |F_d|.

    .venv/bin/python scripts/recovery_map.py [--grid NA NP] [--duration 1.75] [--workers 2]
        [--stations nde amb_nde] [--speed 151|226] [--out target/recovery_map]

`--speed 226` is thesis Figure 5.12: eps = 0.285 mm on disk4 and the base shake of
RIG_SCENARIOS["rig226"] (0.6 mm, 36 Hz at 0.25 s; a 20 Hz shake bounces the rotor only once at
this speed), the same schedule and classes; output by default in target/recovery_map_226.

writes recovery_map.csv and recovery_map.png (Fig. 5.11 style: one panel per station, amplitude
over phase, a marker per class) and prints the optimum found vs predicted. The sweep runs through
scripts/sweep.py (a local Dask cluster, retries, one row per point); `recovery_point` and
`recovery_grid` are also usable as its plug-ins:

    .venv/bin/python scripts/sweep.py --point-function recovery_map:recovery_point \
        --points-function recovery_map:recovery_grid --grid 16 20 --duration 1.75
"""

import argparse
import cmath
import math
import os
import subprocess
import time
from pathlib import Path

from rotorfmu_scenarios import ROOT
from rotorfmu_scenarios import sweep  # the engine: FMU instances per worker, Dask run, CSV

STEP = sweep.STEP
OMEGA = 151.0
EPS_DISK4 = 0.4e-3
DISK4_MASS = 12.95  # configs/rig-contact.toml, disk4 [kg]
SHAKE = (0.25, 0.4e-3, 20.0)  # t0 [s], amplitude [m], frequency [Hz]: RIG_SCENARIOS["rig151"]
# The two speeds of thesis 5.3.3 (Figs. 5.11, 5.12): eps on disk4 [m] and the base shake that
# starts the contact mode, as scenario_recovery.RIG_SCENARIOS (at 226 rad/s a
# 20 Hz shake bounces the rotor once and it comes off; 0.6 mm at 36 Hz leaves it in contact).
SPEEDS = {
    151.0: {"eps": EPS_DISK4, "shake": SHAKE, "figure": "5.11"},
    226.0: {"eps": 0.285e-3, "shake": (0.25, 0.6e-3, 36.0), "figure": "5.12"},
}
# The thesis's timing (5.3.3); a point may override any of these (the test shortens them).
SCHEDULE = {"t_ramp0": 0.75, "t_ramp1": 1.0, "t_eval0": 1.5, "t_eval1": 1.75}
STATIONS = {"nde": "node 15 (contact node)", "amb_nde": "node 12 (magnetic bearing)"}
AMB_AIR_GAP = 1.2e-3  # s0 of configs/thesis-amb.toml [m]
# outcome: recovered (no contact in the assessment window), contact (contact in it), air_gap (the
# journal reached the magnetic bearing's air gap at node 12 or 4, where the AMB FMU refuses the
# step: the rotor would touch the magnet, which the thesis's rig protects with its auxiliary
# bearings; the analogue of the thesis's "additional contact at other auxiliary bearings").
CLASSES = ("recovered", "contact", "air_gap")
RESULT_COLUMNS = ["outcome", "recovered", "contact_fraction_eval", "peak_nde_eval", "contact_fraction_before_ramp",
                  "t_air_gap"]


def station_force(amplitude, phase, phi, omega=OMEGA, step=STEP):
    """(F_z, F_y) of F_r = amplitude e^{j phase} in the rotating frame, held over one step that
    starts at rotor angle phi: rotated to the middle of the hold (see the module docstring)."""
    angle = phi + 0.5 * omega * step + phase
    return amplitude * math.cos(angle), amplitude * math.sin(angle)


def ramp(t, t0, t1):
    """0 before t0, 1 after t1, linear between."""
    if t <= t0:
        return 0.0
    if t >= t1:
        return 1.0
    return (t - t0) / (t1 - t0)


def simulate(params, duration, record=None):
    """One run of the rig with F_r. params: amplitude [N], phase [rad], station ('nde' or
    'amb_nde'); optional Omega, eps (on disk4), shake (t0, amplitude, frequency; None for none)
    and the SCHEDULE keys. `record`: a dict that receives t, nde.rz, nde.ry, phi, in_contact at
    every step (for the tests). Returns the RESULT_COLUMNS."""
    from fmpy.fmi1 import FMICallException

    station = params["station"]
    # disk4 (node 14, not a map station): the convention check against the FMU's own unbalance.
    if station not in STATIONS and station != "disk4":
        raise ValueError(f"station {station!r}: expected one of {sorted(STATIONS)} (or disk4)")
    amplitude, phase = float(params["amplitude"]), float(params["phase"])
    omega = float(params.get("Omega", OMEGA))
    eps = float(params.get("eps", EPS_DISK4))
    shake = params.get("shake", SHAKE)
    if "shake_amplitude" in params:  # a grid point's scalar columns (a CSV cell holds no tuple)
        shake = (SHAKE[0], float(params["shake_amplitude"]), float(params["shake_frequency"]))
    sched = {k: float(params.get(k, v)) for k, v in SCHEDULE.items()}
    if not sched["t_ramp0"] <= sched["t_ramp1"] <= sched["t_eval0"] < sched["t_eval1"]:
        raise ValueError(f"schedule {sched}: need t_ramp0 <= t_ramp1 <= t_eval0 < t_eval1")
    if duration + 0.5 * STEP < sched["t_eval1"]:
        raise ValueError(f"duration {duration} s ends before the assessment window ends (t_eval1 = {sched['t_eval1']} s)")

    instances = []
    initialized = False
    try:
        rotor, rr = sweep._instance("rig_contact_rotor", "rotor")
        instances.append(rotor)
        ambs = {}
        for bearing in sweep.BEARINGS:
            ambs[bearing] = sweep._instance("amb", bearing)
            instances.append(ambs[bearing][0])
        pd, pr = sweep._instance("rig_pd", "pd")
        instances.append(pd)
        for slave in instances:
            slave.setupExperiment(startTime=0.0)
        for amb, ar in ambs.values():
            amb.setReal([ar["i_g"]], [0.0])  # no gravity in the rotor model (as sweep.py)
        rotor.setReal([rr["Omega"], rr["disk4.eps"], rr["disk4.eps_phase"]], [omega, eps, 0.0])
        for slave in instances:
            slave.enterInitializationMode()
        for slave in instances:
            slave.exitInitializationMode()
        initialized = True

        sensors = [f"{s}.r{a}" for s in sweep.BEARINGS.values() for a in "zy"]
        journals = [f"{b}.r{a}" for b in sweep.BEARINGS for a in "zy"]
        rotor_out = [rr[n] for n in sensors + journals + ["nde.rz", "nde.ry", "phi"]]
        contact_ref = [rr["nde.in_contact"]]
        bearing_in = {b: [rr[f"{b}.Fz"], rr[f"{b}.Fy"]] for b in sweep.BEARINGS}
        nde_in = [rr["nde.Fz"], rr["nde.Fy"]]
        disk4_in = [rr["disk4.Fz"], rr["disk4.Fy"]]
        base_in = [rr["base.rz"], rr["base.vz"]]
        pd_in = [pr[n] for n in sensors]
        pd_out = [pr[f"{b}.i_{a}"] for b in sweep.BEARINGS for a in "zy"]
        amb_in = {b: [ar[n] for n in ("rz", "ry", "i_z", "i_y")] for b, (amb, ar) in ambs.items()}
        amb_out = {b: [ar["Fz"], ar["Fy"]] for b, (amb, ar) in ambs.items()}

        n_eval = n_eval_contact = n_before = n_before_contact = 0
        peak_eval = 0.0
        t_air_gap = -1.0
        for k in range(int(round(duration / STEP))):
            t = k * STEP
            y = rotor.getReal(rotor_out)
            in_contact = bool(rotor.getBoolean(contact_ref)[0])
            if record is not None:
                for key, v in zip(("t", "nde.rz", "nde.ry", "phi", "in_contact"), (t, y[8], y[9], y[10], in_contact)):
                    record.setdefault(key, []).append(v)
            # Classification on the state at the communication point t (the step's start).
            if sched["t_eval0"] <= t < sched["t_eval1"]:
                n_eval += 1
                n_eval_contact += in_contact
                peak_eval = max(peak_eval, math.hypot(y[8], y[9]))
            elif sched["t_ramp0"] - 0.25 <= t < sched["t_ramp0"]:
                n_before += 1
                n_before_contact += in_contact
            if shake is not None:
                t0, amp, freq = shake
                s, w = t - t0, 2.0 * math.pi * freq
                on = 0.0 <= s <= 1.0 / freq
                rotor.setReal(base_in, [amp * math.sin(w * s) if on else 0.0, amp * w * math.cos(w * s) if on else 0.0])
            fz, fy = station_force(amplitude * ramp(t, sched["t_ramp0"], sched["t_ramp1"]), phase, y[10], omega)
            currents = pd.getReal(pd_out)
            for j, bearing in enumerate(sweep.BEARINGS):
                amb, _ = ambs[bearing]
                f = amb.getReal(amb_out[bearing])
                if bearing == station:
                    f = [f[0] + fz, f[1] + fy]
                rotor.setReal(bearing_in[bearing], f)
                amb.setReal(amb_in[bearing], [y[4 + 2 * j], y[5 + 2 * j], currents[2 * j], currents[2 * j + 1]])
            rotor.setReal(nde_in, [fz, fy] if station == "nde" else [0.0, 0.0])
            if station == "disk4":
                rotor.setReal(disk4_in, [fz, fy])
            pd.setReal(pd_in, y[0:4])
            try:
                for slave in instances:
                    slave.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            except FMICallException:
                # The AMB FMU discards a step whose journal displacement reaches its air gap (its
                # log names it); anything else is a failed point.
                if max(math.hypot(y[4], y[5]), math.hypot(y[6], y[7])) < 0.9 * AMB_AIR_GAP:
                    raise
                t_air_gap = t
                break
        air_gap = t_air_gap >= 0.0
        recovered = not air_gap and n_eval_contact == 0
        return {
            "outcome": "air_gap" if air_gap else ("recovered" if recovered else "contact"),
            "recovered": 1.0 if recovered else 0.0,
            "contact_fraction_eval": n_eval_contact / max(n_eval, 1),
            "t_air_gap": t_air_gap,
            "peak_nde_eval": peak_eval,
            "contact_fraction_before_ramp": n_before_contact / max(n_before, 1),
        }
    except FMICallException as e:
        raise sweep.PointFailed(f"point {params.get('index')}: {e}") from None
    finally:
        for slave in instances:
            if initialized:
                try:
                    slave.terminate()
                except FMICallException:
                    pass
            slave.freeInstance()


def recovery_point(params, duration):
    """The sweep.py plug-in: f(params, duration) -> dict of floats."""
    return simulate(params, duration)


def grid(n_amp, n_phase, stations=tuple(STATIONS), amp_max=None, schedule=None, omega=OMEGA):
    """n_amp amplitudes evenly spaced in (0, amp_max[station]] x n_phase phases in [0, 2 pi) per
    station, at the speed `omega` (a key of SPEEDS). Default amp_max: 2.2 |F_d| at node 15 and
    2.2 |H_r| |F_d| through node 12 (the predicted optimal force times 2.2)."""
    case = speed_case(omega)
    pred = prediction(omega, case["eps"])
    points = []
    for station in stations:
        top = (amp_max or {}).get(station, 2.2 * pred[station]["amplitude"])
        for i in range(n_amp):
            for j in range(n_phase):
                p = {"index": len(points), "station": station, "amplitude": top * (i + 1) / n_amp,
                     "phase": 2.0 * math.pi * j / n_phase}
                if omega != OMEGA:  # the 151 rad/s points keep their columns (the CSV of Fig. 5.11)
                    p.update({"Omega": omega, "eps": case["eps"], "shake_amplitude": case["shake"][1],
                              "shake_frequency": case["shake"][2]})
                p.update(schedule or {})
                points.append(p)
    return points


def speed_case(omega):
    for speed, case in SPEEDS.items():
        if abs(speed - omega) < 1e-9:
            return case
    raise ValueError(f"speed {omega} rad/s: the map is set up for {sorted(SPEEDS)} rad/s (thesis 5.3.3)")


def recovery_grid(args):
    """The sweep.py plug-in for --points-function (its --grid NA NP)."""
    na, nphase = args.grid or (16, 20)
    return grid(na, nphase)


def forward_receptance(source, target, omega=OMEGA, config=ROOT / "configs" / "rig-pd.toml"):
    """Rotating-frame receptance [m/N] from a forward synchronous force at station `source` to the
    displacement at `target`, from `rotorfmu frf` on the PD-equivalent rig (continuous bearings
    k = 1 MN/m, d = 3500 Ns/m): for the isotropic rotor the forward receptance is
    H_zz + j H_yz of a z force (the y force is the z force turned by 90 deg), as
    rotorsim::unbalance::forward_receptance."""
    exe = ROOT / "target" / "release" / "rotorfmu"
    f = omega / (2.0 * math.pi)
    done = subprocess.run([str(exe), "frf", str(config), "--from", source, "--to", target, "--speed", repr(omega),
                           "--freqs", f"{f!r}:{f!r}:1"], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"rotorfmu frf --from {source} --to {target}: {done.stderr.strip()}")
    row = dict(zip(*[line.split(",") for line in done.stdout.strip().splitlines()[:2]]))
    h_zz = complex(float(row["re_zz"]), float(row["im_zz"]))
    h_yz = complex(float(row["re_yz"]), float(row["im_yz"]))
    return h_zz + 1j * h_yz


_PREDICTION = {}


def prediction(omega=OMEGA, eps=EPS_DISK4):
    """Optimal F_r of (5.10) in this model: F_d = (H_15,14 / H_15,15) F_u, F_u = m eps Omega^2
    at angle 0; node 15: F_r = -F_d; node 12: F_r = -H_r F_d, H_r = H_15,15 / H_15,12."""
    key = (omega, eps)
    if key not in _PREDICTION:
        h_aa = forward_receptance("nde", "nde", omega)
        h_am = forward_receptance("amb_nde", "nde", omega)
        h_au = forward_receptance("disk4", "nde", omega)
        f_u = DISK4_MASS * eps * omega ** 2
        f_d = h_au / h_aa * f_u
        h_r = h_aa / h_am
        _PREDICTION[key] = {
            "F_u": f_u, "F_d": f_d, "H_r": h_r, "H_15_15": h_aa, "H_15_12": h_am,
            "nde": {"amplitude": abs(f_d), "phase": cmath.phase(-f_d) % (2 * math.pi)},
            "amb_nde": {"amplitude": abs(h_r * f_d), "phase": cmath.phase(-h_r * f_d) % (2 * math.pi)},
        }
    return _PREDICTION[key]


# The thesis's optimal phases (5.3.3): at the contact node pi (F_r = -F_d), through the magnetic
# bearing (5.11a) 3.61 rad at 151 rad/s and (5.11b) 3.01 rad at 226 rad/s.
THESIS_BY_SPEED = {
    151.0: {"nde": {"phase": math.pi, "note": "|F_r| = |F_d|, angle pi"},
            "amb_nde": {"phase": 3.61, "note": "(5.11a) 3.61 rad, 3-4 times the node-15 minimum force"}},
    226.0: {"nde": {"phase": math.pi, "note": "|F_r| = |F_d| (189 N), angle pi"},
            "amb_nde": {"phase": 3.01, "note": "(5.11b) 3.01 rad, 3-4 times the node-15 minimum force"}},
}
THESIS = THESIS_BY_SPEED[OMEGA]


def optimum(rows, station, near_amplitude=None):
    """The map's optimum: the smallest amplitude that recovers (with the recovering phases at it)
    and the centre of the recovery region in the complex F_r plane, the centroid of the
    recovering grid points F_r = A e^{j phase} weighted by A (the polar grid's area element), so
    that a round region centred on -F_d (thesis (5.7): recovery where |F_d + F_r| < F_dmin) gives
    back -F_d. `near_amplitude`: also the circular mean of the recovering phases in the grid's
    amplitude row nearest to it (the phase of the region's middle at the predicted |F_r|)."""
    ok = [r for r in rows if r["station"] == station and r.get("status", "ok") == "ok"]
    rec = [r for r in ok if r["recovered"] == 1.0]
    if not rec:
        return None
    a_min = min(r["amplitude"] for r in rec)
    below = [a for a in {r["amplitude"] for r in ok} if a < a_min]
    weights = [r["amplitude"] for r in rec]
    centre = sum(w * w * cmath.exp(1j * r["phase"]) for w, r in zip(weights, rec)) / sum(weights)
    return {"min_amplitude": a_min, "max_failing_below": max(below) if below else 0.0,
            "phases_at_min": sorted(r["phase"] for r in rec if r["amplitude"] == a_min),
            "centre": centre, "n_recovered": len(rec), "n": len(ok),
            "n_air_gap": sum(r.get("outcome") == "air_gap" for r in ok), **row_centre(rec, ok, near_amplitude)}


def row_centre(rec, ok, near_amplitude):
    if near_amplitude is None:
        return {}
    row = min({r["amplitude"] for r in ok}, key=lambda a: abs(a - near_amplitude))
    phases = [r["phase"] for r in rec if r["amplitude"] == row]
    if not phases:
        return {"row_amplitude": row, "row_phase": None, "row_phases": []}
    mean = cmath.phase(sum(cmath.exp(1j * x) for x in phases)) % (2 * math.pi)
    return {"row_amplitude": row, "row_phase": mean, "row_phases": sorted(phases)}


def plot(rows, path, pred, omega=OMEGA):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stations = [s for s in STATIONS if any(r["station"] == s for r in rows)]
    fig, axes = plt.subplots(len(stations), 1, figsize=(8.6, 3.3 * len(stations)), squeeze=False)
    for ax, station in zip(axes[:, 0], stations):
        ok = [r for r in rows if r["station"] == station and r.get("status", "ok") == "ok"]
        for cls, marker, label in [("contact", "s", "contact unchanged"), ("recovered", "o", "recovered (contact-free)"),
                                   ("air_gap", "x", "journal reached the AMB air gap")]:
            pts = [r for r in ok if r["outcome"] == cls]
            if not pts:
                continue
            style = {"c": "0.45"} if cls == "air_gap" else {"facecolors": "k" if cls == "contact" else "none", "edgecolors": "k"}
            ax.scatter([r["phase"] / math.pi for r in pts], [r["amplitude"] for r in pts], marker=marker, s=20,
                       linewidths=0.8, label=label, **style)
        bad = [r for r in rows if r["station"] == station and r.get("status", "ok") != "ok"]
        if bad:
            ax.scatter([r["phase"] / math.pi for r in bad], [r["amplitude"] for r in bad], marker="+", c="r", label="failed run")
        p = pred[station]
        ax.plot([p["phase"] / math.pi], [p["amplitude"]], "r*", ms=13, label="prediction (5.10), this model")
        o = optimum(rows, station)
        if o:
            ax.plot([cmath.phase(o["centre"]) % (2 * math.pi) / math.pi], [abs(o["centre"])], "gD", ms=8,
                    label="centre of the recovery region")
        ax.axvline(THESIS_BY_SPEED[omega][station]["phase"] / math.pi, color="b", ls="--", lw=0.9, label="thesis optimal phase")
        ax.set_xlim(-0.05, 2.0)
        ax.set_xlabel("angle(F_r) from the unbalance [pi rad]")
        ax.set_ylabel("|F_r| [N]")
        ax.set_title(f"F_r at {STATIONS[station]}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"Recovery map, rig PD, Omega = {omega:g} rad/s (thesis Fig. {speed_case(omega)['figure']})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", type=int, nargs=2, default=(16, 20), metavar=("NA", "NP"), help="amplitudes x phases per station")
    ap.add_argument("--duration", type=float, default=SCHEDULE["t_eval1"], help="simulated seconds per point")
    ap.add_argument("--stations", nargs="+", default=list(STATIONS), choices=list(STATIONS))
    ap.add_argument("--speed", type=float, default=OMEGA, choices=sorted(SPEEDS),
                    help="Omega [rad/s]: 151 (Fig. 5.11, eps 0.4 mm) or 226 (Fig. 5.12, eps 0.285 mm)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--retries", type=int, default=2)
    ap.add_argument("--scheduler", help="a running Dask scheduler (default: a local cluster)")
    ap.add_argument("--out", help="output folder (default target/recovery_map, target/recovery_map_226 at 226 rad/s)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    if args.duration < SCHEDULE["t_eval1"]:
        ap.error(f"--duration {args.duration}: must reach the end of the assessment window, {SCHEDULE['t_eval1']} s")
    omega = args.speed
    pred = prediction(omega, speed_case(omega)["eps"])
    points = grid(*args.grid, stations=args.stations, omega=omega)
    out = Path(args.out or ROOT / "target" / ("recovery_map" if omega == OMEGA else f"recovery_map_{omega:g}"))
    out.mkdir(parents=True, exist_ok=True)
    client, cluster = sweep.make_client(args.scheduler, args.workers)
    if cluster is None:
        sweep.upload_package(client)
    try:
        start = time.perf_counter()
        rows = sweep.run_sweep(recovery_point, points, args.duration, client, args.retries, not args.no_progress)
        wall = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    sweep.write_csv(rows, out / "recovery_map.csv")
    plot(rows, out / "recovery_map.png", pred, omega)
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} points of {args.duration} s in {wall:.0f} s wall clock; {len(failed)} failed; wrote "
          f"{out / 'recovery_map.csv'} and {out / 'recovery_map.png'}")
    print(f"Omega = {omega:g} rad/s, model: F_u = {pred['F_u']:.1f} N, F_d = {abs(pred['F_d']):.1f} N at {cmath.phase(pred['F_d']):+.3f} rad, "
          f"H_r = {abs(pred['H_r']):.3f} e^j{cmath.phase(pred['H_r']):.3f}")
    for station in args.stations:
        p = pred[station]
        o = optimum(rows, station, p["amplitude"])
        found = (f"smallest recovering |F_r| = {o['min_amplitude']:.1f} N (next below: {o['max_failing_below']:.1f} N) at phases "
                 f"{[round(x, 2) for x in o['phases_at_min']]}; centre of the recovery region {abs(o['centre']):.1f} N at "
                 f"{cmath.phase(o['centre']) % (2 * math.pi):.2f} rad ({o['n_recovered']}/{o['n']} recover, "
                 f"{o['n_air_gap']} reach the AMB air gap); at {o['row_amplitude']:.1f} N the recovering phases are "
                 f"{[round(x, 2) for x in o['row_phases']]}, centre {o['row_phase'] if o['row_phase'] is None else round(o['row_phase'], 2)} rad") if o else "no point recovers"
        print(f"{station}: {found}; predicted |F_r| = {p['amplitude']:.1f} N at {p['phase']:.2f} rad; thesis {THESIS_BY_SPEED[omega][station]['note']}")
    return 1 if failed else 0

