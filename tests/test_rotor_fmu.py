"""The rotor FMU (disk system of thesis 4.3) in fmpy, against closed forms.

The disk system is a Jeffcott rotor: 50 kg on k = 1 MN/m, d = 1400 Ns/m. Its steady unbalance
orbit is r = m eps Omega^2 e^{j beta} / (k - m Omega^2 + j Omega d), rotating with the rotor
angle phi (forward, from z towards y). The FMU integrates the rotating unbalance exactly, so the
steady orbit must match to rounding (1e-9 relative) even at a coarse 1 ms step.
"""

import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "disk_rotor.fmu"
M, K, D = 50.0, 1e6, 1400.0


def closed_form(omega, eps, beta):
    return M * eps * omega**2 * np.exp(1j * beta) / (K - M * omega**2 + 1j * omega * D)


def test_disk_rotor_fmu_passes_fmpy_validation():
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(FMU)) == []


def test_unbalance_orbit_and_mass_loss_match_the_closed_form():
    from fmpy import simulate_fmu

    omega, eps, beta = 180.0, 1e-4, 0.4
    # Mass loss at t = 2 s: eps steps to 2.5e-4 (a step of an input, held by fmpy's table).
    signal = np.array([(0.0, eps), (2.0, eps), (2.0, 2.5e-4), (5.0, 2.5e-4)],
                      dtype=[("time", float), ("disk.eps", float)])
    res = simulate_fmu(str(FMU), start_time=0.0, stop_time=5.0, output_interval=1e-3, input=signal,
                       start_values={"Omega": omega, "disk.eps_phase": beta},
                       output=["disk.rz", "disk.ry", "phi"])
    assert abs(res["phi"][-1] - omega * 5.0) < 1e-9 * omega * 5.0
    for t_check, e in [(1.9, eps), (4.9, 2.5e-4)]:
        i = int(round(t_check / 1e-3))
        r = closed_form(omega, e, beta) * np.exp(1j * res["phi"][i])
        got = res["disk.rz"][i] + 1j * res["disk.ry"][i]
        assert abs(got - r) < 1e-9 * abs(r), (t_check, got, r)


def test_run_up_passes_the_critical_speed_and_converges_with_the_step():
    """Speed ramp 0 -> 300 rad/s in 3 s with 1e-4 m unbalance. The FMU holds Omega over each
    step (zero-order hold), so the response converges as h -> 0 (first order); the peak lies
    just above the critical speed sqrt(k/m) = 141 rad/s (a run-up passes resonance late)."""
    from fmpy import simulate_fmu

    def run(h):
        ramp = np.array([(0.0, 0.0), (3.0, 300.0)], dtype=[("time", float), ("Omega", float)])
        return simulate_fmu(str(FMU), start_time=0.0, stop_time=3.0, output_interval=h, input=ramp,
                            start_values={"disk.eps": 1e-4}, output=["disk.rz", "disk.ry", "Omega"])

    coarse, medium, fine = run(2e-3), run(1e-3), run(5e-4)
    final = [r["disk.rz"][-1] for r in (coarse, medium, fine)]
    e1, e2 = abs(final[0] - final[1]), abs(final[1] - final[2])
    assert e2 < 0.7 * e1, (final, e1, e2)
    amplitude = np.hypot(fine["disk.rz"], fine["disk.ry"])
    peak_speed = fine["Omega"][np.argmax(amplitude)]
    assert 141.4 < peak_speed < 170.0, peak_speed
    assert np.all(np.isfinite(amplitude))


