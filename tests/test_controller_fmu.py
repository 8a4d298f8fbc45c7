"""The controller FMU (target/fmu/rig_pd.fmu, configs/rig-pd-controller.toml) in fmpy and
libcosim, against the PD difference equation written out in numpy (independent of the Rust code):
per bearing axis, the realisable derivative's filter tau x' = r - x by backward Euler,
x_k = (tau x_{k-1} + Ts r_k) / (tau + Ts), and the current i_k = -k_p r_k - k_d (r_k - x_k) / tau,
with the sensor signals rotated by -45 deg into the bearing axes (docs/CONTROLLER.md). The
agreement is to rounding (1e-10 relative asserted)."""

import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "rig_pd.fmu"
TS = 1.0 / 8192.0
K_P, K_D, TAU, ANGLE = 6012.807, 6.215033, 8.0e-5, -math.pi / 4


def reference(u):
    """u: samples x 4 (s5.rz, s5.ry, s11.rz, s11.ry) held from each sample; currents per sample."""
    c, s = math.cos(ANGLE), math.sin(ANGLE)
    x = np.zeros(4)
    out = []
    for row in u:
        r = np.array([c * row[0] + s * row[1], -s * row[0] + c * row[1], c * row[2] + s * row[3], -s * row[2] + c * row[3]])
        x = (TAU * x + TS * r) / (TAU + TS)
        out.append(-K_P * r - K_D * (r - x) / TAU)
    return np.array(out)


def signals(n):
    k = np.arange(n)
    return np.column_stack([1e-5 * np.sin(0.37 * k), 1e-5 * np.sin(0.11 * k), 1e-5 * np.sin(0.23 * k), -1e-5 * np.sin(0.05 * k)])


def test_rig_pd_fmu_passes_fmpy_validation():
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(FMU)) == []


def test_fmpy_run_is_the_pd_difference_equation():
    from fmpy import simulate_fmu

    n = 400
    u = signals(n)
    names = ["s5.rz", "s5.ry", "s11.rz", "s11.ry"]
    # A table whose values change at each sample; fmpy sets the value at each communication point.
    times = np.arange(n) * TS
    rows = [(t, *row) for t, row in zip(times, u)]
    signal = np.array(rows, dtype=[("time", float)] + [(m, float) for m in names])
    res = simulate_fmu(str(FMU), start_time=0.0, stop_time=(n - 1) * TS, output_interval=TS, input=signal,
                       output=["amb_de.i_z", "amb_de.i_y", "amb_nde.i_z", "amb_nde.i_y"])
    got = np.column_stack([res[m] for m in ["amb_de.i_z", "amb_de.i_y", "amb_nde.i_z", "amb_nde.i_y"]])
    # Output at t_k is the sample taken at t_k with the input held over (t_{k-1}, t_k]: the value
    # set at t_{k-1}. Sample 0 is taken at initialisation with the value at t = 0.
    expected = reference(np.vstack([u[:1], u[:-1]]))
    scale = np.abs(expected).max()
    assert scale > 0.05
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * scale)


def test_libcosim_run_is_the_pd_difference_equation():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    # libcosim counts integer nanoseconds; 1/8192 s is not one, so run the controller at a
    # 100 us communication step: it still samples at its own 8192 Hz instants.
    h_ns, n = 100_000, 300
    execution = CosimExecution.from_step_size(step_size=h_ns)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(FMU), instance_name="pd"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    names = ["s5.rz", "s5.ry", "s11.rz", "s11.ry"]
    u = signals(n)
    got = []
    for k in range(n):
        manipulator.slave_real_values(slave_index=index, variable_references=[refs[m] for m in names],
                                      values=[float(v) for v in u[k]])
        assert execution.step(step_count=1)
        got.append(observer.last_real_values(slave_index=index,
                                             variable_references=[refs[m] for m in ["amb_de.i_z", "amb_de.i_y", "amb_nde.i_z", "amb_nde.i_y"]]))
    got = np.array(got)
    # Samples j Ts in (k h, (k+1) h] read the input set at k h; output = last sample <= (k+1) h.
    samples = int(math.floor(n * h_ns * 1e-9 / TS + 1e-9)) + 1
    held = np.array([u[min(int(math.ceil(j * TS / (h_ns * 1e-9) - 1e-9)) - 1, n - 1)] if j > 0 else np.zeros(4)
                     for j in range(samples)])
    ref = reference(held)
    last_sample = [int(math.floor((k + 1) * h_ns * 1e-9 / TS + 1e-9)) for k in range(n)]
    expected = ref[last_sample]
    scale = np.abs(expected).max()
    assert scale > 0.05
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * scale)
