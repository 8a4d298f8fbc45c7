"""Calibrate the node positions and disk nodes of the thesis rig model (configs/rig-pd.toml and configs/rig.toml).

The thesis (2.1, Tables 2.1/2.2, Fig. 2.11) gives the rotor's masses and inertias and four of the
five Omega = 0 eigenfrequencies with PD bearings k = 1 MN/m, d = 3500 Ns/m, but neither the node
positions nor which nodes carry the disks. This script searches for them by calling the CLI
(`rotorfmu modes`, `rotorfmu frf`) on generated TOML files. See docs/RIG.md.

Parameters. Only nodes that carry something matter: the "anchor" nodes 1 (coupling, x = 0),
4 and 12 (AMBs), 5 and 11 (sensors), 15 (NDE sensor / auxiliary bearing, x = 2.14 m) and the four
disk nodes. The free parameters are the gaps between consecutive anchors (summing to 2.14 m);
the unloaded nodes inside a gap are spaced evenly (they only refine the mesh). Every one of the
14 elements must lie in [LMIN, LMAX].

  stage 1  for every assignment of the four disks to nodes in DISK_CANDIDATES, fit the gaps to
           the damped frequencies of modes 1, 2, 4, 5 (12.76, 18.84, 69.58, 158.49 Hz) from
           seeded random starts (scipy least_squares), with modes 1-5 required to be damped
           (zeta >= ZETA_MIN: the rig ran stably on these bearings);
  stage 2  from every stage-1 layout that fits (all four within TOL_FREQ), minimise the misfit
           to the synchronous receptances of thesis Table 5.4 (node 15 -> 15 and node 12 -> 15
           at 151 and 226 rad/s) with the four frequencies held within +-TOL_FREQ (SLSQP);
  output   configs/rig-pd.toml and configs/rig.toml (the stage-2 optimum, on bearings and free), /tmp/rig/calibration.json (both fits).

Receptance reading (docs/RIG.md): Table 5.4 is the rotating-frame transfer function of eq. (5.8),
w = H F with w = (q_z + j q_y) e^{-j Omega t}: the response to a synchronous forward-rotating
force. For this isotropic rotor it is H_zz + j H_yz of `rotorfmu frf` (z force -> z and y
displacement) at f = Omega / 2 pi; `--check-convention` shows that this combination peaks at the
forward whirl frequencies (H_zz - j H_yz at the backward ones). `--reading zz` fits H_zz instead.

Reproducible: fixed seeds, deterministic optimisers, a snapshot of the CLI for the search.
  .venv/bin/python scripts/calibrate_rig.py            # full search (~20 min on 2 cores)
  .venv/bin/python scripts/calibrate_rig.py --quick    # 2 starts per assignment
  .venv/bin/python scripts/calibrate_rig.py --disks 2,6,9,14   # one assignment
  .venv/bin/python scripts/calibrate_rig.py --report   # evaluate configs/rig-pd.toml
"""

import argparse
import cmath
import itertools
import json
import math
import os
import shutil
import subprocess
import tempfile
import time
from multiprocessing import Pool

import numpy as np
from scipy.optimize import least_squares, minimize

from rotorfmu_scenarios import ROOT

CLI_LIVE = os.path.join(ROOT, "target", "release", "rotorfmu")
CLI = CLI_LIVE
SCRATCH = "/tmp/rig"

# ---- the rig (thesis Table 2.1, SPEC.md section 3) ----------------------------------------------
L_TOTAL = 2.14
D_SHAFT = 0.05
M_SHAFT = 32.98
RHO = M_SHAFT / (L_TOTAL * math.pi * (D_SHAFT / 2) ** 2)  # 7848.6 kg/m^3
DISK = dict(mass=12.95, Id=49.9e-3, Ip=97.1e-3)
CORE = dict(mass=7.99, Id=16.5e-3, Ip=28.2e-3)
K_MB, D_MB, K_S = 1.0e6, 3500.0, 2.386e6
AMB_NODES, SENSOR_NODES, N_NODES = (4, 12), (5, 11), 15
FIXED_ANCHORS = (1, 4, 5, 11, 12, 15)

