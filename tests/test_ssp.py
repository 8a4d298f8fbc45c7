"""The rig's SSP archives (target/ssp/*.ssp, `rotorfmu system configs/systems/*.toml`, written by
scripts/build-fmus) in both masters, against rotorfmu_scenarios.simulate_rig's hand-wired libcosim run of
the same four FMUs.

Both masters step the same FMUs with the same 0.1 ms communication step and pass outputs to inputs
between steps (libcosim's fixed-step algorithm, fmpy's simulate_ssp loop), so a correct SSP gives
the hand-wired answer to rounding; observed: identical in libcosim, 2e-19 m in fmpy (of a 0.29 mm
peak). The bound, 1e-9 of the peak, would catch any wiring, parameter or step-size mistake: a
single swapped axis, i_g left at its 0.65 A, or another step size moves the answer by percent.

libcosim drives the force pulse of simulate_rig.py (100 N for 15 ms at nde) through its override
manipulator on the SSP-loaded execution. fmpy's simulate_ssp drives inputs only through
system-level connectors, which libcosim refuses (SPEC 13), and applies no ParameterBindings of the
SSD, only a parameter set its caller passes (docs/SYSTEMS.md): so there the SSD's own bindings,
read by fmpy's reader, are passed as that set, and the force is a held 50 N through the start
value of the rotor's free input nde.Fz, compared with simulate_rig.py holding the same force.

The SSPs' rotor is rig_contact_rotor.fmu (the rig with its node-15 auxiliary bearing), the
hand-wired reference's rig_rotor.fmu (none): equal as long as nothing touches the 0.825 mm
bearing, which each comparison checks (the 100 N pulse peaks at 0.68 mm at nde).
"""

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SSP = ROOT / "target" / "ssp"
from rotorfmu_scenarios import rig_scenarios

DURATION = 0.1
STEPS = 1000  # of 0.1 ms, the SSD's step size
PULSE, PULSE_LENGTH = 100.0, 0.015
# fmpy's held force: 100 N held would swing the non-driven end to 0.8296 mm, into the 0.825 mm
# auxiliary bearing the SSP's rotor has (rig_contact_rotor.fmu), which the hand-wired reference
# (rig_rotor.fmu) has not; half of it stays clear (peak below), so both are contact-free.
HELD_FORCE = 50.0
CLEARANCE = 0.825e-3  # configs/rig-contact.toml, s_c of the node-15 auxiliary bearing
CURRENTS = [f"{b}.i_{a}" for b in ("amb_de", "amb_nde") for a in ("z", "y")]
# Agreement to rounding: see the module doc.
RELATIVE_BOUND = 1e-9


def open_in_libcosim(name):
    return rig_scenarios.load_ssp(SSP / f"{name}.ssp")


def test_libcosim_runs_the_rig_pd_ssp_as_the_hand_wired_loop():
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    from rotorfmu_scenarios import simulate_rig

    execution, index, refs = open_in_libcosim("rig_pd")
    assert sorted(index) == ["amb_de", "amb_nde", "pd", "rotor"]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    force = refs["rotor"]["nde.Fz"]
    pulse_steps = int(round(PULSE_LENGTH / 1e-4))
    rows = []
    for k in range(STEPS):
        if k in (0, pulse_steps):
            manipulator.slave_real_values(slave_index=index["rotor"], variable_references=[force], values=[PULSE if k == 0 else 0.0])
        assert execution.step(step_count=1), f"step {k} failed"
        values = observer.last_real_values(slave_index=index["rotor"], variable_references=[refs["rotor"][o] for o in simulate_rig.OUTPUTS])
        values += [observer.last_real_values(slave_index=index["pd"], variable_references=[refs["pd"][c]])[0] for c in CURRENTS]
        rows.append(values)
    # The step size came from the SSD's OSP annotation: 1000 steps are 0.1 s.
    assert execution.status().current_time == 100_000_000
    # The SSD's parameter bindings were applied: no gravity current in either bearing.
    for bearing in ("amb_de", "amb_nde"):
        assert observer.last_real_values(slave_index=index[bearing], variable_references=[refs[bearing]["i_g"]]) == [0.0]

    _, reference, _ = simulate_rig.simulate(DURATION, pulse=PULSE, pulse_length=PULSE_LENGTH)
    rows, reference = np.array(rows), np.array(reference)
    assert rows.shape == reference.shape == (STEPS, len(simulate_rig.OUTPUTS) + len(CURRENTS))
    # Contact-free (module doc): the reference has no auxiliary bearing.
    assert np.hypot(reference[:, 0], reference[:, 1]).max() < 0.95 * CLEARANCE
    displacement_peak = np.abs(reference[:, 0]).max()
    assert displacement_peak > 1e-4  # the pulse moved the rotor: the comparison is not of zeros
    for column, name in enumerate(simulate_rig.OUTPUTS + CURRENTS):
        scale = np.abs(reference[:, column]).max()
        difference = np.abs(rows[:, column] - reference[:, column]).max()
        assert difference <= RELATIVE_BOUND * max(scale, 1e-12), (name, difference, scale)


