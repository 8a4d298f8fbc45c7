"""H-infinity reference fixtures from python-control / slycot (SLICOT SB10AD).

Builds the augmented plants the Rust tests check against (rotorsim/tests/data/hinf/*.json),
runs control.hinfsyn on each, and brackets slycot's optimal gamma tightly by bisection with
SB10AD in job=4 mode (sub-optimal design at a given gamma: it fails when gamma is infeasible),
because hinfsyn's own gamma stops at SB10AD's default tolerance sqrt(eps) of its internal search.

Fixture fields: A, B, C, D (arrays of rows), nw, nu, nz, ny (the read_plant_json format), and
gamma_hinfsyn, gamma_opt_feasible, gamma_opt_infeasible, closed_loop_norm_hinfsyn.

Usage:  scripts/hinf_reference.py            write the fixtures
        scripts/hinf_reference.py --bench    time control.hinfsyn on the fixtures and the order-60
                                             CARE of rotorsim/benches/hinf.rs (same LCG problem)
Needs: pip install -r requirements-test.txt (control, slycot, numpy, scipy).
"""
import json
import math
import sys
import time
import warnings

import control as ct
import numpy as np
from slycot import sb10ad

from rotorfmu_scenarios import ROOT

warnings.filterwarnings("ignore", category=FutureWarning)  # augw's internal connect()

OUT = ROOT / "rotorsim" / "tests" / "data" / "hinf"


def weight(k_low, a, b):
    """Thesis template (3.25), SISO: k_low (s/a + 1)/(s/(a b) + 1); high-frequency gain b k_low."""
    return ct.tf([k_low / a, k_low], [1.0 / (a * b), 1.0])


def performance_weight(m_peak, wb, a_low):
    """Skogestad-Postlethwaite (2.72): (s/M + wb)/(s + wb A), sensitivity bound."""
    return ct.tf([1.0 / m_peak, wb], [1.0, wb * a_low])


def siso_textbook():
    # Skogestad & Postlethwaite, Example 2.11 plant and weights (mixed S / KS).
    s = ct.tf("s")
    g = 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2)
    w1 = performance_weight(1.5, 10.0, 1e-4)
    w2 = ct.tf([1.0], [1.0])
    return ct.augw(ct.ss(g), ct.ss(w1), ct.ss(w2)), "Skogestad-Postlethwaite Example 2.11: G = 200/((10s+1)(0.05s+1)^2), W1 = (s/1.5 + 10)/(s + 1e-3), W2 = 1"


def amb_one_axis():
    # One AMB axis: m x'' = -k_s x + k_i i with k_s = -2.386e6 N/m (negative stiffness),
    # G = k_i / (m s^2 + k_s), unstable pole at sqrt(-k_s/m) = 218 rad/s. Units m and A.
    m, k_s, k_i = 50.0, -2.386e6, 563.2
    g = ct.ss([[0.0, 1.0], [-k_s / m, 0.0]], [[0.0], [k_i / m]], [[1.0, 0.0]], [[0.0]])
    w1 = performance_weight(2.0, 600.0, 1e-3)           # S: bandwidth above the unstable pole
    w2 = weight(2e-5, 2 * math.pi * 300.0, 100.0)         # KS [A/m]: effort rises past 300 Hz
    return ct.augw(g, ct.ss(w1), ct.ss(w2)), "one AMB axis, m = 50 kg, k_s = -2.386e6 N/m, k_i = 563.2 N/A; W1 = (s/2 + 600)/(s + 0.6), W2 = 2e-5 (s/a + 1)/(s/(100 a) + 1), a = 2 pi 300"


def siso_biproper_d22():
    # Unstable biproper plant: D22 = -0.5 in the augmented plant exercises the loop shift.
    g = ct.ss(ct.tf([0.5, 1.0], [1.0, -1.0]))
    w1 = performance_weight(2.0, 1.0, 1e-2)
    w2 = weight(0.1, 10.0, 10.0)
    return ct.augw(g, ct.ss(w1), ct.ss(w2)), "G = (0.5 s + 1)/(s - 1) (D22 = -0.5), W1 = (s/2 + 1)/(s + 0.01), W2 = 0.1 (s/10 + 1)/(s/100 + 1)"


def mimo_distillation():
    # Skogestad & Postlethwaite (3.81) distillation column LV model, 2x2, ill-conditioned.
    g = ct.tf([[[87.8], [-86.4]], [[108.2], [-109.6]]], [[[75, 1], [75, 1]], [[75, 1], [75, 1]]])
    w1 = performance_weight(2.0, 0.05, 1e-4)
    w2 = weight(0.05, 5.0, 10.0)
    w1m = ct.append(ct.ss(w1), ct.ss(w1))
    w2m = ct.append(ct.ss(w2), ct.ss(w2))
    return ct.augw(ct.ss(g), w1m, w2m), "distillation column LV (Skogestad-Postlethwaite 3.81) 2x2, W1 = diag (s/2 + 0.05)/(s + 5e-6), W2 = diag 0.05 (s/5 + 1)/(s/50 + 1)"


