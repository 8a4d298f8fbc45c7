"""Every shipped SSP runs the same in Ecos, fmpy, libcosim and `rotorfmu simulate`, with the SSD's
start values applied.

The three masters read an SSD's start values differently (docs/SYSTEMS.md, "Start values in
other masters"): libcosim applies each component's first parameter set by itself; Ecos applies
only the set its caller names, collected by name over all components; fmpy's simulate_ssp applies
none, only the `parameter_set` its caller passes. `rotorfmu system` names every component's set
`initialValues`, so each master needs at most one documented argument, the same for every SSP:
Ecos `init(parameter_set="initialValues")`, fmpy the set read from the SSD.

All of them step the same FMU binaries with the same fixed-step Jacobi exchange. Ecos and fmpy give
identical numbers; libcosim differs by at most 5e-13 of a signal's range (measured: rig_recovery,
where the auxiliary-bearing contact amplifies it; 2e-15 without contact), because it
passes each step size as the difference of two time points, (t + h) - t, which is h only to
rounding (libcosim's cosim/time.hpp, to_double_duration). The bound, 1e-9 of each signal's range
over the run, is far below any effect of a start value not applied (i_g left at the FMU's 0.65 A
moves the rig by 0.17 mm in 0.1 s; a controller scheduled at 0 instead of 151 rad/s changes every
current) and far above that rounding. Each run is
excited so that the comparison is not of zeros: the rig systems by a held 50 N at the non-driven
end (the free input `rotor.nde.Fz`, as tests/test_ssp.py), the disk systems by their unbalance.
"""

import subprocess
import zipfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SSP = ROOT / "target" / "ssp"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"
SYSTEMS = sorted(p.stem for p in (ROOT / "configs" / "systems").glob("*.toml"))
START_VALUES_SET = "initialValues"  # rotorfmu/src/system.rs
STEPS = 1000
HELD_FORCE = ("rotor", "nde.Fz", 50.0)
RELATIVE_BOUND = 1e-9
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}


def read_system(ssp_path):
    """(step size, outputs as (component, variable), their units, start values as {(component, variable): value},
    the names of the parameter sets, FMU default start values by (component, variable)) from the
    archive's SSD and its FMUs' model descriptions, read here with the standard library."""
    with zipfile.ZipFile(ssp_path) as archive:
        ssd = ElementTree.fromstring(archive.read("SystemStructure.ssd"))
        step = float(ssd.find(".//osp:FixedStepAlgorithm", NS).get("baseStepSize"))
        outputs, units, starts, set_names, defaults = [], {}, {}, set(), {}
        for component in ssd.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
            name = component.get("name")
            for connector in component.iterfind("ssd:Connectors/ssd:Connector", NS):
                if connector.get("kind") == "output":
                    outputs.append((name, connector.get("name")))
                    units[(name, connector.get("name"))] = connector.find("ssc:Real", NS).get("unit")
            for parameter_set in component.iterfind(".//ssv:ParameterSet", NS):
                set_names.add(parameter_set.get("name"))
                for parameter in parameter_set.iterfind("ssv:Parameters/ssv:Parameter", NS):
                    real = parameter.find("ssv:Real", NS)
                    assert real is not None, f"{ssp_path.name}: {name}.{parameter.get('name')} is not Real"
                    starts[(name, parameter.get("name"))] = float(real.get("value"))
            with zipfile.ZipFile(archive.open(component.get("source"))) as fmu:
                description = ElementTree.fromstring(fmu.read("modelDescription.xml"))
            for variable in description.iterfind("ModelVariables/ScalarVariable"):
                real = variable.find("Real")
                if real is not None and real.get("start") is not None:
                    defaults[(name, variable.get("name"))] = float(real.get("start"))
    return step, outputs, units, starts, set_names, defaults


def excitation(starts, defaults):
    """The held force for a rig system whose rotor has the free input nde.Fz; none otherwise."""
    component, variable, value = HELD_FORCE
    if (component, variable) in defaults and (component, variable) not in starts:
        return {(component, variable): value}
    return {}


def run_ecos(ssp_path, step, outputs, values, read_back):
    from ecospy import EcosSimulation

    simulation = EcosSimulation(ssp_path=str(ssp_path), step_size=step)
    try:
        for (component, variable), value in values.items():
            simulation.set_real(f"{component}::{variable}", value)
        assert simulation.init(parameter_set=START_VALUES_SET)
        rows = []
        for _ in range(STEPS):
            simulation.step()
            rows.append([simulation.get_real(f"{c}::{v}") for c, v in outputs])
        applied = {key: simulation.get_real(f"{key[0]}::{key[1]}") for key in read_back}
        assert simulation.get_time() == pytest.approx(STEPS * step, rel=1e-12)
    finally:
        simulation.terminate()
    return np.array(rows), applied