F_TARGET = np.array([12.76, 18.84, 69.58, 158.49])  # modes 1, 2, 4, 5 at Omega = 0 [Hz]
TARGET_MODES = (1, 2, 4, 5)
# Internal (material and joint) damping of the shaft, viscous (2.35): damping ratio eta_v w / 2,
# 0.0094 at the 752 Hz bending mode, 3e-4 at 25 Hz. Without it the non-collocated PD bearings
# destabilise the 752 Hz mode (spillover), which the rig did not show (docs/RIG.md).
ETA_V = 4.0e-6
FMU_MODES = 20
# Appended to rig.toml to give configs/rig-contact.toml (the rig with its non-driven-end
# auxiliary bearing inside the rotor FMU; fmu-rotor checks that the two agree).
RIG_CONTACT_TABLE = """# --- configs/rig-contact.toml only: everything above is configs/rig.toml verbatim (a test checks
# it); the non-driven-end auxiliary bearing at node 15 (thesis 4.5), integrated inside the FMU.
[[model.contacts]]
station = "nde"
clearance = 0.825e-3           # s_c [m]
mu = 0.15
beta = 0.98
"""  # retained modes of configs/rig.toml (the free rotor of the FMU)
TOL_FREQ = 0.005  # stage-2 band on each relative frequency error (the brief asks for 2 %)
LMIN, LMAX = 0.05, 0.30
ZETA_MIN = 0.002

# Table 5.4 (OCR). Magnitudes and the H_AJ,MB phases are legible; the H_AJ,AJ phases are restored
# from Hr = H_AJ,AJ / H_AJ,MB = 3.88 e^{j0.47} and 3.22 e^{-j0.13}, which also give the optimal
# recovery-force phases 3.61 and 3.01 rad of eq. (5.11).
OMEGAS = (151.0, 226.0)
H_TARGET = {
    ("nde", "nde", 151.0): cmath.rect(5.64e-6, -2.64),
    ("amb_nde", "nde", 151.0): cmath.rect(1.45e-6, -3.11),
    ("nde", "nde", 226.0): cmath.rect(1.39e-6, -3.07),
    ("amb_nde", "nde", 226.0): cmath.rect(4.32e-7, -2.94),
}
PHASE_WEIGHT = 1.0  # residuals per receptance: ln|H/H_t| and PHASE_WEIGHT * (arg H - arg H_t) [rad]
READING = "forward"  # or "zz"
FREQ_DEF = "damped"  # the thesis values taken as damped frequencies Im(lambda)/2pi, or "abs": |lambda|/2pi

# Candidate disk nodes: not the coupling (1), the AMB cores (4, 12), the sensor targets (5, 11) or
# the NDE sensor / auxiliary-bearing journal (15). Disks are numbered disk1..disk4 from the drive end.
DISK_CANDIDATES = (2, 3, 6, 7, 8, 9, 10, 13, 14)


