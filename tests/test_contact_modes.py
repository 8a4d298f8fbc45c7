"""Contact-mode predictions (thesis 4.3.4-4.3.5) checked by simulation with the built rotor FMU.

`rotorfmu contact-modes` (docs/CONTACT_MODES.md) predicts periodic contact modes of the disk
system and their stability (4.40). Here the disk-with-contact rotor FMU
(target/fmu/disk_contact_rotor.fmu, Keogh-Cole contact integrated inside the FMU) is started on
a predicted mode and run for many contact periods: a mode the analysis calls stable must persist
(impacts keep coming at the predicted contact point phase and period), an unstable one must
leave it (thesis 4.3.5: mode A at 180 rad/s makes a few contacts and goes contact-free).

Initial state: the FMU has no state parameters, so it is reached by a forcing phase. From rest
and without unbalance, piecewise-constant forces on `disk.Fz`, `disk.Fy` (held over whole
communication steps, so the FMU's exact zero-order-hold flow applies) are chosen (minimum norm)
to reach the mode's state at mid-flight exactly; then the unbalance is switched on with the
phase the mode needs. The mid-flight state is computed here independently of the analysis:
only omega_c and psi are taken from the CLI; the orbit between impacts is the free linear
motion from q(0) = s_c e^{j psi} whose velocity makes it return to the clearance at
s_c e^{j(Omega T_c + psi)} after T_c (a 2x2 real linear solve), and its impulse is checked
against the CLI's p.

Restitution: the FMU's `beta = 0.98` is a velocity ratio (docs/CONTACT.md), the analysis's beta
an energy ratio (4.28); the analysis is run with beta = 0.98^2 to describe the same contact.
"""

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

ROOT = Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "disk_contact_rotor.fmu"
CLI = ROOT / "target" / "release" / "rotorfmu"
M, D, K, S_C, MU = 50.0, 1400.0, 1.0e6, 0.8e-3, 0.15
BETA_ENERGY = 0.98**2
H = 2e-5  # communication step [s]: 700 steps per contact period at 459 rad/s

pytestmark = pytest.mark.skipif(not (FMU.exists() and CLI.exists()), reason="build target/fmu and rotorfmu first")


def predicted_modes(omega, eps):
    out = subprocess.run([str(CLI), "contact-modes", str(ROOT / "configs" / "disk-contact.toml"), "--omega", str(omega), "--station", "aux",
                          "--eps", str(eps), "--beta", str(BETA_ENERGY)], capture_output=True, text=True, check=True).stdout
    rows = [line.split(",") for line in out.splitlines() if line and not line.startswith("#") and not line.startswith("omega_c")]
    return [dict(omega_c=float(r[0]), force=float(r[5]), psi=float(r[6]), impulse=float(r[8]), stable=r[9] == "true") for r in rows if r[6]]


def flow(t):
    """Exact flow of x = [q, v] (real z and y rows stacked as complex) over t, and the response to
    a unit force held constant: x(t) = E x0 + G f."""
    a = np.array([[0, 1], [-K / M, -D / M]])
    big = np.zeros((3, 3))
    big[:2, :2] = a * t
    big[1, 2] = t / M
    e = expm(big)
    return e[:2, :2], e[:2, 2]


def free_flight(x0, omega, force, t, steps=4000):
    """State after t of the free motion under the rotating force `force e^{j Omega s}` (exact
    for the linear system, by superposition: homogeneous flow + particular synchronous solution)."""
    lam = 1j * omega
    particular = force / (K - omega**2 * M + lam * D)  # q_p(s) = X e^{j Omega s}
    xp0 = np.array([particular, lam * particular])
    e, _ = flow(t)
    return e @ (x0 - xp0) + xp0 * np.exp(lam * t)