def run_libcosim(ssp_path, outputs, values, read_back):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp_path))  # step size from the OSP annotation
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for n, i in index.items()}
    for (component, variable), value in values.items():
        execution.real_initial_value(index[component], refs[component][variable], value)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)

    def read(component, variable):
        return observer.last_real_values(slave_index=index[component], variable_references=[refs[component][variable]])[0]

    rows = []
    for k in range(STEPS):
        assert execution.step(step_count=1), f"libcosim step {k} failed"
        rows.append([read(c, v) for c, v in outputs])
    applied = {key: read(*key) for key in read_back}
    return np.array(rows), applied


def run_fmpy(ssp_path, step, starts, values):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter

    from rotorfmu_scenarios.rig_scenarios import ssd_parameter_set

    # fmpy's own reading of the SSD's bindings (it validates the SSD against the SSP 1.0 schema).
    parameter_set = ssd_parameter_set(ssp_path)
    assert {tuple(p.name.split(".", 1)): p.value for p in parameter_set.parameters} == starts
    parameter_set.parameters += [Parameter(name=f"{c}.{v}", type="Real", value=value) for (c, v), value in values.items()]
    # Half a step short of the end, so that accumulated time cannot add a step.
    result = simulate_ssp(str(ssp_path), stop_time=(STEPS - 0.5) * step, step_size=step, parameter_set=parameter_set)
    assert len(result) == STEPS
    return result


def run_rotorfmu(ssp_path, step, outputs, values, tmp_path):
    """The project's own master, for its agreement with the three (it uses libcosim's time
    arithmetic, so it is compared with libcosim)."""
    out = tmp_path / "rotorfmu.csv"
    settings = [a for (c, v), value in values.items() for a in ("--set", f"{c}.{v}={value!r}")]
    subprocess.run([str(ROTORFMU), "simulate", str(ssp_path), "--stop", repr(STEPS * step), "--out", str(out), *settings],
                   check=True, capture_output=True, timeout=300)
    with open(out) as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape[0] == STEPS + 1  # row 0 after initialization, row k after step k
    return table[1:, [header.index(f"{c}.{v}") for c, v in outputs]]


@pytest.mark.parametrize("system", SYSTEMS)
def test_every_master_runs_the_ssp_alike_with_its_start_values(system, tmp_path):
    ssp_path = SSP / f"{system}.ssp"
    assert ssp_path.is_file(), f"{ssp_path}: run scripts/build-fmus"
    step, outputs, units, starts, set_names, defaults = read_system(ssp_path)
    # One set name over all components: one argument applies them all in Ecos.
    assert set_names == {START_VALUES_SET}
    # Start values that differ from the FMUs' defaults: if a master did not apply them, it would
    # run another system. Every shipped system has such a value (i_g = 0 against 0.65 A, the
    # speeds 151 or 180 rad/s against 0, the unbalance of the disk systems).
    changed = {key: value for key, value in starts.items() if defaults.get(key) != value}
    assert changed, f"{system}: no start value differs from the FMU default"
    values = excitation(starts, defaults)

    ecos, ecos_applied = run_ecos(ssp_path, step, outputs, values, changed)
    cosim, cosim_applied = run_libcosim(ssp_path, outputs, values, changed)
    fmpy_result = run_fmpy(ssp_path, step, starts, values)
    ours = run_rotorfmu(ssp_path, step, outputs, values, tmp_path)
    # Parameters and unconnected inputs keep the value they were given: read them back.
    assert ecos_applied == changed, f"Ecos did not apply {system}'s start values"
    assert cosim_applied == changed, f"libcosim did not apply {system}'s start values"

    # A signal's range, or that of the largest output of the same component and unit when that is
    # larger: an output that stays at rounding level (ry of a rotor pushed in z, 1e-19 m beside
    # 1e-4 m) has no range of its own to compare to.
    ranges = np.ptp(cosim, axis=0)
    kin_range = {}
    for column, key in enumerate(outputs):
        kin = (key[0], units[key])
        kin_range[kin] = max(kin_range.get(kin, 0.0), ranges[column])
    moved = 0
    for column, (component, variable) in enumerate(outputs):
        scale = max(ranges[column], kin_range[(component, units[(component, variable)])])
        fmpy_column = fmpy_result[f"{component}.{variable}"]
        for other, name in ((ecos[:, column], "Ecos"), (fmpy_column, "fmpy"), (ours[:, column], "rotorfmu simulate")):
            difference = np.abs(other - cosim[:, column]).max()
            assert difference <= RELATIVE_BOUND * scale, (system, name, f"{component}.{variable}", difference, scale)
        moved += ranges[column] > 1e-6 * scale
    # The comparison is not of constants: most outputs moved.
    assert moved >= len(outputs) / 2, (system, moved, len(outputs))


def test_ecos_applies_no_start_values_unless_the_set_is_named():
    """Why the set name is documented: without it Ecos runs the FMUs' defaults (rig_lpv: both
    speeds at 0 instead of 151 rad/s, i_g at 0.65 A instead of 0)."""
    from ecospy import EcosSimulation

    simulation = EcosSimulation(ssp_path=str(SSP / "rig_lpv.ssp"), step_size=1e-4)
    try:
        assert simulation.init()
        assert simulation.get_real("rotor::Omega") == 0.0
        assert simulation.get_real("amb_de::i_g") == 0.65
    finally:
        simulation.terminate()