def rig_toml(lengths, disk_nodes, header="", pd_bearings=True):
    """The rig description (docs/ROTOR_CONFIG.md format) for element lengths and disk nodes.

    With pd_bearings the two AMBs are PD-equivalent linear bearings (the calibration target,
    configs/rig-pd.toml); without, the rotor is free and the AMB forces come in through the
    stations (configs/rig.toml, the rotor FMU of the closed loop), reduced to FMU_MODES modes."""
    x = np.concatenate([[0.0], np.cumsum(lengths)])
    o = [header.rstrip("\n") + "\n\n" if header else ""]
    o.append('fmu = "rotor"\n')
    if pd_bearings:
        o.append('model_name = "Thesis test rig on PD-equivalent bearings k = 1 MN/m, d = 3500 Ns/m"\n\n')
    else:
        o.append('model_name = "Thesis test rig rotor, free: the AMB forces come in at amb_de and amb_nde"\n\n')
    o.append("[model]\ntheory = \"timoshenko\"          # shear factor: the solid-section default\n")
    o.append(f"eta_v = {ETA_V:.1e}                  # internal damping of the built-up rotor [s]; see docs/RIG.md (spillover)\n\n")
    if not pd_bearings:
        o.append(f"[model.reduction]\nmodes = {FMU_MODES}                     # 4 rigid-body + 16 bending modes: 8 per plane, up to 752 Hz\n\n")
    o.append("[[model.materials]]\nname = \"steel\"\nE = 206.4e9\n")
    o.append(f"rho = {RHO:.1f}                   # shaft mass 32.98 kg for 2.14 m x 50 mm\nnu = 0.3\n\n")
    o.append("# 14 one-element segments -> nodes 1..15 at x [m]:\n")
    o.append("#   " + "  ".join(f"{i + 1}:{xi:.4f}" for i, xi in enumerate(x[:8])) + "\n")
    o.append("#   " + "  ".join(f"{i + 9}:{xi:.4f}" for i, xi in enumerate(x[8:])) + "\n")
    for i, L in enumerate(lengths):
        o.append(f"[[model.shaft]]                # element {i + 1}: node {i + 1} -> {i + 2}\n")
        o.append(f"length = {float(L)!r}\nouter_diameter = 0.05\nelements = 1\nmaterial = \"steel\"\n\n")
    for i, n in enumerate(disk_nodes):
        o.append(f"[[model.disks]]                # x = {x[n - 1]:.4f} m\n")
        o.append(f"name = \"disk{i + 1}\"\nnode = {n}\nmass = {DISK['mass']}\n")
        o.append(f"Id = {DISK['Id']:.4g}                   # diametral [kg m^2]\n")
        o.append(f"Ip = {DISK['Ip']:.4g}                   # polar [kg m^2]\n\n")
    for n in AMB_NODES:
        o.append(f"[[model.disks]]                # AMB rotor core (lamination stack), x = {x[n - 1]:.4f} m;"
                 " unnamed, so no unbalance inputs\n")
        o.append(f"node = {n}\nmass = {CORE['mass']}\n")
        o.append(f"Id = {CORE['Id']:.4g}                   # diametral [kg m^2]\n")
        o.append(f"Ip = {CORE['Ip']:.4g}                   # polar; Table 2.1's order is unclear in the OCR, but a"
                 " 0.175 m core has Ip ~ m r^2/2 = 0.0306, so the larger value is the polar one\n\n")
    for n, s in zip(AMB_NODES, SENSOR_NODES) if pd_bearings else ():
        o.append(f"[[model.bearings]]             # PD-equivalent AMB, (2.43)-(2.45): force at node {n},"
                 f" PD law on the displacement at sensor node {s}\n")
        o.append(f"node = {n}\nsensor_node = {s}\n")
        o.append(f"k = {K_MB + K_S:.4e}                # k_MB + k_s = k_i k_p, on the sensor displacement\n")
        o.append(f"d = {D_MB}                     # d_MB = k_i k_d, on the sensor velocity\n")
        o.append(f"k_s = {K_S:.4e}              # the magnet's negative stiffness at node {n} (thesis AMB, SPEC 4)\n\n")
    stations = [("coupling", 1, "load"), ("amb_de", 4, "amb"), ("s5", 5, "sensor"), ("s11", 11, "sensor"),
                ("amb_nde", 12, "amb"), ("nde", 15, "aux")]
    stations += [(f"disk{i + 1}", n, "disk") for i, n in enumerate(disk_nodes)]
    for name, n, role in stations:
        o.append(f"[[model.stations]]\nname = \"{name}\"\nnode = {n}\nrole = \"{role}\"\n\n")
    return "".join(o).rstrip("\n") + "\n"


def run(args, retries=12):
    """One CLI call; waits and retries while the binary is being rebuilt."""
    err = ""
    for _ in range(retries):
        try:
            p = subprocess.run([CLI] + args, capture_output=True, text=True)
        except OSError as e:  # binary missing or busy
            err = str(e)
            time.sleep(5)
            continue
        if p.returncode == 0:
            return p.stdout
        if p.returncode < 0:
            err = p.stderr
            time.sleep(5)
            continue
        raise RuntimeError(f"{' '.join(args)}: {p.stderr.strip()}")
    raise RuntimeError(f"{' '.join(args)}: failed {retries} times: {err}")


