"""The contact FMU in third-party masters: fmpy (validate, simulate_fmu) and libcosim (libcosimpy).

The reference is an independent NumPy/SciPy transcription of SPEC.md section 6 (eqs. 2.17-2.21):
the Keogh-Cole law (2.17) is solved in closed form through the Lambert W function (branch -1),
not by the FMU's Newton iteration, and the hysteretic damping alpha_c by SciPy's brentq on the
exact impact-energy relation. Both solve the same equations to rounding, and the map from
inputs to forces is well conditioned (relative condition number ~1 away from the law's
validity limit, which the inputs stay far below), so the outputs must agree to 1e-10 relative
(atol 1e-6 N for forces near contact onset, a billionth of the peak forces).

The FMU has no state: each row of a run holds the inputs the master set and the outputs of the
algebraic map of exactly those inputs.

Run through scripts/test, which builds target/fmu/contact.fmu and contact_disk.fmu first.
"""

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import lambertw

ROOT = Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "contact.fmu"
DISK_FMU = ROOT / "target" / "fmu" / "contact_disk.fmu"
GOLDEN = ROOT / "modelDescription" / "contact.xml"
INPUTS = ["rz", "ry", "vz", "vy", "Omega"]

# configs/contact-rig-nde.toml
RIG = dict(clearance=0.825e-3, rz_AJ=0.0, ry_AJ=0.0, R_s=0.025, mu=0.15, v_eps=0.01,
           E=206.4e9, nu=0.3, l_AJ=0.02, beta=0.98, v_impact=0.1, d_c=0.0)
# configs/contact-disk.toml: the same bearing with the disk system's clearance.
DISK = dict(RIG, clearance=0.8e-3)


def hysteretic_alpha(beta, v_impact):
    """alpha with int_{-beta v0}^{v0} x / (1 + alpha x) dx = 0 (impact energy balance)."""
    def balance(a):
        return math.log1p(a) - math.log1p(-beta * a) - (1 + beta) * a
    a = brentq(balance, 1.5 * (1 - beta) / 4, (1 - 1e-9) / beta, xtol=1e-16, rtol=1e-15)
    return a / v_impact


def keogh_cole(u, p):
    """(2.17): u = c F (ln(A/F) - 1), c = 2 (1 - nu^2)/(pi E l), A = 4 s_c / c. With
    t = u / (4 s_c): F = -A t / W_-1(-e t)."""
    c = 2 * (1 - p["nu"] ** 2) / (math.pi * p["E"] * p["l_AJ"])
    a = 4 * p["clearance"] / c
    t = u / (4 * p["clearance"])
    w = lambertw(-math.e * t, k=-1)
    assert abs(w.imag) < 1e-300
    return -a * t / w.real


def reference(rows, p):
    """Force on the rotor (Fz, Fy), radial force Fr and in_contact for each input row."""
    alpha = hysteretic_alpha(p["beta"], p["v_impact"])
    out = []
    for rz, ry, vz, vy, omega in rows:
        dz, dy = rz - p["rz_AJ"], ry - p["ry_AJ"]
        theta = math.atan2(dy, dz)                                   # (2.18)
        u = math.hypot(dz, dy) - p["clearance"]
        if u <= 0:
            out.append((0.0, 0.0, 0.0, False))
            continue
        rate = vz * math.cos(theta) + vy * math.sin(theta)
        law = p.get("law", 1)
        elastic = keogh_cole(u, p) if law == 1 else p["k_c"] * u if law == 2 else p["k_c"] * u ** p["n_c"]
        fr = max(0.0, elastic * (1 + alpha * rate) + p["d_c"] * rate)
        v_rel = p["R_s"] * omega - vz * math.sin(theta) + vy * math.cos(theta)   # (2.19)
        ft = p["mu"] * fr * math.tanh(v_rel / p["v_eps"])             # (2.20), regularised
        # (2.21) is the force on the bearing; the rotor gets minus it.
        fz = -(fr * math.cos(theta) - ft * math.sin(theta))
        fy = -(ft * math.cos(theta) + fr * math.sin(theta))
        out.append((fz, fy, fr, True))
    return np.array([o[:3] for o in out]), np.array([o[3] for o in out])


