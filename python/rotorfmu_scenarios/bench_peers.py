"""Time response against a peer: the thesis rig rotor under the same unbalance forcing in ROSS
(ross-rotordynamics 3.1.0, `Rotor.run_time_response`, in .venv-ross) and in our rotor FMU
(stepped through its C ABI from Python), timed in one run, reported as a ratio.

    .venv/bin/python scripts/bench_peers.py [--duration 0.5] [--omega 300] [--repeat 3]

The rotor: configs/rig.toml on collocated bearings k = 1 MN/m, d = 3500 Ns/m at the magnets
(nodes 4 and 12) without internal damping, the one rig model ROSS can represent
(tests/test_rotor_ross.py checks the two codes' eigenvalues on it to 1e-7). Ours keeps the
shipped reduction (20 modes, docs/ROTOR_CONFIG.md); ROSS integrates its full model (15 nodes x
6 DOFs). Forcing: an unbalance eps = 10 um on disk4 (node 14) at constant speed Omega, from
rest, sampled at h = 1/8192 s: ours gets eps and Omega as inputs (the rotating force is
integrated exactly over each step), ROSS the force m eps Omega^2 (cos Omega t, sin Omega t) at
node 14's x and y DOFs (our r_z and r_y, scripts/ross_eigen.py) at every sample.

Timed: ours, the fmi2DoStep + fmi2GetReal loop from Python (instantiation excluded), and the
same FMU alone in a one-component SSP run by `rotorfmu simulate` (the Rust master; its own
wall clock, recording nde to CSV; best of --repeat each);
ROSS, run_time_response alone (model build and a warm-up run excluded; best of --repeat).
Printed also: the steady orbit radius at the non-driven end (node 15) over the last fifth of
the run in both, as a check that the two computed the same thing.
"""

import argparse
import ctypes
import json
import math
import subprocess
import tempfile
import time
from pathlib import Path

from rotorfmu_scenarios import ROOT
from rotorfmu_scenarios.long_run import Raw

ROSS_PYTHON = ROOT / ".venv-ross" / "bin" / "python"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"
ROTOR_SO = ROOT / "target" / "x86_64-unknown-linux-gnu" / "release" / "libfmu_rotor.so"
H = 1.0 / 8192.0
EPS = 10e-6
DISK, DISK_NODE, NDE_NODE = "disk4", 14, 15

ROSS_SNIPPET = r'''
import json, math, sys, time, os
import importlib.util
import numpy as np
# scripts/ross_eigen.py, by its path: this interpreter (.venv-ross) has ROSS, not this package.
spec = importlib.util.spec_from_file_location("ross_eigen", os.path.join(sys.argv[1], "scripts", "ross_eigen.py"))
ross_eigen = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ross_eigen)
cfg_path, omega, steps, h, eps, mass, disk_node, nde_node, repeat = sys.argv[2:11]
omega, steps, h, eps, mass, repeat = float(omega), int(steps), float(h), float(eps), float(mass), int(repeat)
disk_node, nde_node = int(disk_node), int(nde_node)
rs = ross_eigen.import_ross()
import tomllib
with open(cfg_path, "rb") as fh:
    cfg = tomllib.load(fh)
rotor, _theory = ross_eigen.build_rotor(rs, cfg)
t = np.arange(steps + 1) * h
F = np.zeros((len(t), rotor.ndof))
n = rotor.number_dof
F[:, n * (disk_node - 1) + 0] = mass * eps * omega**2 * np.cos(omega * t)
F[:, n * (disk_node - 1) + 1] = mass * eps * omega**2 * np.sin(omega * t)
warm = time.perf_counter()
rotor.run_time_response(omega, F[:200], t[:200])
warm = time.perf_counter() - warm
best = math.inf
for _ in range(repeat):
    start = time.perf_counter()
    res = rotor.run_time_response(omega, F, t)
    best = min(best, time.perf_counter() - start)
y = np.asarray(res.yout)
x, yv = y[:, n * (nde_node - 1) + 0], y[:, n * (nde_node - 1) + 1]
tail = slice(len(t) - len(t) // 5, len(t))
r = np.hypot(x[tail], yv[tail])
print("BENCH_JSON " + json.dumps({"seconds": best, "warmup_seconds": warm, "ndof": int(rotor.ndof),
                  "radius_mean": float(r.mean()), "radius_max": float(r.max())}))
'''


def collocated_rig(tmp, keep_reduction):
    """configs/rig.toml on collocated bearings, no internal damping (tests/test_rotor_ross.py)."""
    text = (ROOT / "configs" / "rig.toml").read_text()
    if not keep_reduction:
        text = text.replace("[model.reduction]\nmodes = 20", "")
    assert "\neta_v = 4.0e-06 " in text, "configs/rig.toml changed: update bench_peers.py"
    text = text.replace("\neta_v = 4.0e-06 ", "\neta_v = 0.0 ")
    for node in (4, 12):
        text += f"\n[[model.bearings]]\nnode = {node}\nk = 1.0e6\nd = 3500.0\n"
    path = Path(tmp) / f"rig-collocated{'-reduced' if keep_reduction else ''}.toml"
    path.write_text(text)
    return path


def disk_mass():
    import tomllib

    with open(ROOT / "configs" / "rig.toml", "rb") as fh:
        for d in tomllib.load(fh)["model"]["disks"]:
            if d.get("name") == DISK:
                return float(d["mass"])
    raise ValueError(f"configs/rig.toml has no disk {DISK}")