def modes_of(path, count=6):
    """[(damped freq_hz, zeta)] of the physical modes at Omega = 0 (the z/y pairs: every other row)."""
    rows = []
    for line in run(["modes", path, "--modes", str(2 * count)]).splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0].isdigit():
            rows.append((float(parts[1]), float(parts[2])))
    return rows[0::2]


def receptances(path):
    """{(from, to, Omega): (H_zz + j H_yz, H_zz)} at the synchronous frequency Omega / 2 pi."""
    out = {}
    for frm in ("nde", "amb_nde"):
        for om in OMEGAS:
            f = om / (2 * math.pi)
            text = run(["frf", path, "--from", frm, "--to", "nde", "--speed", repr(om), "--freqs", f"{f!r}:{f!r}:1"])
            v = [float(s) for s in text.splitlines()[1].split(",")]
            hzz, hyz = complex(v[1], v[2]), complex(v[3], v[4])
            out[(frm, "nde", om)] = (hzz + 1j * hyz, hzz)
    return out


def receptance_residual(h):
    r = []
    for key, ht in H_TARGET.items():
        hm = h[key][0] if READING == "forward" else h[key][1]
        r.append(math.log(abs(hm) / abs(ht)))
        r.append(PHASE_WEIGHT * math.remainder(cmath.phase(hm) - cmath.phase(ht), 2 * math.pi))
    return np.array(r)


class Layout:
    """A disk assignment; maps anchor gaps to the 14 element lengths and evaluates them."""

    def __init__(self, disk_nodes):
        self.disk_nodes = tuple(disk_nodes)
        self.anchors = sorted(set(FIXED_ANCHORS) | set(self.disk_nodes))
        self.n_el = np.diff(self.anchors)  # elements per gap
        fd, self.path = tempfile.mkstemp(suffix=".toml", dir=SCRATCH)
        os.close(fd)
        self.cache = {}

    def lengths(self, gaps):
        g = L_TOTAL * np.asarray(gaps, float) / np.sum(gaps)
        return np.repeat(g / self.n_el, self.n_el)

    def gap_bounds(self):
        return [(n * LMIN, n * LMAX) for n in self.n_el]

    def evaluate(self, gaps, receptance=False):
        L = self.lengths(gaps)
        key = tuple(np.round(L, 13))
        e = self.cache.get(key)
        if e is None or (receptance and "rec" not in e):
            with open(self.path, "w") as fh:
                fh.write(rig_toml(L, self.disk_nodes))
            if e is None:
                try:
                    m = modes_of(self.path)
                except RuntimeError:
                    m = []
                if len(m) >= 5:
                    f = np.array([m[k - 1][0] / (1.0 if FREQ_DEF == "damped" else math.sqrt(1 - m[k - 1][1] ** 2))
                                  for k in TARGET_MODES])
                    err = f / F_TARGET - 1.0
                    e = dict(err=err, zmin=min(z for _, z in m[:5]), modes=m)
                else:
                    e = dict(err=np.ones(4), zmin=-1.0, modes=m)
            if receptance:
                try:
                    e["rec"] = receptance_residual(receptances(self.path))
                except RuntimeError:
                    e["rec"] = np.full(8, 10.0)
            self.cache[key] = e
        return e

    def bound_penalty(self, gaps):
        L = self.lengths(gaps)
        return 10.0 * (np.maximum(0.0, LMIN - L) + np.maximum(0.0, L - LMAX))

    def summary(self, g, **extra):
        e = self.evaluate(g, receptance=True)
        L = self.lengths(g)
        return dict(disk_nodes=list(self.disk_nodes), lengths=L.tolist(),
                    x=np.concatenate([[0.0], np.cumsum(L)]).tolist(), errors=e["err"].tolist(),
                    max_err=float(np.max(np.abs(e["err"]))), zeta_min=e["zmin"], modes=e["modes"],
                    rec_residual=e["rec"].tolist(), rec_cost=float(np.sum(e["rec"] ** 2)),
                    in_bounds=bool(np.all(L >= LMIN - 1e-6) and np.all(L <= LMAX + 1e-6)), **extra)

    def close(self):
        try:
            os.remove(self.path)
        except OSError:
            pass