def assert_contact_flags_equal(flags, reference_flags, rows, p):
    """in_contact of the FMU equals the reference's, except where the radius is within rounding of
    the clearance: orbit() crosses the clearance exactly every 10 ms, at samples of the run, and
    there |r| - s_c is 0 or one ulp of s_c (1e-19 m) either way, decided by how each side rounds
    hypot (glibc's and Python's differ, and between versions), so contact or not there is a
    property of the machine, not of the model. The force at such a sample is below 1e-7 N
    either way, which the force comparisons' atol covers. Nothing else is near: the next samples
    are 9e-8 m off the clearance."""
    u = np.hypot(rows[:, 0] - p["rz_AJ"], rows[:, 1] - p["ry_AJ"]) - p["clearance"]
    decided = np.abs(u) > 1e-12 * p["clearance"]
    assert (~decided).sum() <= 8, "more samples at the clearance than the orbit's crossings"
    np.testing.assert_array_equal(np.asarray(flags)[decided], np.asarray(reference_flags)[decided])


def orbit(times, clearance, duration=0.05):
    """An orbit whose radius crosses the clearance (+-30 um at 50 Hz) while whirling forward at
    20 Hz, with the spin swept from -200 to +200 rad/s over `duration`: every sign of slip, in and
    out of contact."""
    radius = clearance + 30e-6 * np.sin(2 * math.pi * 50 * times)
    angle = 2 * math.pi * 20 * times
    whirl = 0.2 * np.cos(2 * math.pi * 3 * times)
    return np.column_stack([
        radius * np.cos(angle), radius * np.sin(angle),
        -whirl * np.sin(angle), whirl * np.cos(angle),
        -200.0 + 400.0 * times / duration,
    ])


@pytest.mark.parametrize("fmu", [FMU, DISK_FMU], ids=["rig_nde", "disk"])
def test_fmu_passes_fmpy_validation(fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu))
    assert problems == [], problems


def test_packed_model_description_is_the_reviewed_golden_file():
    with zipfile.ZipFile(FMU) as z:
        names = set(z.namelist())
        xml = z.read("modelDescription.xml").decode()
    assert {"modelDescription.xml", "binaries/linux64/contact.so", "resources/description.toml",
            "documentation/index.html"} <= names
    assert xml == GOLDEN.read_text()
    with zipfile.ZipFile(FMU) as z:
        doc = z.read("documentation/index.html").decode()
    assert "Direct feedthrough" in doc and "2/omega_c" in doc and "exp(pi h omega_c / 4)" in doc


def test_output_dependencies_list_the_inputs():
    from fmpy import read_model_description

    md = read_model_description(str(FMU))
    deps = {o.variable.name: sorted(d.name for d in o.dependencies) for o in md.outputs}
    assert deps == {"Fz": sorted(INPUTS), "Fy": sorted(INPUTS), "Fr": ["ry", "rz", "vy", "vz"],
                    "in_contact": ["ry", "rz"]}


