#!/usr/bin/env python3
"""Independent reference eigenvalues from ROSS (PyPI `ross-rotordynamics`) for a rotor TOML.

Reads a rotor description in our format (docs/ROTOR_CONFIG.md), builds the equivalent ROSS
rotor, runs ROSS's modal analysis at each speed and prints CSV on stdout:

    omega_rad_s,mode,freq_hz,damping_ratio,whirl

freq_hz is the damped natural frequency wd / (2 pi); whirl is ROSS's own verdict
(forward / backward / mixed). Only lateral (bending) modes are listed unless --all-modes:
ROSS's shaft element also carries axial and torsional DOFs, whose modes would otherwise
interleave with the bending modes. On stderr: `ross_seconds=<float>`, the wall-clock time of
the modal analyses alone (run_modal, which includes ROSS's whirl classification; no import,
no model build, and not the untimed warm-up run that JIT-compiles ROSS's numba code, whose
time is printed as `ross_warmup_seconds=<float>`). run_modal is lru_cached by ROSS, so
repeated identical speeds cost nothing the second time.

Run with the venv of scripts/setup-ross-venv:
    .venv-ross/bin/python scripts/ross_eigen.py configs/ross-check.toml --speeds 0:600:4

Mapping of conventions (ours -> ROSS):
  * nodes: ours from 1, ROSS's from 0 (ROSS node = our node - 1).
  * frame: ROSS uses x horizontal, y vertical, z axial, 6 DOF per node
    [x, y, z, alpha, beta, theta], spin about +z turning x towards y, and calls an orbit
    forward when it turns x towards y. We map ROSS x := our r_z, ROSS y := our r_y
    (so ROSS alpha = -psi_y, beta = psi_z, per node [r_z, r_y, axial, -psi_y, psi_z, torsion]).
    The triad (r_z, r_y, x) is left-handed, i.e. ROSS models the mirror image of our rotor in
    a plane through its axis; lateral dynamics expressed in the displacement fields are
    mirror-invariant, so a positive ROSS speed is our positive Omega (turning z towards y)
    and ROSS's "forward" is our forward (z towards y). Bearings: kxx = kzz, kyy = kyy,
    kxy = kzy, kyx = kyz (same for damping), with force = -K q in both.
  * theory: euler-bernoulli = shear_effects=False, rotary_inertia=False, gyroscopic=False
    (our EB element has no polar rotary inertia, hence no shaft gyroscopic term either);
    rayleigh = rotary inertia + gyroscopic, no shear; timoshenko = all three. ROSS's shear
    coefficient is Cowper's hollow-circle formula (shear_method_calc="cowper"), the same as
    our default; an explicit `shear_factor` overrides kappa and phi on each element.
  * disks: ROSS DiskElement(m, Id, Ip) at a node; `offset`, `eps`, `eps_phase` are not
    represented (a nonzero offset is reported on stderr). Stations are ignored.
"""

import argparse
import json
import math
import os
import sys
import time

# Single-threaded BLAS unless told otherwise (before numpy loads): on this 2-core machine
# OpenBLAS's threads made each 156 x 156 eig 10-100x slower (0.04-1.2 s instead of 8 ms).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

THEORIES = {
    # theory: (shear_effects, rotary_inertia, gyroscopic)
    "euler-bernoulli": (False, False, False),
    "rayleigh": (False, True, True),
    "timoshenko": (True, True, True),
}


def warn(msg):
    print(f"ross_eigen: {msg}", file=sys.stderr)


def parse_speeds(text):
    try:
        start, stop, n = text.split(":")
        start, stop, n = float(start), float(stop), int(n)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--speeds wants START:STOP:N, got {text!r}")
    if n < 1:
        raise argparse.ArgumentTypeError("--speeds: N must be >= 1")
    if n == 1:
        return [start]
    return [start + (stop - start) * i / (n - 1) for i in range(n)]


def import_ross():
    """Import ROSS quietly: its import (ccp -> CoolProp) prints a REFPROP notice, partly from C,
    on stdout. fds 1 and 2 go to a scratch file meanwhile, shown only if the import fails."""
    import tempfile
    import warnings

    warnings.filterwarnings("ignore")
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            import ross
        except BaseException:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            log.seek(0)
            sys.stderr.write(log.read().decode(errors="replace"))
            raise
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
    return ross


