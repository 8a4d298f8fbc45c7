"""The rig's SSP archives (target/ssp/*.ssp, `rotorfmu system configs/systems/*.toml`, written by
scripts/build-fmus) in both masters, against scripts/simulate_rig.py's hand-wired libcosim run of
the same four FMUs.

Both masters step the same FMUs with the same 0.1 ms communication step and pass outputs to inputs
between steps (libcosim's fixed-step algorithm, fmpy's simulate_ssp loop), so a correct SSP gives
the hand-wired answer to rounding; observed: identical in libcosim, 4e-19 m in fmpy (of a 0.47 mm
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

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SSP = ROOT / "target" / "ssp"
sys.path.insert(0, str(ROOT / "scripts"))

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
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(SSP / f"{name}.ssp"))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for n, i in index.items()}
    return execution, index, refs


def test_libcosim_runs_the_rig_pd_ssp_as_the_hand_wired_loop():
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    import simulate_rig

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

    import simulate_rig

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


@pytest.mark.parametrize("name", ["rig_hinf_hard", "rig_hinf_soft"])
def test_libcosim_loads_the_hinf_ssps_with_every_connection(name):
    """The H-infinity systems load and close the loop: a 1 N pulse at nde reaches the currents of
    both bearings through the controller."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    execution, index, refs = open_in_libcosim(name)
    assert sorted(index) == ["amb_de", "amb_nde", "hinf", "rotor"]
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


@pytest.mark.parametrize("name, controller", [("rig_pd", "rig_pd"), ("rig_hinf_hard", "rig_hinf_hard"), ("rig_hinf_soft", "rig_hinf_soft")])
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