def test_bad_input_is_refused_and_the_instance_goes_on():
    """The foundation's refusals hold for the rotor FMU too: non-finite inputs, bad step sizes,
    setting an output, a tampered description in resources/ (GUID mismatch)."""
    import shutil

    import pytest
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    where = extract(str(FMU))
    try:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier="rotor", instanceName="r")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setReal([vr["Omega"]], [100.0])
        fmu.doStep(0.0, 1e-3)
        for bad in (float("nan"), float("inf")):
            with pytest.raises(Exception):
                fmu.setReal([vr["disk.Fz"]], [bad])
        with pytest.raises(Exception):
            fmu.setReal([vr["disk.rz"]], [1.0])
        with pytest.raises(Exception):
            fmu.doStep(1e-3, -1e-3)
        with pytest.raises(Exception):
            fmu.doStep(5e-3, 1e-3)  # not the FMU's time
        fmu.setReal([vr["disk.Fz"]], [100.0])
        fmu.doStep(1e-3, 1e-3)  # still steps after the refusals
        assert fmu.getReal([vr["phi"]])[0] == pytest.approx(0.2, rel=1e-12)
        fmu.terminate()
        fmu.freeInstance()

        description = Path(where) / "resources" / "description.toml"
        description.write_text(description.read_text().replace("mass = 50.0", "mass = 51.0"))
        tampered = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier="rotor", instanceName="t")
        with pytest.raises(Exception):
            tampered.instantiate()
    finally:
        shutil.rmtree(where, ignore_errors=True)


def test_fmu_state_round_trip_reproduces_a_run_up_bit_for_bit():
    """Get/set and serialize/deserialize the rotor FMU's state in the middle of a speed ramp
    (the state includes the previous speed used for Omega'): the continuation is identical."""
    import shutil

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    where = extract(str(FMU))
    try:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier="rotor", instanceName="r")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["disk.eps"]], [1e-4])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        h = 1e-3

        def run(start, steps):
            out = []
            for k in range(start, start + steps):
                fmu.setReal([vr["Omega"]], [0.2 * k])
                fmu.doStep(k * h, h)
                out.append(tuple(fmu.getReal([vr["disk.rz"], vr["disk.ry"], vr["phi"]])))
            return out

        run(0, 300)
        state = fmu.getFMUstate()
        blob = fmu.serializeFMUstate(state)
        reference = run(300, 200)
        fmu.setFMUstate(state)
        assert run(300, 200) == reference
        restored = fmu.deSerializeFMUstate(blob)
        fmu.setFMUstate(restored)
        assert run(300, 200) == reference
        fmu.freeFMUstate(state)
        fmu.freeFMUstate(restored)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(where, ignore_errors=True)


RIG = ROOT / "target" / "fmu" / "rig_rotor.fmu"


def test_rig_rotor_fmu_passes_fmpy_validation():
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(RIG)) == []


def test_rig_rotor_runs_in_libcosim_as_in_fmpy():
    """The free rig rotor (configs/rig.toml, 20 modes) spinning at 151 rad/s with an unbalance on
    the non-driven-end disk and a force at the NDE magnet, in libcosim and in fmpy: the same FMU
    and inputs must give the same trajectory. libcosim's step sizes come from a nanosecond clock
    and differ from fmpy's in the last bits; the FMU reuses its step matrices for step sizes
    within 1e-7 relative, so both runs use the matrices of their first step, which agree to
    rounding (1e-9 asserted)."""
    from fmpy import simulate_fmu
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    h_ns, n = 100_000, 1000
    start = {"Omega": 151.0, "disk4.eps": 5e-5, "disk4.eps_phase": 0.3, "amb_nde.Fz": 50.0}
    outputs = ["nde.rz", "nde.ry", "amb_de.vz", "s11.ry", "phi"]
    fmpy_run = simulate_fmu(str(RIG), start_time=0.0, stop_time=n * h_ns * 1e-9, output_interval=h_ns * 1e-9,
                            start_values=start, output=outputs)

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=h_ns)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(RIG), instance_name="rotor"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    for name, value in start.items():
        assert execution.real_initial_value(slave_index=index, variable_reference=refs[name], value=value)
    got = []
    for _ in range(n):
        assert execution.step(step_count=1)
        got.append(observer.last_real_values(slave_index=index, variable_references=[refs[o] for o in outputs]))
    got = np.array(got)
    assert execution.status().current_time == n * h_ns
    expected = np.column_stack([fmpy_run[o] for o in outputs])[1:]
    assert np.all(np.isfinite(got)) and np.abs(got[:, 0]).max() > 1e-7, "the rotor moved"
    scale = np.abs(expected).max(axis=0)
    for j, o in enumerate(outputs):
        assert np.abs(got[:, j] - expected[:, j]).max() <= 1e-9 * scale[j], o
