"""The whole system as one FMU (`rotorfmu system X.toml --fmu`, crate fmu-system): target/fmu/
rig_pd_system.fmu and rig_lpv_system.fmu, written by scripts/build-fmus.

The system FMU steps its parts in process with the fixed-step Jacobi scheme of `rotorfmu
simulate` and counts time in whole nanoseconds as it does, so a master that steps it at the
system's 0.1 ms gets `rotorfmu simulate`'s numbers for the same SSP bit for bit: the same
arithmetic in the same order. That is what is asserted, in fmpy, libcosim and Ecos (each master
only hands over its communication points, from which the FMU takes whole nanoseconds), and also
for a master step of 1 ms (ten system steps inside one fmi2DoStep). The runs are excited by a held
50 N at the non-driven end (the free input `rotor.nde.Fz`), as tests/test_ssp.py.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu"
SSP = ROOT / "target" / "ssp"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"
STEP = 1e-4
STEPS = 1000
HELD = {"rotor.nde.Fz": 50.0}
SYSTEMS = ["rig_pd", "rig_lpv"]


def run_rotorfmu(name, tmp_path):
    """(column names, rows after steps 1..STEPS) of `rotorfmu simulate` on the SSP."""
    out = tmp_path / f"{name}.csv"
    sets = [a for k, v in HELD.items() for a in ("--set", f"{k}={v!r}")]
    subprocess.run([str(ROTORFMU), "simulate", str(SSP / f"{name}.ssp"), "--stop", repr(STEPS * STEP), "--out", str(out), *sets],
                   check=True, capture_output=True, timeout=300)
    header = out.read_text().splitlines()[0].split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    return header[1:], table[1:, 1:]


def assert_same(rows, reference, names, label):
    rows = np.asarray(rows)
    assert rows.shape == reference.shape, (label, rows.shape, reference.shape)
    for column, name in enumerate(names):
        difference = np.abs(rows[:, column] - reference[:, column]).max()
        assert difference == 0.0, (label, name, difference)
    # Not a comparison of zeros: the held force moved the rotor.
    assert np.abs(reference[:, names.index("rotor.amb_nde.rz")]).max() > 1e-5


@pytest.mark.parametrize("name", SYSTEMS)
def test_fmpy_validates_and_runs_the_system_fmu_as_rotorfmu_simulate(name, tmp_path):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    fmu = FMU / f"{name}_system.fmu"
    assert validate_fmu(str(fmu)) == []
    names, reference = run_rotorfmu(name, tmp_path)
    result = simulate_fmu(str(fmu), stop_time=STEPS * STEP, step_size=STEP, output_interval=STEP, start_values=HELD, output=names)
    assert_same(np.column_stack([result[n][1:] for n in names]), reference, names, "fmpy, 0.1 ms")
    # One fmi2DoStep of 1 ms: ten system steps inside; fmpy records every 1 ms.
    result = simulate_fmu(str(fmu), stop_time=STEPS * STEP, step_size=10 * STEP, output_interval=10 * STEP, start_values=HELD, output=names)
    assert_same(np.column_stack([result[n][1:] for n in names]), reference[9::10], names, "fmpy, 1 ms")


@pytest.mark.parametrize("name", SYSTEMS)
def test_libcosim_and_ecos_run_the_system_fmu_as_rotorfmu_simulate(name, tmp_path):
    from ecospy import EcosSimulation, EcosSimulationStructure
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    fmu = FMU / f"{name}_system.fmu"
    names, reference = run_rotorfmu(name, tmp_path)

    execution = CosimExecution.from_step_size(step_size=int(STEP * 1e9))
    slave = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu), instance_name="system"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(slave)}
    for variable, value in HELD.items():
        execution.real_initial_value(slave, refs[variable], value)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    rows = []
    for _ in range(STEPS):
        assert execution.step(step_count=1)
        rows.append(observer.last_real_values(slave_index=slave, variable_references=[refs[n] for n in names]))
    assert_same(rows, reference, names, "libcosim")

    with EcosSimulationStructure() as structure:
        structure.add_model("system", str(fmu))
        simulation = EcosSimulation(structure=structure, step_size=STEP)
    try:
        for variable, value in HELD.items():
            simulation.set_real(f"system::{variable}", value)
        assert simulation.init()
        rows = []
        for _ in range(STEPS):
            simulation.step()
            rows.append([simulation.get_real(f"system::{n}") for n in names])
    finally:
        simulation.terminate()
    assert_same(rows, reference, names, "Ecos")


def test_the_system_state_is_saved_restored_and_serialized():
    """FMI state of the whole system: after getFMUstate at 30 ms, the next 30 ms replay exactly
    from setFMUstate and from a deserialized copy, though the rotor moved meanwhile."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU / "rig_lpv_system.fmu"
    description = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    recorded = [vr[n] for n in ("rotor.amb_de.rz", "rotor.nde.rz", "lpv.amb_nde.i_z")]
    slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(str(fmu)), modelIdentifier="system", instanceName="system")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([vr["rotor.nde.Fz"]], [50.0])
    slave.exitInitializationMode()
    time = 0.0

    def run(steps):
        nonlocal time
        rows = []
        for _ in range(steps):
            slave.doStep(currentCommunicationPoint=time, communicationStepSize=STEP)
            time = round(time + STEP, 12)
            rows.append(slave.getReal(recorded))
        return np.array(rows)

    run(300)
    state = slave.getFMUstate()
    serialized = slave.serializeFMUstate(state)
    start = time
    first = run(300)
    assert np.ptp(first, axis=0).min() > 0  # every recorded signal moved over the replayed span
    slave.setFMUstate(state)
    time = start
    assert np.array_equal(run(300), first)
    copy = slave.deSerializeFMUstate(serialized)
    slave.setFMUstate(copy)
    time = start
    assert np.array_equal(run(300), first)
    slave.freeFMUstate(state)
    slave.freeFMUstate(copy)
    slave.terminate()
    slave.freeInstance()


def test_a_step_that_is_not_whole_system_steps_is_an_error(capsys):
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU / "rig_pd_system.fmu"
    description = read_model_description(str(fmu))
    slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(str(fmu)), modelIdentifier="system", instanceName="system")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    with pytest.raises(FMICallException):
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.5 * STEP)
    # fmpy's default logger prints the FMU's message.
    assert "communicationStepSize = 0.00015000000000000001 s is not a whole number of the system's step 0.0001 s" in capsys.readouterr().out
    slave.freeInstance()