def build_rotor(rs, cfg, theory_override=None):
    model = cfg.get("model", cfg)
    theory = theory_override or model.get("theory", "timoshenko")
    if theory not in THEORIES:
        sys.exit(f"ross_eigen: unknown theory {theory!r} (want one of {', '.join(THEORIES)})")
    shear, rotary, gyro = THEORIES[theory]
    kappa_override = model.get("shear_factor")
    if model.get("eta_v", 0.0) or model.get("eta_h", 0.0):
        # ROSS's shaft element has no internal (rotating) damping.
        sys.exit("ross_eigen: eta_v / eta_h (internal damping) cannot be represented in ROSS; set them to 0")

    materials = {}
    for m in model.get("materials", []):
        name = str(m["name"]).replace(" ", "_")
        materials[m["name"]] = rs.Material(name=name, rho=m["rho"], E=m["E"], Poisson=m["nu"])

    shaft = []
    for s in model.get("shaft", []):
        mat = materials[s["material"]]
        n_el = int(s.get("elements", 1))
        le = float(s["length"]) / n_el
        od = float(s["outer_diameter"])
        idi = float(s.get("inner_diameter", 0.0))
        for _ in range(n_el):
            el = rs.ShaftElement(
                L=le, idl=idi, odl=od, material=mat,
                shear_effects=shear, rotary_inertia=rotary, gyroscopic=gyro,
                shear_method_calc="cowper",
            )
            if shear and kappa_override is not None:
                el.kappa = float(kappa_override)
                el.phi = 12 * mat.E * el.Ie / (mat.G_s * el.kappa * el.A * le**2)
            shaft.append(el)
    n_nodes = len(shaft) + 1

    def ross_node(node, what):
        if not 1 <= node <= n_nodes:
            sys.exit(f"ross_eigen: {what} at node {node}: nodes run 1..{n_nodes}")
        return node - 1

    disks = []
    for d in model.get("disks", []):
        if d.get("offset", 0.0):
            warn(f"disk at node {d['node']}: offset {d['offset']} m not represented in ROSS")
        disks.append(rs.DiskElement(n=ross_node(d["node"], "disk"), m=d["mass"], Id=d["Id"], Ip=d["Ip"]))

    # Sum bearings per node: [zz, zy, yz, yy] for stiffness and damping.
    per_node = {}
    for b in model.get("bearings", []):
        if b.get("sensor_node", b["node"]) != b["node"] or b.get("k_s", 0.0):
            # ROSS's bearing acts on its own node's displacement only.
            sys.exit(f"bearing at node {b['node']}: sensor_node / k_s (non-collocated PD bearing) "
                     "cannot be represented in ROSS")
        k, d = b.get("k", 0.0), b.get("d", 0.0)
        kk = [b.get("kzz", k), b.get("kzy", 0.0), b.get("kyz", 0.0), b.get("kyy", k)]
        dd = [b.get("dzz", d), b.get("dzy", 0.0), b.get("dyz", 0.0), b.get("dyy", d)]
        n = ross_node(b["node"], "bearing")
        acc = per_node.setdefault(n, [[0.0] * 4, [0.0] * 4])
        acc[0] = [a + x for a, x in zip(acc[0], kk)]
        acc[1] = [a + x for a, x in zip(acc[1], dd)]
    bearings = []
    for n, (kk, dd) in sorted(per_node.items()):
        # ROSS x = our z, ROSS y = our y.
        bearings.append(rs.BearingElement(
            n=n, kxx=kk[0], kxy=kk[1], kyx=kk[2], kyy=kk[3],
            cxx=dd[0], cxy=dd[1], cyx=dd[2], cyy=dd[3],
        ))

    rotor = rs.Rotor(shaft_elements=shaft, disk_elements=disks, bearing_elements=bearings)
    return rotor, theory