def ours(fmu, omega, steps, repeat):
    best, radii = math.inf, []
    for _ in range(repeat):
        raw = Raw(fmu, {"Omega": omega, f"{DISK}.eps": EPS})
        out_vr = raw.vr(["nde.rz", "nde.ry"])
        out = (ctypes.c_double * 2)()
        do_step, get_real, comp = raw.do_step, raw.get_real, raw.component
        tail_start = steps + 1 - (steps + 1) // 5  # the same samples as ROSS's t[tail] (row k = t_k)
        radii = []
        start = time.perf_counter()
        for k in range(steps):
            assert do_step(comp, k * H, H, 1) == 0
            assert get_real(comp, out_vr, 2, out) == 0
            if k + 1 >= tail_start:
                radii.append(math.hypot(out[0], out[1]))
        best = min(best, time.perf_counter() - start)
        raw.close()
    return best, sum(radii) / len(radii), max(radii)


def ours_rust_runner(fmu, omega, steps, repeat, tmp):
    """The same FMU alone in a one-component SSP, run by `rotorfmu simulate` (the Rust master):
    best of repeat, the runner's own wall clock (its --timing line; CSV rows of nde included)."""
    import re

    system = Path(tmp) / "rotor_alone.toml"
    system.write_text(f'''name = "rotor_alone"
description = "the collocated rig rotor alone, for bench_peers.py"
connections = []
[experiment]
start = 0.0
stop = {steps * H!r}
step = {H!r}
[[components]]
name = "rotor"
fmu = "{fmu.name}"
''')
    ssp = Path(tmp) / "rotor_alone.ssp"
    subprocess.run([str(ROTORFMU), "system", str(system), "-o", str(ssp)], check=True, capture_output=True)
    best = math.inf
    for _ in range(repeat):
        out = subprocess.run([str(ROTORFMU), "simulate", str(ssp), "--record", "rotor.nde.rz,rotor.nde.ry",
                              "--set", f"rotor.Omega={omega!r}", "--set", f"rotor.{DISK}.eps={EPS!r}",
                              "--out", str(Path(tmp) / "rotor_alone.csv"), "--timing"],
                             check=True, capture_output=True, text=True)
        out = out.stdout + out.stderr
        m = re.search(r"in ([0-9.]+) s wall clock", out)
        if not m:
            raise SystemExit(f"rotorfmu simulate printed no timing:\n{out}")
        best = min(best, float(m.group(1)))
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--omega", type=float, default=300.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if not ROSS_PYTHON.exists():
        raise SystemExit(f"{ROSS_PYTHON} is missing: run scripts/setup-ross-venv")
    steps = int(round(args.duration / H))
    with tempfile.TemporaryDirectory(prefix="bench-peers-") as tmp:
        reduced = collocated_rig(tmp, keep_reduction=True)
        full = collocated_rig(tmp, keep_reduction=False)
        fmu = Path(tmp) / "rig_collocated.fmu"
        subprocess.run([str(ROTORFMU), "export", str(reduced), "-o", str(fmu), "--binary", str(ROTOR_SO)],
                       check=True, capture_output=True)
        ours_s, ours_mean, ours_max = ours(fmu, args.omega, steps, args.repeat)
        runner_s = ours_rust_runner(fmu, args.omega, steps, args.repeat, tmp)
        env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
        proc = subprocess.run([str(ROSS_PYTHON), "-c", ROSS_SNIPPET, str(ROOT), str(full), str(args.omega), str(steps),
                               repr(H), repr(EPS), repr(disk_mass()), str(DISK_NODE), str(NDE_NODE), str(args.repeat)],
                              capture_output=True, text=True, env=env)
        if proc.returncode != 0:
            raise SystemExit(f"ROSS failed:\n{proc.stderr[-3000:]}")
        lines = [l for l in proc.stdout.splitlines() if l.startswith("BENCH_JSON ")]
        if not lines:
            raise SystemExit(f"ROSS printed no result:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
        ross = json.loads(lines[-1][len("BENCH_JSON "):])
    print(f"rig on collocated bearings, unbalance {EPS * 1e6:g} um on {DISK}, Omega = {args.omega:g} rad/s, "
          f"{args.duration:g} s = {steps} steps of 1/8192 s")
    print(f"  ours (rotor FMU, 20 modes, C ABI from Python): {ours_s:.3f} s ({ours_s / steps * 1e9:.0f} ns/step)")
    print(f"  ROSS 3.1.0 run_time_response ({ross['ndof']} DOFs): {ross['seconds']:.3f} s "
          f"(warm-up of 200 samples {ross['warmup_seconds']:.2f} s)")
    print(f"  ours, the same FMU run by rotorfmu simulate (Rust master, CSV rows included): {runner_s:.3f} s "
          f"({runner_s / steps * 1e9:.0f} ns/step)")
    print(f"  ratio ROSS / ours: {ross['seconds'] / ours_s:.1f} (Python loop), {ross['seconds'] / runner_s:.1f} (Rust runner)")
    print(f"  steady orbit radius at nde, last fifth: ours mean {ours_mean * 1e6:.4f} um max {ours_max * 1e6:.4f} um; "
          f"ROSS mean {ross['radius_mean'] * 1e6:.4f} um max {ross['radius_max'] * 1e6:.4f} um "
          f"(relative difference of the means {abs(ours_mean - ross['radius_mean']) / ross['radius_mean']:.2e})")