def test_fmpy_reads_and_runs_the_rig_pd_ssp_as_the_hand_wired_loop():
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    from rotorfmu_scenarios import simulate_rig

    ssp = str(SSP / "rig_pd.ssp")
    ssd = read_ssd(ssp)  # validates SystemStructure.ssd against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["rotor", "amb_de", "amb_nde", "pd"]
    assert len(ssd.system.connections) == 16
    # fmpy's simulate_ssp applies only the parameter set it is given, so the SSD's own bindings
    # (i_g = 0 on both bearings) are handed over, with the held force on the free input nde.Fz.
    parameters = [
        Parameter(name=f"{component.name}.{p.name}", type=p.type, value=float(p.value))
        for component in ssd.system.elements
        for binding in component.parameterBindings
        for values in binding.parameterValues
        for p in values.parameters
    ]
    assert sorted((p.name, p.value) for p in parameters) == [("amb_de.i_g", 0.0), ("amb_nde.i_g", 0.0)]
    parameters.append(Parameter(name="rotor.nde.Fz", type="Real", value=HELD_FORCE))
    result = simulate_ssp(ssp, stop_time=DURATION, step_size=1e-4, parameter_set=ParameterSet(parameters=parameters))
    # fmpy records the connected ports; its row k holds the values after step k + 1, as
    # simulate_rig.py's row k.
    assert len(result) == STEPS

    # The same held force in the hand-wired libcosim loop.
    _, reference, _ = simulate_rig.simulate(DURATION, pulse=HELD_FORCE, pulse_length=DURATION)
    reference = np.array(reference)
    # The hand-wired rotor (rig_rotor.fmu) has no auxiliary bearing: the run must stay clear of it.
    assert np.hypot(reference[:, 0], reference[:, 1]).max() < 0.95 * CLEARANCE
    compared = [(f"rotor.{o}", column) for column, o in enumerate(simulate_rig.OUTPUTS) if f"rotor.{o}" in result.dtype.names]
    compared += [(f"pd.{c}", len(simulate_rig.OUTPUTS) + i) for i, c in enumerate(CURRENTS)]
    assert [name for name, _ in compared] == ["rotor.amb_de.rz", "rotor.amb_nde.rz", "rotor.s11.rz"] + [f"pd.{c}" for c in CURRENTS]
    assert np.abs(reference[:, simulate_rig.OUTPUTS.index("amb_nde.rz")]).max() > 1e-4  # the force moved the rotor
    for name, column in compared:
        scale = np.abs(reference[:, column]).max()
        difference = np.abs(result[name] - reference[:, column]).max()
        assert difference <= RELATIVE_BOUND * max(scale, 1e-12), (name, difference, scale)