@pytest.mark.parametrize("fmu,params", [(FMU, RIG), (DISK_FMU, DISK)], ids=["rig_nde", "disk"])
def test_fmpy_simulation_equals_the_independent_reference(fmu, params):
    from fmpy import simulate_fmu

    h = 1e-5
    table_t = np.linspace(0.0, 0.05, 2001)
    table_u = orbit(table_t, params["clearance"])
    signal = np.zeros(len(table_t), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    signal["time"] = table_t
    for j, name in enumerate(INPUTS):
        signal[name] = table_u[:, j]
    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=0.05, output_interval=h, input=signal,
                          output=["Fz", "Fy", "Fr", "in_contact", "alpha_c"] + INPUTS)
    assert len(result) == 5001
    held = np.column_stack([result[n] for n in INPUTS])
    # The inputs reached the FMU: row k+1 holds the inputs fmpy set at t_k, the scripted orbit
    # linearly interpolated from the table (spacing 2.5e-5 s: error <= (2 pi 50 Hz 2.5e-5 s)^2/8
    # = 7.7e-6 of the amplitude).
    deviation = np.abs(held[1:] - orbit(result["time"][:-1], params["clearance"])) / np.abs(table_u).max(axis=0)
    assert deviation.max() < 1e-5, deviation.max(axis=0)
    # The balance is a small difference of O(a) terms (a = alpha v0 = 0.03): its slope at the
    # root is a (1 - beta^2)/2 = 6e-4, so a rounding of ~1e-17 in it moves the root by ~2e-14,
    # 1e-12 of a; two independent solutions agree to a few times that.
    np.testing.assert_allclose(result["alpha_c"][-1], hysteretic_alpha(params["beta"], params["v_impact"]), rtol=1e-11)

    forces, in_contact = reference(held, params)
    outputs = np.column_stack([result["Fz"], result["Fy"], result["Fr"]])
    assert_contact_flags_equal(result["in_contact"], in_contact, held, params)
    assert 0.2 < in_contact.mean() < 0.8, "the run goes in and out of contact"
    assert forces[:, 2].max() > 1e4, "the run reaches forces of tens of kN"
    np.testing.assert_allclose(outputs, forces, rtol=1e-10, atol=1e-6)
    # Friction in both directions: the tangential force on the rotor changes sign with the slip.
    theta = np.arctan2(held[:, 1], held[:, 0])
    tangential = -result["Fz"] * np.sin(theta) + result["Fy"] * np.cos(theta)
    assert (tangential[in_contact] > 0).any() and (tangential[in_contact] < 0).any()


@pytest.mark.parametrize("law", [
    dict(law=2, k_c=2e9, d_c=3e4, beta=0.9, v_impact=0.05),
    dict(law=3, k_c=3e11, n_c=1.5, d_c=0.0, beta=0.7, v_impact=0.2, mu=0.3, rz_AJ=-5e-6, ry_AJ=8e-6),
], ids=["linear_viscous", "hunt_crossley_eccentric"])
def test_penalty_laws_set_through_start_values_equal_the_reference(law):
    from fmpy import simulate_fmu

    params = dict(RIG, **law)
    table_t = np.linspace(0.0, 0.05, 2001)
    table_u = orbit(table_t, params["clearance"])
    signal = np.zeros(len(table_t), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    signal["time"] = table_t
    for j, name in enumerate(INPUTS):
        signal[name] = table_u[:, j]
    result = simulate_fmu(str(FMU), start_time=0.0, stop_time=0.05, output_interval=1e-5, input=signal,
                          start_values=law, output=["Fz", "Fy", "Fr", "in_contact"] + INPUTS)
    held = np.column_stack([result[n] for n in INPUTS])
    forces, in_contact = reference(held, params)
    assert_contact_flags_equal(result["in_contact"], in_contact, held, params)
    assert in_contact.any() and not in_contact.all()
    np.testing.assert_allclose(np.column_stack([result["Fz"], result["Fy"], result["Fr"]]), forces, rtol=1e-10, atol=1e-6)


def test_libcosim_runs_the_fmu_and_equals_the_reference():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    h_ns = 10_000  # 1e-5 s; libcosim counts time in integer nanoseconds
    execution = CosimExecution.from_step_size(step_size=h_ns)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(FMU), instance_name="aux_nde"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)

    n = 2000
    inputs = orbit(np.arange(n) * h_ns * 1e-9, RIG["clearance"])
    for j, name in enumerate(INPUTS):
        assert execution.real_initial_value(slave_index=index, variable_reference=refs[name], value=float(inputs[0, j]))
    outputs = []
    for k in range(n):
        manipulator.slave_real_values(slave_index=index, variable_references=[refs[m] for m in INPUTS],
                                      values=[float(v) for v in inputs[k]])
        assert execution.step(step_count=1)
        outputs.append(observer.last_real_values(slave_index=index, variable_references=[refs[m] for m in ["Fz", "Fy", "Fr"]]))
    assert execution.status().current_time == n * h_ns
    forces, in_contact = reference(inputs, RIG)
    assert 0.2 < in_contact.mean() < 0.8
    np.testing.assert_allclose(np.array(outputs), forces, rtol=1e-10, atol=1e-6)
