"""target/ssp/disk_contact.ssp (configs/systems/disk_contact.toml): the disk system of thesis 4.3
and its auxiliary bearing as two FMUs, at Omega = 180 rad/s with 0.4 mm eccentricity, where the
unbalance force (648 N) exceeds the contact-free limit (535 N, docs/CONTACT_MODES.md).

- libcosim, fmpy's simulate_ssp and the project's runner (`rotorfmu simulate`) run the same
  fixed-step Jacobi scheme on the same FMUs, so they agree to rounding.
- Physics: the orbit is the closed-form unbalance response until it reaches the clearance; then
  the disk stays in contact (the contact-free orbit, 0.968 mm, lies outside the 0.8 mm bearing);
  and the co-simulated contact agrees with the contact integrated inside the rotor FMU
  (disk_contact_rotor.fmu, located impacts) on the penetration depth.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
from rotorfmu_scenarios import rig_scenarios
SSP = ROOT / "target" / "ssp" / "disk_contact.ssp"
FMU = ROOT / "target" / "fmu"
STOP = 0.2
STEP = 1e-5
M, D, K, OMEGA, EPS, CLEARANCE = 50.0, 1400.0, 1e6, 180.0, 4e-4, 0.8e-3
OUTPUTS = ["rotor.aux.rz", "rotor.aux.ry", "contact.Fz", "contact.Fy"]


def run_libcosim():
    rows, _ = rig_scenarios.run_in_libcosim(SSP, int(round(STOP / STEP)), OUTPUTS)
    return rows


def run_rotorfmu(tmp_path):
    out = tmp_path / "disk_contact.csv"
    subprocess.run([str(ROOT / "target" / "release" / "rotorfmu"), "simulate", str(SSP), "--stop", str(STOP), "--out", str(out),
                    "--record", ",".join(OUTPUTS)], check=True, capture_output=True, text=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    return np.column_stack([data[n.replace(".", "")] if n.replace(".", "") in data.dtype.names else data[n] for n in OUTPUTS])[1:]


@pytest.fixture(scope="module")
def libcosim_rows():
    return run_libcosim()


def test_libcosim_and_the_project_runner_agree(libcosim_rows, tmp_path):
    ours = run_rotorfmu(tmp_path)
    assert ours.shape == libcosim_rows.shape
    for column, name in enumerate(OUTPUTS):
        scale = np.abs(libcosim_rows[:, column]).max()
        assert scale > 0, name
        # The same arithmetic in the same order (docs/SYSTEMS.md, `rotorfmu simulate`): 1e-12.
        assert np.abs(ours[:, column] - libcosim_rows[:, column]).max() <= 1e-12 * scale, name


def test_fmpy_simulate_ssp_agrees(libcosim_rows):
    from fmpy.ssp.simulation import simulate_ssp

    parameters = rig_scenarios.ssd_parameter_set(SSP)
    assert ("rotor.disk.eps", EPS) in [(p.name, p.value) for p in parameters.parameters]
    result = simulate_ssp(str(SSP), stop_time=STOP, step_size=STEP, parameter_set=parameters)
    for column, name in enumerate(OUTPUTS[:2]):
        scale = np.abs(libcosim_rows[:, column]).max()
        # Identical until the first impact; after it, a contact force 1e4 times the unbalance
        # force amplifies rounding, so 1e-6 of the orbit over the whole run.
        assert np.abs(result[name][: len(libcosim_rows)] - libcosim_rows[:, column]).max() <= 1e-6 * scale, name


def test_the_disk_meets_the_bearing_and_stays_in_contact(libcosim_rows):
    t = STEP * np.arange(1, len(libcosim_rows) + 1)
    w = libcosim_rows[:, 0] + 1j * libcosim_rows[:, 1]
    radius = np.abs(w)
    first = int(np.argmax(radius > CLEARANCE))
    assert first > 0, "no contact"
    # Before contact: the closed-form response to the unbalance switched on at t = 0 at rest,
    # steady part plus the free transient that cancels it (M w'' + D w' + K w = M eps W^2 e^{jWt}).
    steady = M * EPS * OMEGA**2 / (K - M * OMEGA**2 + 1j * OMEGA * D)
    poles = np.roots([M, D, K])
    # w(0) = 0, w'(0) = 0: w = steady e^{jWt} + c1 e^{p1 t} + c2 e^{p2 t}.
    c = np.linalg.solve(np.array([[1, 1], poles]), -steady * np.array([1, 1j * OMEGA]))
    exact = steady * np.exp(1j * OMEGA * t) + c[0] * np.exp(poles[0] * t) + c[1] * np.exp(poles[1] * t)
    before = slice(0, first)
    # The rotor FMU steps exactly (modal exponentials): 1e-9 of the clearance.
    assert np.abs(w[before] - exact[before]).max() < 1e-9 * CLEARANCE
    # Contact persists: the contact-free orbit (|steady| = 0.968 mm) lies outside the bearing,
    # and from the first impact on contact recurs in every 0.05 s window.
    assert abs(steady) > CLEARANCE
    after = t > t[first]
    for start in np.arange(t[first], STOP - 0.05, 0.05):
        window = (t > start) & (t <= start + 0.05)
        assert radius[window].max() > CLEARANCE, start
    force = np.hypot(libcosim_rows[:, 2], libcosim_rows[:, 3])
    assert force[after].max() > 10 * M * EPS * OMEGA**2  # impacts, not a gentle rub


def first_impact(time, rz, ry, window=2e-3):
    """Time of the first sample beyond the clearance, and the largest penetration of that impact."""
    radius = np.hypot(rz, ry)
    first = int(np.argmax(radius > CLEARANCE))
    assert first > 0
    impact = (time >= time[first]) & (time <= time[first] + window)
    return time[first], radius[impact].max() - CLEARANCE


def test_the_cosimulated_contact_converges_to_the_integrated_one(tmp_path):
    """The co-simulation holds the contact force over each communication step, an explicit
    coupling of first order: the first impact's penetration converges to that of the contact
    integrated inside the rotor FMU (disk_contact_rotor.fmu, impacts located within the step), its
    error halving with the step. Measured: 7.753, 7.558, 7.462 um at 10, 5, 2.5 us against
    7.368 um integrated (errors 0.386, 0.190, 0.094 um). Later impacts are not compared: the
    bouncing is sensitive to its history."""
    from fmpy import simulate_fmu

    res = simulate_fmu(str(FMU / "disk_contact_rotor.fmu"), stop_time=0.05, output_interval=1e-6,
                       start_values={"Omega": OMEGA, "disk.eps": EPS}, output=["aux.rz", "aux.ry"])
    t_ref, reference = first_impact(res["time"], res["aux.rz"], res["aux.ry"])
    errors = []
    for step in (1e-5, 5e-6, 2.5e-6):
        out = tmp_path / f"h{step}.csv"
        subprocess.run([str(ROOT / "target" / "release" / "rotorfmu"), "simulate", str(SSP), "--stop", "0.05", "--step", str(step),
                        "--out", str(out), "--record", "rotor.aux.rz,rotor.aux.ry"], check=True, capture_output=True)
        data = np.loadtxt(out, delimiter=",", skiprows=1)
        t_first, penetration = first_impact(data[:, 0], data[:, 1], data[:, 2])
        assert abs(t_first - t_ref) <= step + 1e-6  # the same instant, to a step (and the 1 us output grid)
        errors.append(penetration - reference)
    print("penetration", reference, "errors", errors)
    assert 5e-6 < reference < 1e-5  # a few microns of Hertzian deflection at the first impact
    assert all(e > 0 for e in errors)  # the held force acts late: the co-simulated disk goes deeper
    assert errors[0] < 0.1 * reference  # 5 % at the SSD's 10 us
    for coarse, fine in zip(errors, errors[1:]):
        assert 1.7 < coarse / fine < 2.3  # first order