def mode_orbit_start(mode, omega):
    """q(0+), v(0+) of the periodic orbit with impacts at q = s_c e^{j psi} every T_c."""
    tc = 2 * math.pi / mode["omega_c"]
    q0 = S_C * np.exp(1j * mode["psi"])
    target = S_C * np.exp(1j * (omega * tc + mode["psi"]))
    base = free_flight(np.array([q0, 0.0]), omega, mode["force"], tc)[0]
    cols = [free_flight(np.array([q0, v]), omega, mode["force"], tc)[0] - base for v in (1.0, 1j)]
    a = np.array([[cols[0].real, cols[1].real], [cols[0].imag, cols[1].imag]])
    rhs = target - base
    v = np.linalg.solve(a, [rhs.real, rhs.imag])
    return q0, v[0] + 1j * v[1], tc


def run_mode(mode, omega, periods):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    q0, v0, tc = mode_orbit_start(mode, omega)
    # Consistency with the CLI's impulse: the orbit's velocity jump at the impact.
    v_before = free_flight(np.array([q0, v0]), omega, mode["force"], tc)[1] * np.exp(-1j * omega * tc)
    jump = (v0 - v_before) * np.exp(-1j * mode["psi"])  # rotating axes: normal = real
    impulse = -M * jump.real
    # start state: the orbit's point deepest inside the clearance (mode time tau), so that the
    # forcing phase can reach it without touching the bearing
    taus = np.linspace(0.05, 0.95, 91) * tc
    tau = min(taus, key=lambda s: abs(free_flight(np.array([q0, v0]), omega, mode["force"], s)[0]))
    x_mid = free_flight(np.array([q0, v0]), omega, mode["force"], tau)
    # forcing phase: n segments of held force, from rest, no unbalance; the forces minimise the
    # squared displacement at the segment ends (keeps the path inside the clearance) subject to
    # reaching the start state exactly: f = Q^-1 C^H (C Q^-1 C^H)^-1 x.
    n_seg, seg_steps = 40, 50
    e_seg, g_seg = flow(seg_steps * H)
    powers = [np.eye(2)]
    for _ in range(n_seg):
        powers.append(e_seg @ powers[-1])
    path = np.array([[(powers[i - k] @ g_seg)[0] if k <= i else 0.0 for k in range(n_seg)] for i in range(n_seg)], dtype=complex)
    final = np.array([powers[n_seg - 1 - k] @ g_seg for k in range(n_seg)], dtype=complex).T
    q_mat = path.conj().T @ path
    q_mat += 1e-9 * np.trace(q_mat).real / n_seg * np.eye(n_seg)
    qi_ch = np.linalg.solve(q_mat, final.conj().T)
    forces = qi_ch @ np.linalg.solve(final @ qi_ch, x_mid)
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    where = extract(str(FMU))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["Omega"]], [omega])
    t, step = 0.0, 0
    outs = [vr[n] for n in ("aux.rz", "aux.ry", "aux.vz", "aux.vy", "aux.Fr")]
    prep_gap = 0.0
    for f in forces:
        fmu.setReal([vr["disk.Fz"], vr["disk.Fy"]], [f.real, f.imag])
        for _ in range(seg_steps):
            fmu.doStep(t, H)
            t = (step + 1) * H
            step += 1
            rz, ry, _, _, fr = fmu.getReal(outs)
            prep_gap = max(prep_gap, math.hypot(rz, ry))
    rz, ry, vz, vy, _ = fmu.getReal(outs)
    reached = abs(complex(rz, ry) - x_mid[0]) / S_C, abs(complex(vz, vy) - x_mid[1]) / abs(x_mid[1])
    # unbalance on: force m eps Omega^2 e^{j(phi + eps_phase)} must equal F_d e^{j Omega (tau + s)}
    t0 = t
    eps = mode["force"] / (M * omega**2)
    fmu.setReal([vr["disk.Fz"], vr["disk.Fy"], vr["disk.eps"], vr["disk.eps_phase"]], [0.0, 0.0, eps, omega * (tau - t0)])
    samples = []
    n_run = int(round(periods * tc / H))
    for k in range(n_run):
        fmu.doStep(t, H)
        t = (step + 1) * H
        step += 1
        rz, ry, _, _, fr = fmu.getReal(outs)
        samples.append((t - t0 + tau, complex(rz, ry), fr))
    fmu.terminate()
    fmu.freeInstance()
    return dict(impulse=impulse, reached=reached, prep_gap=prep_gap, samples=samples, tc=tc)