def modal(rotor, speed, n_modes, sparse, all_modes):
    """First n_modes (lateral unless all_modes) modes at one speed: list of dicts."""
    import numpy as np

    request = n_modes + 6
    max_modes = rotor.ndof  # state-space eigenvalues with wd > 0 are at most ndof
    while True:
        res = rotor.run_modal(speed=speed, num_modes=2 * request, sparse=sparse)
        whirl = res.whirl_direction()
        rows = []
        for i in range(len(res.wd)):
            kind = res.shapes[i].mode_type
            if not all_modes and kind != "Lateral":
                continue
            w = str(whirl[i]).lower()
            # Amplitude-weighted whirl sense over all nodes (JSON only): with x = Re(a e^{jwt}),
            # y = Re(b e^{jwt}) the forward (x -> y) circle is |a + jb|/2, the backward |a - jb|/2.
            v = res.evectors[: rotor.ndof, i]
            a, b = v[0::rotor.number_dof], v[1::rotor.number_dof]
            fwd, bwd = float(np.sum(abs(a + 1j * b) ** 2)), float(np.sum(abs(a - 1j * b) ** 2))
            rows.append({
                "forward_fraction": fwd / (fwd + bwd) if fwd + bwd > 0 else float("nan"),
                "wd": float(res.wd[i]), "wn": float(res.wn[i]),
                "damping_ratio": float(res.damping_ratio[i]),
                "whirl": w if kind == "Lateral" else kind.lower(),
            })
        if len(rows) >= n_modes or len(res.wd) < request or request >= max_modes:
            return rows[:n_modes]
        request *= 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="rotor description TOML (docs/ROTOR_CONFIG.md)")
    ap.add_argument("--speeds", type=parse_speeds, default=[0.0],
                    help="START:STOP:N rotor speeds [rad/s], N points inclusive (default 0:0:1)")
    ap.add_argument("--modes", type=int, default=8, help="modes per speed (default 8)")
    ap.add_argument("--theory", choices=sorted(THEORIES), help="override [model].theory")
    ap.add_argument("--sparse", action="store_true",
                    help="ROSS's ARPACK path instead of the full dense eigen-solution")
    ap.add_argument("--all-modes", action="store_true",
                    help="keep ROSS's axial and torsional modes (whirl = axial/torsional)")
    ap.add_argument("--json", action="store_true",
                    help="JSON instead of CSV (adds forward_fraction: 1 forward, 0 backward, "
                         "amplitude-weighted over the nodes)")
    args = ap.parse_args()

    with open(args.config, "rb") as f:
        cfg = tomllib.load(f)
    rs = import_ross()
    rotor, theory = build_rotor(rs, cfg, args.theory)

    # Warm-up, not timed: ROSS's orbit classification is a numba @njit function without
    # cache=True, compiled (~5 s) on the first modal analysis of every process.
    t0 = time.perf_counter()
    rotor.run_modal(speed=args.speeds[0] + 1.0, num_modes=4, sparse=args.sparse).whirl_direction()
    warmup = time.perf_counter() - t0

    results = []
    elapsed = 0.0
    for speed in args.speeds:
        t0 = time.perf_counter()
        rows = modal(rotor, speed, args.modes, args.sparse, args.all_modes)
        elapsed += time.perf_counter() - t0
        if len(rows) < args.modes:
            warn(f"only {len(rows)} modes at {speed} rad/s")
        results.append((speed, rows))

    if args.json:
        out = {
            "config": args.config, "theory": theory, "ross_version": rs.__version__,
            "speeds": [
                {"omega_rad_s": s, "modes": [
                    {"mode": i + 1, "freq_hz": r["wd"] / (2 * math.pi),
                     "damping_ratio": r["damping_ratio"], "whirl": r["whirl"],
                     "forward_fraction": r["forward_fraction"]}
                    for i, r in enumerate(rows)]}
                for s, rows in results],
            "ross_seconds": elapsed,
        }
        json.dump(out, sys.stdout, indent=1)
        print()
    else:
        print("omega_rad_s,mode,freq_hz,damping_ratio,whirl")
        for s, rows in results:
            for i, r in enumerate(rows):
                print(f"{s:.17g},{i + 1},{r['wd'] / (2 * math.pi):.12g},"
                      f"{r['damping_ratio']:.6g},{r['whirl']}")
    sys.stdout.flush()
    print(f"ross_seconds={elapsed:.6f}", file=sys.stderr)
    print(f"ross_warmup_seconds={warmup:.6f}", file=sys.stderr)


if __name__ == "__main__":
    main()