@pytest.mark.parametrize("name, controller", [("rig_hinf_hard", "hinf"), ("rig_hinf_soft", "hinf"), ("rig_lpv", "lpv")])
def test_libcosim_loads_the_hinf_ssps_with_every_connection(name, controller):
    """The H-infinity systems (LTI and the gain-scheduled rig_lpv) load and close the loop: a 1 N
    pulse at nde reaches the currents of both bearings through the controller."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    execution, index, refs = open_in_libcosim(name)
    assert sorted(index) == sorted(["amb_de", "amb_nde", controller, "rotor"])
    index["hinf"], refs["hinf"] = index[controller], refs[controller]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    manipulator.slave_real_values(slave_index=index["rotor"], variable_references=[refs["rotor"]["nde.Fz"]], values=[1.0])
    assert execution.step(step_count=50)
    # The controller's outputs arrive at the bearings' inputs (the connections exist).
    for bearing in ("amb_de", "amb_nde"):
        sent = observer.last_real_values(slave_index=index["hinf"], variable_references=[refs["hinf"][f"{bearing}.i_z"]])[0]
        received = observer.last_real_values(slave_index=index[bearing], variable_references=[refs[bearing]["i_z"]])[0]
        assert np.isfinite(sent) and sent != 0.0
        assert received == sent


@pytest.mark.parametrize("name, controller", [("rig_pd", "rig_pd"), ("rig_hinf_hard", "rig_hinf_hard"), ("rig_hinf_soft", "rig_hinf_soft"),
                                              ("rig_lpv", "rig_lpv")])
def test_each_ssp_carries_the_built_fmus_once(name, controller):
    """The two bearings share resources/amb.fmu, and every resource is the FMU scripts/build-fmus
    just wrote (not a stale copy)."""
    import zipfile

    with zipfile.ZipFile(SSP / f"{name}.ssp") as archive:
        names = sorted(archive.namelist())
        assert names == sorted(["SystemStructure.ssd", "resources/amb.fmu", f"resources/{controller}.fmu", "resources/rig_contact_rotor.fmu"])
        for resource in (n for n in names if n.startswith("resources/")):
            fmu = ROOT / "target" / "fmu" / Path(resource).name
            assert archive.read(resource) == fmu.read_bytes(), resource


# --- The node-15 auxiliary bearing in the rig systems (rig_contact_rotor.fmu) ---
#
# The bearing is integrated in the rotor FMU (configs/rig-contact.toml), so the contact's slip
# speed (2.19) is the rotor's own input Omega: one speed, whichever master sets it (docs/SYSTEMS.md,
# "Speed"). The tests below hold a force that presses node 15 into the ring (it chatters on it:
# 76 % of the steps end in contact) and ramp Omega through zero, step by step as
# scripts/scenario_runup.py does, where the friction force tanh(v_rel / v_eps) is not saturated
# and so depends on the speed: the contact force the FMU reports must be the negated (2.21) with
# the speed the rotor has in that step.

CONTACT_STATION = "nde"
CONTACT_RECORDED = ["rotor.Omega"] + [f"rotor.{CONTACT_STATION}.{v}" for v in ("rz", "ry", "vz", "vy", "Fcz", "Fcy", "Fr")]
PRESS = 400.0  # [N] held at nde: the contact-free static deflection would be beyond the clearance
RAMP_START, RAMP_STEPS, RAMP_FROM, RAMP_TO = 1000, 1000, -4.0, 4.0  # from 0.1 s over 0.1 s [rad/s]
# |R_s Omega| < 3 v_eps (friction below 99 % of Coulomb) for |Omega| < 1.2 rad/s: 30 % of the ramp.


def rig_contact_parameters():
    """mu, R_s, v_eps of the rig's auxiliary bearing: configs/rig-contact.toml, and the defaults
    of rotorsim::contact (docs/ROTOR_CONFIG.md) for the keys it leaves out."""
    import tomllib

    with open(ROOT / "configs" / "rig-contact.toml", "rb") as fh:
        contact = next(c for c in tomllib.load(fh)["model"]["contacts"] if c["station"] == CONTACT_STATION)
    return contact.get("mu", 0.15), contact.get("R_s", 0.025), contact.get("v_eps", 0.01)


def speed_ramp():
    """{step: Omega} for every step of the ramp (set before the step, held over it)."""
    return {RAMP_START + k: RAMP_FROM + (RAMP_TO - RAMP_FROM) * (k + 0.5) / RAMP_STEPS for k in range(RAMP_STEPS)}


def contact_force_from_the_rotor_speed(rows, omega):
    """The force on the rotor at the auxiliary bearing from the recorded orbit, the FMU's radial
    force and the speed `omega`: F = -F_cr n + F_ct t, F_ct = mu F_cr tanh(v_rel / v_eps),
    v_rel = R_s Omega - v_z sin theta + v_y cos theta (docs/CONTACT.md, (2.18)-(2.21))."""
    mu, radius, v_eps = rig_contact_parameters()
    _, rz, ry, vz, vy, _, _, fr = rows.T
    theta = np.arctan2(ry, rz)
    slip = radius * omega - vz * np.sin(theta) + vy * np.cos(theta)
    tangential = mu * fr * np.tanh(slip / v_eps)
    return -fr * np.cos(theta) + tangential * np.sin(theta), -fr * np.sin(theta) - tangential * np.cos(theta)


def check_contact_follows_the_speed(rows):
    """rows: CONTACT_RECORDED after every step from step 0 (row k after step k)."""
    ramp = speed_ramp()
    steps = np.arange(len(rows))

    def held(k):  # the speed over step k: the last one set at or before it
        return ramp[min(max(k, RAMP_START), RAMP_START + RAMP_STEPS - 1)] if k >= RAMP_START else RAMP_FROM

    set_speed = np.array([held(k) for k in steps])
    in_ramp = (steps >= RAMP_START) & (steps < RAMP_START + RAMP_STEPS)
    # The rotor holds the speed the master set (the run starts at RAMP_FROM, set at step 0).
    np.testing.assert_array_equal(rows[:, 0], set_speed)
    touching = in_ramp & (rows[:, 7] > 0)
    slip_dependent = touching & (np.abs(set_speed) < 1.2)
    # The test is not vacuous: enough contact steps, over enough of the ramp, to check the law at
    # many speeds. Not a fixed fraction: node 15 chatters on the ring, and the count of contact
    # steps follows rounding in the rotor step (644 of 1000 before the blocked matrix-vector
    # kernel, 418 after; docs/BENCHMARKS.md on contact amplifying rounding).
    assert touching.sum() > 200 and slip_dependent.sum() > 100
    fz, fy = contact_force_from_the_rotor_speed(rows[touching], set_speed[touching])
    scale = rows[touching, 7].max()
    # The same formula from the same doubles: rounding (1e-9 of the peak radial force, 2.8 kN;
    # measured 1.1e-13 N in both masters).
    assert np.abs(rows[touching, 5] - fz).max() <= 1e-9 * scale
    assert np.abs(rows[touching, 6] - fy).max() <= 1e-9 * scale
    # ... and the check would see a contact that lagged one step behind the rotor's speed (0.008
    # rad/s, 2e-4 m/s of slip = 0.02 v_eps): its force differs by far more than the bound
    # (measured 0.24 N; a contact left at Omega = 0 would be off by 122 N).
    lagged = np.array([held(k - 1) for k in steps])
    fz_lagged, _ = contact_force_from_the_rotor_speed(rows[touching], lagged[touching])
    assert np.abs(rows[touching, 5] - fz_lagged).max() > 1e3 * 1e-9 * scale


def test_the_auxiliary_bearing_slips_at_the_rotor_speed_in_rotorfmu_simulate(tmp_path):
    import subprocess

    out = tmp_path / "ramp.csv"
    args = [str(ROOT / "target" / "release" / "rotorfmu"), "simulate", str(SSP / "rig_pd.ssp"), "--stop", "0.25", "--out", str(out),
            "--record", ",".join(CONTACT_RECORDED), "--change", f"0:rotor.nde.Fz={PRESS}", "--change", f"0:rotor.Omega={RAMP_FROM!r}"]
    for k, omega in speed_ramp().items():
        args += ["--change", f"{k * 1e-4:.4f}:rotor.Omega={omega!r}"]
    subprocess.run(args, check=True, capture_output=True)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)[1:, 1:]  # row 0 is after initialization
    check_contact_follows_the_speed(rows)


def test_the_auxiliary_bearing_slips_at_the_rotor_speed_in_libcosim():
    changes = {0: [("rotor.nde.Fz", PRESS), ("rotor.Omega", RAMP_FROM)]}
    for k, omega in speed_ramp().items():
        changes.setdefault(k, []).append(("rotor.Omega", omega))
    rows, _ = rig_scenarios.run_in_libcosim(SSP / "rig_pd.ssp", 2500, CONTACT_RECORDED, changes)
    check_contact_follows_the_speed(rows)


# --- A physically wrong wiring is caught ---
#
# `rotorfmu system` refuses unknown ports, unit and causality mismatches, double drives and
# swapped axis letters (rotorfmu/tests/system.rs, on small FMUs it writes itself); here on the
# real rig. Two wrong wirings pass those checks, because every port, unit and axis letter is
# right: a bearing wired to the other bearing's station, and a connection left out (the input
# keeps its start value 0: a warning). rig_scenarios.open_ssp, which every rig scenario opens its
# system with, refuses both (rig_scenarios.rig_wiring_problems).

ROTORFMU = ROOT / "target" / "release" / "rotorfmu"


def export_rig_pd(tmp_path, edit):
    """configs/systems/rig_pd.toml with `edit` applied to its text, exported to tmp_path:
    (completed process, SSP path)."""
    import subprocess

    text = (ROOT / "configs" / "systems" / "rig_pd.toml").read_text()
    text = text.replace('"../../target/fmu/', f'"{ROOT / "target" / "fmu"}/')
    edited = edit(text)
    assert edited != text  # the edit applied
    description, ssp = tmp_path / "rig_pd.toml", tmp_path / "rig_pd.ssp"
    description.write_text(edited)
    return subprocess.run([str(ROTORFMU), "system", str(description), "-o", str(ssp)], capture_output=True, text=True), ssp


def test_swapped_axes_at_a_bearing_are_refused_at_export(tmp_path):
    def swap(text):
        return text.replace('"rotor.amb_nde.rz -> amb_nde.rz"', '"rotor.amb_nde.rz -> amb_nde.ry"').replace(
            '"rotor.amb_nde.ry -> amb_nde.ry"', '"rotor.amb_nde.ry -> amb_nde.rz"')

    done, ssp = export_rig_pd(tmp_path, swap)
    assert done.returncode != 0 and not ssp.exists()
    # Each crossed connection is named, with the reason.
    assert '"rotor.amb_nde.rz" -> "amb_nde.ry"' in done.stderr and '"rotor.amb_nde.ry" -> "amb_nde.rz"' in done.stderr
    assert done.stderr.count("swapped axes?") == 2


def test_a_bearing_wired_to_the_other_station_is_refused_by_open_ssp(tmp_path):
    def cross(text):
        # amb_nde measures the driven-end magnet's journal and amb_de the non-driven one's: every
        # port exists, every axis letter matches.
        return text.replace('"rotor.amb_de.rz -> amb_de.rz"', '"rotor.amb_nde.rz -> amb_de.rz"').replace(
            '"rotor.amb_nde.rz -> amb_nde.rz"', '"rotor.amb_de.rz -> amb_nde.rz"')

    done, ssp = export_rig_pd(tmp_path, cross)
    assert done.returncode == 0, done.stderr  # the export's checks cannot see it
    with pytest.raises(ValueError) as refused:
        rig_scenarios.open_ssp(ssp)
    assert "rotor.amb_de.rz -> amb_de.rz" in str(refused.value) and "rotor.amb_nde.rz -> amb_nde.rz" in str(refused.value)


def test_a_missing_bearing_force_is_warned_at_export_and_refused_by_open_ssp(tmp_path):
    done, ssp = export_rig_pd(tmp_path, lambda text: text.replace('    "amb_de.Fz -> rotor.amb_de.Fz",\n', ""))
    assert done.returncode == 0, done.stderr
    # The warning lists the rotor input left at its start value (so it is not silent) ...
    assert "amb_de.Fz = 0" in done.stderr
    # ... and the rig scenarios refuse to run it.
    with pytest.raises(ValueError, match=r"amb_de\.Fz -> rotor\.amb_de\.Fz"):
        rig_scenarios.open_ssp(ssp)


@pytest.mark.parametrize("name", ["rig_pd", "rig_hinf_hard", "rig_hinf_soft", "rig_lpv"])
def test_each_rig_ssp_has_the_auxiliary_bearing_at_node_15(name):
    """The rotor each rig SSP carries has its auxiliary bearing at the non-driven end, node 15 (the
    shaft's last node), with the clearance of configs/rig-contact.toml, and its contact outputs; the
    standard systems' wiring passes open_ssp's check."""
    import io
    import tomllib
    import zipfile

    with zipfile.ZipFile(SSP / f"{name}.ssp") as archive:
        with zipfile.ZipFile(io.BytesIO(archive.read("resources/rig_contact_rotor.fmu"))) as fmu:
            model = tomllib.loads(fmu.read("resources/description.toml").decode())["model"]
            description = fmu.read("modelDescription.xml").decode()
    with open(ROOT / "configs" / "rig-contact.toml", "rb") as fh:
        expected = tomllib.load(fh)["model"]["contacts"]
    assert model["contacts"] == expected and [c["station"] for c in expected] == ["nde"]
    station = next(s for s in model["stations"] if s["name"] == "nde")
    nodes = 1 + sum(segment.get("elements", 1) for segment in model["shaft"])
    assert station["node"] == nodes == 15
    assert model["contacts"][0]["clearance"] == rig_scenarios.AUX_CLEARANCE == 0.825e-3
    for output in ("nde.Fcz", "nde.Fcy", "nde.Fr", "nde.in_contact"):
        assert f'name="{output}"' in description, output
    opened = rig_scenarios.open_ssp(SSP / f"{name}.ssp")
    assert opened.has_aux_bearing


# --- The gain-scheduled rig (rig_lpv.ssp) and its two speed inputs ---
#
# The LPV controller is scheduled on an input Omega of its own; the rotor FMU outputs its angle
# phi, not its speed, so nothing connects the two, and configs/systems/rig_lpv.toml sets both
# start values (151 rad/s). Whatever changes the speed must set both: rig_scenarios.speed_inputs
# finds them in the archive, OpenedSystem.set_speed (every libcosim scenario) and
# speed_changes / speed_change_args (run_in_libcosim, `rotorfmu simulate --change`) set them.

LPV_SSP = SSP / "rig_lpv.ssp"
LPV_DEFAULT_SPEED = 151.0  # configs/systems/rig_lpv.toml, both start values
OTHER_SPEED = 314.0  # not the SSD's: the LTI design's unstable speed of thesis Fig. 3.25
LPV_RECORDED = ["rotor.Omega", "lpv.Omega", "rotor.amb_nde.rz", "rotor.amb_nde.ry", "rotor.nde.rz", "lpv.amb_de.i_z",
                "lpv.amb_de.i_y", "lpv.amb_nde.i_z", "lpv.amb_nde.i_y"]
LPV_STEPS = 500  # 0.05 s
PULSE_CHANGES = [(0, "rotor.nde.Fz", PULSE), (int(round(PULSE_LENGTH / 1e-4)), "rotor.nde.Fz", 0.0)]


def test_speed_inputs_are_found_in_each_system():
    """The rotor's speed first, then every other unconnected input called Omega."""
    assert rig_scenarios.speed_inputs(LPV_SSP) == ["rotor.Omega", "lpv.Omega"]
    assert rig_scenarios.speed_inputs(SSP / "disk_contact.ssp") == ["rotor.Omega", "contact.Omega"]
    for name in ("rig_pd", "rig_hinf_hard", "rig_hinf_soft"):
        assert rig_scenarios.speed_inputs(SSP / f"{name}.ssp") == ["rotor.Omega"], name
    assert rig_scenarios.open_ssp(LPV_SSP).speed_inputs == ("rotor.Omega", "lpv.Omega")
    # The SSD starts both at the same speed.
    bindings = {p.name: p.value for p in rig_scenarios.ssd_parameter_set(LPV_SSP).parameters}
    assert bindings["rotor.Omega"] == bindings["lpv.Omega"] == LPV_DEFAULT_SPEED


def run_lpv_in_rotorfmu(tmp_path, ssp, speed_args, label):
    import subprocess

    out = tmp_path / f"{label}.csv"
    args = [str(ROTORFMU), "simulate", str(ssp), "--stop", str(LPV_STEPS * 1e-4), "--out", str(out), "--record", ",".join(LPV_RECORDED)]
    args += speed_args
    for k, name, value in PULSE_CHANGES:
        args += ["--change", f"{k * 1e-4!r}:{name}={value!r}"]
    subprocess.run(args, check=True, capture_output=True)
    return np.loadtxt(out, delimiter=",", skiprows=1)[1:, 1:]  # row 0 is after initialization


def test_the_lpv_controller_follows_a_speed_change_with_the_rotor(tmp_path):
    """At 314 rad/s (not the SSD's 151), set through speed_change_args in `rotorfmu simulate` and
    speed_changes in libcosim: both instances hold the speed at every step, the two masters agree
    to rounding, and the run equals one of an SSP whose start values are 314 rad/s on both (so
    the controller really runs at the new speed). Left on the rotor alone, the controller stays
    at 151 rad/s and the loop differs: the hazard the helpers remove."""
    import subprocess

    ours = run_lpv_in_rotorfmu(tmp_path, LPV_SSP, rig_scenarios.speed_change_args(LPV_SSP, 0.0, OTHER_SPEED), "changed")
    np.testing.assert_array_equal(ours[:, :2], OTHER_SPEED)  # rotor.Omega, lpv.Omega after every step

    changes = {0: rig_scenarios.speed_changes(LPV_SSP, OTHER_SPEED)}
    for k, name, value in PULSE_CHANGES:
        changes.setdefault(k, []).append((name, value))
    theirs, _ = rig_scenarios.run_in_libcosim(LPV_SSP, LPV_STEPS, LPV_RECORDED, changes)
    np.testing.assert_array_equal(theirs[:, :2], OTHER_SPEED)
    for column, name in enumerate(LPV_RECORDED[2:], start=2):
        scale = np.abs(theirs[:, column]).max()
        assert scale > 0, name
        # The same Jacobi scheme in both masters (tests/test_simulate.py): 1e-12, rounding.
        assert np.abs(ours[:, column] - theirs[:, column]).max() <= 1e-12 * scale, name

    # The same system exported with both start values at 314 rad/s: identical (measured:
    # difference 0; only the row after initialization, which is dropped, shows 151 or 314).
    text = (ROOT / "configs" / "systems" / "rig_lpv.toml").read_text().replace('"../../target/fmu/', f'"{ROOT / "target" / "fmu"}/')
    edited = text.replace(f"Omega = {LPV_DEFAULT_SPEED!r}", f"Omega = {OTHER_SPEED!r}")
    assert edited.count(f"Omega = {OTHER_SPEED!r}") == 2
    (tmp_path / "rig_lpv.toml").write_text(edited)
    subprocess.run([str(ROTORFMU), "system", str(tmp_path / "rig_lpv.toml"), "-o", str(tmp_path / "rig_lpv.ssp")], check=True,
                   capture_output=True)
    started = run_lpv_in_rotorfmu(tmp_path, tmp_path / "rig_lpv.ssp", [], "started")
    np.testing.assert_array_equal(started, ours)

    # The rotor alone changed: the controller schedules on 151 rad/s, the loop differs by percent
    # (measured 5 % of amb_nde.rz's peak, 7 % of the amb_de.i_z's), far above rounding.
    rotor_only = run_lpv_in_rotorfmu(tmp_path, LPV_SSP, ["--change", f"0:rotor.Omega={OTHER_SPEED!r}"], "rotor_only")
    np.testing.assert_array_equal(rotor_only[:, 1], LPV_DEFAULT_SPEED)
    rz = LPV_RECORDED.index("rotor.amb_nde.rz")
    assert np.abs(rotor_only[:, rz] - ours[:, rz]).max() > 1e-2 * np.abs(ours[:, rz]).max()


def test_the_scenarios_set_the_lpv_controllers_speed():
    """OpenedSystem.set_speed, which every libcosim scenario (mass loss, impulse, run-up, LTI
    against LPV) uses for the speed, sets the controller's Omega with the rotor's."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    opened = rig_scenarios.open_ssp(LPV_SSP)
    observer = CosimObserver.create_last_value()
    opened.execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    opened.execution.add_manipulator(manipulator=manipulator)
    opened.set_speed(manipulator, OTHER_SPEED)
    assert opened.execution.step(step_count=3)
    for instance in ("rotor", "lpv"):
        seen = observer.last_real_values(slave_index=opened.index[instance], variable_references=[opened.refs[instance]["Omega"]])
        assert seen == [OTHER_SPEED], instance


def test_fmpy_runs_the_lpv_ssp_as_rotorfmu_simulate(tmp_path):
    """fmpy's simulate_ssp with the SSD's start values (both speeds 151 rad/s) and a held 50 N at
    nde (the start value of the free input, fmpy's only way in: docs/SYSTEMS.md), against
    `rotorfmu simulate` with the same held force: the same fixed-step Jacobi loop, so rounding
    (the bound of the fmpy comparison above, 1e-9 of each signal's peak)."""
    import subprocess

    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter

    parameters = rig_scenarios.ssd_parameter_set(LPV_SSP)
    assert {(p.name, p.value) for p in parameters.parameters} >= {("rotor.Omega", LPV_DEFAULT_SPEED), ("lpv.Omega", LPV_DEFAULT_SPEED)}
    parameters.parameters.append(Parameter(name="rotor.nde.Fz", type="Real", value=HELD_FORCE))
    result = simulate_ssp(str(LPV_SSP), stop_time=DURATION, step_size=1e-4, parameter_set=parameters)
    assert len(result) == STEPS

    out = tmp_path / "held.csv"
    compared = ["rotor.amb_de.rz", "rotor.amb_nde.rz", "rotor.s11.rz"] + [f"lpv.{c}" for c in CURRENTS]
    subprocess.run([str(ROTORFMU), "simulate", str(LPV_SSP), "--stop", str(DURATION), "--out", str(out), "--set",
                    f"rotor.nde.Fz={HELD_FORCE!r}", "--record", ",".join(compared + ["rotor.nde.rz", "rotor.nde.ry"])],
                   check=True, capture_output=True)
    ours = np.loadtxt(out, delimiter=",", skiprows=1)[1:, 1:]
    assert ours.shape == (STEPS, len(compared) + 2)
    # Contact-free (below 0.95 of the clearance): the comparison is of the linear loop.
    assert np.hypot(ours[:, -2], ours[:, -1]).max() < 0.95 * CLEARANCE
    assert np.abs(ours[:, 1]).max() > 1e-5  # the force moved the rotor
    for column, name in enumerate(compared):
        scale = np.abs(ours[:, column]).max()
        difference = np.abs(result[name] - ours[:, column]).max()
        assert difference <= RELATIVE_BOUND * max(scale, 1e-12), (name, difference, scale)