def mimo_rigid_rotor():
    # Rigid rotor on two AMBs (2 currents -> 2 bearing displacements), m = 50 kg, J_t = 1.5 kg m^2,
    # bearings at -0.3 m and +0.4 m from the centre of mass, each k_s = -2.386e6 N/m, k_i = 563.2 N/A.
    m, jt, k_s, k_i = 50.0, 1.5, -2.386e6, 563.2
    t = np.array([[1.0, -0.3], [1.0, 0.4]])
    minv = np.diag([1.0 / m, 1.0 / jt])
    kq = minv @ t.T @ (-k_s * t)
    bq = minv @ t.T * k_i
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [kq, np.zeros((2, 2))]])
    b = np.vstack([np.zeros((2, 2)), bq])
    c = np.hstack([t, np.zeros((2, 2))])
    g = ct.ss(a, b, c, np.zeros((2, 2)))
    w1 = performance_weight(2.0, 800.0, 1e-3)
    w2 = weight(2e-5, 2 * math.pi * 300.0, 100.0)
    w1m = ct.append(ct.ss(w1), ct.ss(w1))
    w2m = ct.append(ct.ss(w2), ct.ss(w2))
    return ct.augw(g, w1m, w2m), "rigid rotor on two AMBs (2x2, two unstable modes), m = 50 kg, J_t = 1.5 kg m^2, bearings at -0.3/+0.4 m; W1 = diag (s/2 + 800)/(s + 0.8), W2 = diag 2e-5 (s/a + 1)/(s/(100 a) + 1), a = 2 pi 300"


def mimo_flexible_rotor():
    # The rigid rotor above plus four lightly damped bending modes (zeta = 0.005 at 600, 1500,
    # 2800 and 4500 rad/s) seen by both sensors and both bearings with fixed mode-shape values:
    # a 12-state plant, 16 states with the weights, of the kind the thesis designs on.
    m, jt, k_s, k_i = 50.0, 1.5, -2.386e6, 563.2
    t = np.array([[1.0, -0.3], [1.0, 0.4]])
    minv = np.diag([1.0 / m, 1.0 / jt])
    kq = minv @ t.T @ (-k_s * t)
    bq = minv @ t.T * k_i
    omegas = [600.0, 1500.0, 2800.0, 4500.0]
    shapes = np.array([[0.8, -0.6], [-0.5, 0.9], [0.7, 0.4], [-0.3, -0.8]])  # mode x bearing, per unit modal mass
    n_r, n_f = 2, len(omegas)
    n = 2 * (n_r + n_f)
    a = np.zeros((n, n))
    b = np.zeros((n, 2))
    c = np.zeros((2, n))
    a[0:2, 2:4] = np.eye(2)
    a[2:4, 0:2] = kq
    b[2:4, :] = bq
    c[:, 0:2] = t
    for i, w in enumerate(omegas):
        p, v = 4 + 2 * i, 5 + 2 * i
        a[p, v] = 1.0
        a[v, p] = -w * w
        a[v, v] = -2 * 0.005 * w
        b[v, :] = shapes[i] * k_i / m
        c[:, p] = shapes[i]
    g = ct.ss(a, b, c, np.zeros((2, 2)))
    w1 = performance_weight(2.0, 800.0, 1e-3)
    w2 = weight(2e-5, 2 * math.pi * 300.0, 100.0)
    w1m = ct.append(ct.ss(w1), ct.ss(w1))
    w2m = ct.append(ct.ss(w2), ct.ss(w2))
    return ct.augw(g, w1m, w2m), "rigid rotor on two AMBs plus four bending modes (zeta 0.005 at 600, 1500, 2800, 4500 rad/s), 2x2, 12 plant states; weights as mimo_rigid_rotor"


PROBLEMS = {
    "siso_textbook": siso_textbook,
    "amb_one_axis": amb_one_axis,
    "siso_biproper_d22": siso_biproper_d22,
    "mimo_distillation": mimo_distillation,
    "mimo_rigid_rotor": mimo_rigid_rotor,
    "mimo_flexible_rotor": mimo_flexible_rotor,
}


def sizes(p, nw, ny):
    return p.ninputs - nw, p.noutputs - ny


def feasible(p, ncon, nmeas, gamma):
    try:
        sb10ad(p.nstates, p.ninputs, p.noutputs, ncon, nmeas, gamma, p.A, p.B, p.C, p.D, job=4)
        return True
    except Exception:
        return False