def stage1(disk_nodes, starts, seed):
    """Frequency fits of one disk assignment from `starts` seeded random starts (all returned)."""
    lay = Layout(disk_nodes)
    rng = np.random.default_rng(seed)
    fits = []

    def residual(g):  # relative errors of modes 1, 2, 4, 5; modes 1-5 damped; elements in bounds
        e = lay.evaluate(g)
        return np.concatenate([e["err"], [10.0 * max(0.0, ZETA_MIN - e["zmin"])], lay.bound_penalty(g)])

    for s in range(starts):
        g0 = lay.n_el * rng.uniform(0.08, 0.22, len(lay.n_el))
        res = least_squares(residual, g0, bounds=(0.02, 2.0), diff_step=1e-4, x_scale=0.05, max_nfev=300)
        g = L_TOTAL * res.x / res.x.sum()
        g = np.clip(g, [b[0] for b in lay.gap_bounds()], [b[1] for b in lay.gap_bounds()])
        fits.append(lay.summary(g, start=s, gaps=g.tolist()))
    lay.close()
    return fits


def stage2(entry, tol=None):
    """From a stage-1 layout, minimise the Table 5.4 misfit with the frequencies within +-tol."""
    tol = TOL_FREQ if tol is None else tol
    lay = Layout(entry["disk_nodes"])
    g0 = np.array(entry["gaps"])
    g0 *= L_TOTAL / g0.sum()
    cons = [{"type": "eq", "fun": lambda g: np.sum(g) - L_TOTAL, "jac": lambda g: np.ones_like(g)},
            {"type": "ineq", "fun": lambda g: tol ** 2 - lay.evaluate(g)["err"] ** 2},
            {"type": "ineq", "fun": lambda g: np.array([lay.evaluate(g)["zmin"] - ZETA_MIN])}]
    obj = lambda g: float(np.sum(lay.evaluate(g, receptance=True)["rec"] ** 2))
    res = minimize(obj, g0, method="SLSQP", bounds=lay.gap_bounds(), constraints=cons,
                   options=dict(maxiter=200, ftol=1e-10, eps=1e-5))
    g = np.clip(res.x, [b[0] for b in lay.gap_bounds()], [b[1] for b in lay.gap_bounds()])
    g *= L_TOTAL / g.sum()
    e = lay.evaluate(g)
    if np.max(np.abs(e["err"])) > tol * 1.02 or e["zmin"] < ZETA_MIN or obj(g) > obj(g0):
        g = g0  # SLSQP left the family or did not improve: keep the stage-1 layout
    out = lay.summary(g, start=entry["start"], gaps=g.tolist(), stage1_rec_cost=entry["rec_cost"],
                      stage1_x=entry["x"], stage1_errors=entry["errors"],
                      slsqp=dict(success=bool(res.success), nit=int(res.nit), message=str(res.message)))
    lay.close()
    return out


def _stage1_job(args):
    return stage1(*args)


def _stage2_job(entry):
    return stage2(entry)


def check_convention(path):
    """Forward-rotating receptance = H_zz + j H_yz: it peaks at the forward whirl frequencies."""
    text = run(["frf", path, "--from", "nde", "--to", "nde", "--speed", "600", "--freqs", "1:200:800"])
    d = np.array([[float(v) for v in line.split(",")] for line in text.splitlines()[1:]])
    f, hzz, hyz = d[:, 0], d[:, 1] + 1j * d[:, 2], d[:, 3] + 1j * d[:, 4]
    peaks = lambda a: [round(float(f[i]), 2) for i in range(1, len(a) - 1) if a[i] > a[i - 1] and a[i] > a[i + 1]]
    print("peaks of |H_zz + j H_yz| at 600 rad/s:", peaks(abs(hzz + 1j * hyz)))
    print("peaks of |H_zz - j H_yz| at 600 rad/s:", peaks(abs(hzz - 1j * hyz)))
    print(run(["modes", path, "--speed", "600", "--modes", "10"]))