def impacts(samples, omega):
    """Contact events: (time, rotating-frame phase of the contact point) at each peak of Fr."""
    events = []
    inside = False
    best = None
    for s, q, fr in samples:
        if fr > 0:
            if not inside or fr > best[2]:
                best = (s, q, fr)
            inside = True
        elif inside:
            events.append((best[0], np.angle(best[1] * np.exp(-1j * omega * best[0]))))
            inside = False
    return events


@pytest.mark.parametrize("omega,eps,stable", [(180.0, 0.266e-3, True), (180.0, 0.266e-3, False), (300.0, 0.266e-3, True), (300.0, 0.266e-3, False)])
def test_stable_mode_persists_unstable_mode_leaves(omega, eps, stable):
    modes = [m for m in predicted_modes(omega, eps) if m["omega_c"] > omega and m["omega_c"] < 5 * omega and m["stable"] == stable]
    assert len(modes) == 1, modes
    mode = modes[0]
    periods = 60
    r = run_mode(mode, omega, periods)
    # The independent orbit needs the CLI's impulse (energy balance 4.28 and force balance 4.24
    # agree): within 1e-6 relative (both exact linear algebra; the root is bisected to 1e-12).
    assert abs(r["impulse"] - mode["impulse"]) < 1e-6 * mode["impulse"], (r["impulse"], mode["impulse"])
    # The forcing phase stayed inside the clearance and reached the start state (exact ZOH flow
    # of the FMU and of flow() here: rounding only, 1e-9 relative).
    assert r["prep_gap"] < S_C, r["prep_gap"]
    assert r["reached"][0] < 1e-9 and r["reached"][1] < 1e-9, r["reached"]
    events = impacts(r["samples"], omega)
    tc = r["tc"]
    late = [e for e in events if e[0] > (periods - 15) * tc]
    if stable:
        # Persists: an impact every period over the last 15 (the first impact comes within one
        # period of the start), at the predicted phase psi of the contact point from the force
        # direction (the analysis's rotating frame is at Omega t + psi). Measured over the last
        # 15 periods: |psi error| <= 0.018 rad (180 rad/s) and 0.013 rad (300 rad/s), period
        # within 0.4 %. The FMU's contact is Hertzian (~0.5 ms long, restitution depending on
        # the impact speed), the analysis's instantaneous: bounds 0.05 rad and 1 %.
        assert len(late) >= 14, (len(events), events[-3:])
        phases = np.array([p for _, p in late])
        assert np.max(np.abs(np.angle(np.exp(1j * (phases - mode["psi"]))))) < 0.05, (phases, mode["psi"])
        gaps = np.diff([s for s, _ in late])
        assert np.max(np.abs(gaps / tc - 1)) < 0.01, gaps / tc
    else:
        # Leaves: a few impacts (measured 3 at 180 rad/s, as the thesis's Figure 4.7 shows for
        # mode A, and 1 at 300 rad/s), then none; the rotor settles on the contact-free
        # synchronous orbit of radius |F_d / (K - Omega^2 M + j Omega D)| (0.81 / 0.42 s_c):
        # within 1 % over the last 15 periods (transients decay as exp(-D t / 2M): below e^-8 by then).
        assert len(events) < 10 and not late, (len(events), late[:5])
        radius = mode["force"] / abs(K - omega**2 * M + 1j * omega * D)
        tail = np.array([abs(q) for s, q, _ in r["samples"] if s > (periods - 15) * tc])
        assert np.max(np.abs(tail / radius - 1)) < 0.01, (tail.min() / radius, tail.max() / radius)