def optimal_gamma(p, ncon, nmeas, gamma_hinfsyn):
    """Bracket SB10AD's optimal gamma to 1e-9 relative: [infeasible, feasible]."""
    hi = gamma_hinfsyn * (1 + 1e-6)
    while not feasible(p, ncon, nmeas, hi):
        hi *= 1.01
    lo = hi / 1.5
    while feasible(p, ncon, nmeas, lo):
        hi, lo = lo, lo / 1.5
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        if feasible(p, ncon, nmeas, mid):
            hi = mid
        else:
            lo = mid
    return lo, hi


def rows(m):
    return [[float(v) for v in r] for r in np.atleast_2d(m)]


def write_fixtures():
    OUT.mkdir(parents=True, exist_ok=True)
    for name, build in PROBLEMS.items():
        p, description = build()
        n_g = 1 if name.startswith("siso") or name == "amb_one_axis" else 2
        ncon, nmeas = n_g, n_g
        nw, nu = p.ninputs - ncon, ncon
        nz, ny = p.noutputs - nmeas, nmeas
        k, cl, gam, rcond = ct.hinfsyn(p, nmeas, ncon)
        assert np.all(np.real(cl.poles()) < 0), name
        cl_norm = float(ct.norm(cl, p="inf"))
        lo, hi = optimal_gamma(p, ncon, nmeas, float(gam))
        fixture = {
            "name": name,
            "description": description,
            "source": f"python-control {ct.__version__} hinfsyn (slycot SB10AD); scripts/hinf_reference.py",
            "A": rows(p.A), "B": rows(p.B), "C": rows(p.C), "D": rows(p.D),
            "nw": nw, "nu": nu, "nz": nz, "ny": ny,
            "gamma_hinfsyn": float(gam),
            "gamma_opt_infeasible": lo,
            "gamma_opt_feasible": hi,
            "closed_loop_norm_hinfsyn": cl_norm,
            "controller_order_hinfsyn": int(k.nstates),
        }
        (OUT / f"{name}.json").write_text(json.dumps(fixture, indent=1) + "\n")
        print(f"{name}: n = {p.nstates}, gamma hinfsyn {float(gam):.9g}, optimal in [{lo:.9g}, {hi:.9g}], ||CL|| {cl_norm:.9g}")


class Lcg:
    """Knuth's MMIX LCG, the same generator as rotorsim's tests and bench, so both sides solve the
    same matrices."""

    def __init__(self, seed):
        self.state = seed & 0xFFFFFFFFFFFFFFFF

    def uniform(self):  # in [-1, 1)
        self.state = (6364136223846793005 * self.state + 1442695040888963407) & 0xFFFFFFFFFFFFFFFF
        return (self.state >> 11) / float(1 << 53) * 2.0 - 1.0

    def matrix(self, r, c):
        return np.array([[self.uniform() for _ in range(c)] for _ in range(r)])


def random_lqr_problem(n, seed):
    """A (n x n), B (n x m), Q = C'C, R = I with m = p = max(1, n/4), as in rotorsim/benches/hinf.rs."""
    rng = Lcg(seed)
    m = max(1, n // 4)
    a = rng.matrix(n, n)
    b = rng.matrix(n, m)
    c = rng.matrix(m, n)
    return a, b, c.T @ c, np.eye(m)


def best_of(f, repeats):
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def bench():
    import scipy.linalg

    a, b, q, r = random_lqr_problem(60, 60)
    t_scipy = best_of(lambda: scipy.linalg.solve_continuous_are(a, b, q, r), 20)
    t_care = best_of(lambda: ct.care(a, b, q, r), 20)
    x = scipy.linalg.solve_continuous_are(a, b, q, r)
    res = a.T @ x + x @ a - x @ b @ np.linalg.solve(r, b.T) @ x + q
    rel = np.linalg.norm(res) / (2 * np.linalg.norm(a.T @ x) + np.linalg.norm(x @ b @ b.T @ x) + np.linalg.norm(q))
    print(f"python_care60_scipy_seconds={t_scipy:.6e}")
    print(f"python_care60_control_seconds={t_care:.6e}")
    print(f"python_care60_scipy_relative_residual={rel:.3e}")
    for name, build in PROBLEMS.items():
        p, _ = build()
        n_g = 1 if name.startswith("siso") or name == "amb_one_axis" else 2
        t_h = best_of(lambda: ct.hinfsyn(p, n_g, n_g), 10)
        # SB10AD alone, with hinfsyn's arguments: the Fortran time without python-control's wrapping
        t_s = best_of(lambda: sb10ad(p.nstates, p.ninputs, p.noutputs, n_g, n_g, 1e100, p.A, p.B, p.C, p.D), 10)
        print(f"python_hinfsyn_{name}_seconds={t_h:.6e}")
        print(f"python_sb10ad_{name}_seconds={t_s:.6e}")


def main(argv=None):
    """Writes the fixtures, or with --bench times hinfsyn on them."""
    if "--bench" in (sys.argv[1:] if argv is None else argv):
        bench()
    else:
        write_fixtures()