def print_report(path):
    m = modes_of(path)
    h = receptances(path)
    print(f"{path}: Omega = 0 modes (damped frequency, damping ratio, |lambda|/2pi)")
    for k, (f, z) in enumerate(m[:6], 1):
        tgt = F_TARGET[TARGET_MODES.index(k)] if k in TARGET_MODES else None
        e = f"  thesis {tgt:7.2f}  err {100 * (f / tgt - 1):+6.2f} %" if tgt else ""
        print(f"  mode {k}: {f:9.3f} Hz  zeta {z:.4f}  |lambda|/2pi {f / math.sqrt(1 - z * z):9.3f}{e}")
    print("receptances vs Table 5.4 (forward = H_zz + j H_yz; H_zz = non-rotating z force):")
    for key, ht in H_TARGET.items():
        hf, hzz = h[key]
        print(f"  {key[0]:>7} -> {key[1]} @ {key[2]:.0f} rad/s: forward {abs(hf):.3e} e^j{cmath.phase(hf):+.2f}"
              f" ({100 * (abs(hf) / abs(ht) - 1):+5.1f} %, {math.remainder(cmath.phase(hf) - cmath.phase(ht), 2 * math.pi):+.2f} rad)"
              f"  H_zz {abs(hzz):.3e} e^j{cmath.phase(hzz):+.2f}  thesis {abs(ht):.3e} e^j{cmath.phase(ht):+.2f}")
    for om in OMEGAS:
        hr = h[("nde", "nde", om)][0] / h[("amb_nde", "nde", om)][0]
        print(f"  Hr = H_15,15 / H_15,12 @ {om:.0f} rad/s: {abs(hr):.2f} e^j{cmath.phase(hr):+.2f}"
              f"  (thesis {'3.88 e^j+0.47' if om == 151.0 else '3.22 e^j-0.13'})")


def main():
    global CLI, READING, TOL_FREQ, FREQ_DEF
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="2 starts per disk assignment instead of 4")
    ap.add_argument("--report", action="store_true", help="only evaluate --out (configs/rig-pd.toml)")
    ap.add_argument("--check-convention", action="store_true", help="show which receptance is forward")
    ap.add_argument("--out", default=os.path.join(ROOT, "configs", "rig-pd.toml"),
                    help="the rig on PD-equivalent bearings; the free rotor goes to rig.toml beside it")
    ap.add_argument("--json", default=os.path.join(SCRATCH, "calibration.json"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--from-json", default="", help="write --out from a saved calibration JSON, no search")
    ap.add_argument("--disks", default="", help="only this assignment, e.g. 2,6,9,14")
    ap.add_argument("--reading", choices=("forward", "zz"), default="forward",
                    help="which receptance Table 5.4 is taken to be (default: forward-rotating force)")
    ap.add_argument("--freq", choices=("damped", "abs"), default="damped",
                    help="fit the thesis frequencies as damped (Im lambda / 2pi) or |lambda| / 2pi")
    ap.add_argument("--tol", type=float, default=TOL_FREQ, help="stage-2 frequency band (relative)")
    args = ap.parse_args()
    READING, TOL_FREQ, FREQ_DEF = args.reading, args.tol, args.freq
    os.makedirs(SCRATCH, exist_ok=True)
    if args.report:
        print_report(args.out)
        return
    if args.check_convention:
        check_convention(args.out)
        return

    if args.from_json:
        saved = json.load(open(args.from_json))
        READING, TOL_FREQ, FREQ_DEF = saved["reading"], saved["tol"], saved.get("freq_def", "damped")
        write_config(args.out, saved["stage2"][0])
        print_report(args.out)
        return

    # A snapshot of the CLI, so a rebuild during the search cannot change the model half-way.
    snap = os.path.join(SCRATCH, "rotorfmu-snapshot")
    shutil.copy2(CLI_LIVE, snap)
    CLI = snap

    combos = [tuple(int(s) for s in args.disks.split(","))] if args.disks else \
        list(itertools.combinations(DISK_CANDIDATES, 4))
    starts = 2 if args.quick else 4
    jobs = [(c, starts, 1000 + i) for i, c in enumerate(combos)]
    t0 = time.time()
    s1 = []
    with Pool(args.workers, initializer=_init_worker, initargs=(CLI, READING, TOL_FREQ, FREQ_DEF)) as pool:
        for i, fits in enumerate(pool.imap(_stage1_job, jobs)):
            s1 += fits
            r = min(fits, key=lambda r: r["max_err"])
            print(f"[stage 1 {i + 1:3d}/{len(jobs)} {time.time() - t0:6.0f} s] disks {r['disk_nodes']}: "
                  f"max freq error {100 * r['max_err']:.3f} %", flush=True)
        fits_ok = lambda r: r["max_err"] < TOL_FREQ and r["zeta_min"] >= ZETA_MIN and r["in_bounds"]
        s1.sort(key=lambda r: (not fits_ok(r), r["rec_cost"]))
        family = [r for r in s1 if fits_ok(r)]
        print(f"{len(family)} of {len(s1)} stage-1 layouts ({len(set(tuple(r['disk_nodes']) for r in family))}"
              f" disk assignments) fit all four frequencies within {100 * TOL_FREQ:g} %", flush=True)
        s2 = []
        for r in pool.imap(_stage2_job, family):
            s2.append(r)
            print(f"[stage 2 {len(s2):3d}/{len(family)} {time.time() - t0:6.0f} s] disks {r['disk_nodes']} "
                  f"start {r['start']}: receptance cost {r['stage1_rec_cost']:.4f} -> {r['rec_cost']:.4f}, "
                  f"max freq error {100 * r['max_err']:.3f} %", flush=True)
    s2.sort(key=lambda r: r["rec_cost"])
    with open(args.json, "w") as fh:
        json.dump(dict(reading=READING, tol=TOL_FREQ, freq_def=FREQ_DEF, cli=CLI_LIVE, stage1=s1, stage2=s2), fh, indent=1)
    print(f"wrote {args.json}")
    if not s2:
        print("no layout fits; nothing written")
        return
    write_config(args.out, s2[0])
    CLI = CLI_LIVE
    print_report(args.out)


def write_config(out, best):
    header = (
        "# The thesis test rig (SPEC.md section 3; thesis 2.1, Tables 2.1 and 2.2); see docs/RIG.md.\n"
        "# Node positions and disk nodes are not in the thesis. They were calibrated by\n"
        "# scripts/calibrate_rig.py to the Omega = 0 frequencies of modes 1, 2, 4, 5\n"
        "# (12.76, 18.84, 69.58, 158.49 Hz), then, within the family of layouts that fits those,\n"
        f"# to the synchronous receptances of thesis Table 5.4 (reading: {READING}; frequencies: {FREQ_DEF};\n# band"
        f" +-{100 * TOL_FREQ:g} %). Generated file: rerun the script rather than editing by hand.\n"
        "# Format: docs/ROTOR_CONFIG.md. SI units."
    )
    with open(out, "w") as fh:
        fh.write(rig_toml(best["lengths"], best["disk_nodes"], header))
    free = os.path.join(os.path.dirname(out), "rig.toml")
    free_header = header.replace("see docs/RIG.md.", "see docs/RIG.md.\n# The free rotor (no bearings): the rotor FMU of the closed loop, target/fmu/rig_rotor.fmu.\n"
                                 "# The same rotor on PD-equivalent bearings, the calibration target, is rig-pd.toml.", 1)
    with open(free, "w") as fh:
        fh.write(rig_toml(best["lengths"], best["disk_nodes"], free_header, pd_bearings=False))
    with open(free) as fh:
        free_text = fh.read()
    with open(os.path.join(os.path.dirname(out), "rig-contact.toml"), "w") as fh:
        fh.write(free_text + "\n" + RIG_CONTACT_TABLE)
    print(f"wrote {out}, {free} and rig-contact.toml (disks {best['disk_nodes']})")


def _init_worker(cli, reading, tol, freq_def):
    global CLI, READING, TOL_FREQ, FREQ_DEF
    CLI, READING, TOL_FREQ, FREQ_DEF = cli, reading, tol, freq_def

