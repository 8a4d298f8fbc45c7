"""The thesis rig in closed loop through four FMUs in libcosim (scripts/simulate_rig.py: rotor,
two nonlinear bearings, the PD controller), against the PD-equivalent bearing model of the same
rotor (configs/rig-pd.toml: the bearings as k_MB = 1 MN/m, d_MB = 3500 Ns/m on the sensor
displacement plus the magnets' negative stiffness; with i_g = 0 the magnets' k_s is 2.3465e6
N/m instead of 2.386e6), exported as a rotor FMU and run in fmpy with the same force pulse.

The equivalence holds at low frequency only: rotorsim/tests/closed_loop.rs shows that the chain
converges to the equivalent model as the bearings' bandwidth grows, and that with the rig's
(3000 rad/s low-pass, 80 us derivative filter, 8192 Hz) the two part by a fifth of the peak after
20 ms. During the 15 ms pulse the response is inertia-dominated and the two agree to 3 % of the
peak (observed 2 %); afterwards the loop must stay bounded and die out.
"""

import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def test_rig_pd_closed_loop_in_libcosim_matches_the_pd_equivalent_rotor(tmp_path):
    from fmpy import simulate_fmu

    from rotorfmu_scenarios import simulate_rig

    pulse, length, duration = 20.0, 0.015, 0.4
    times, rows, _ = simulate_rig.simulate(duration, pulse=pulse, pulse_length=length)
    rows = np.array(rows)
    nde = rows[:, 0]
    assert np.all(np.isfinite(rows))
    peak = np.abs(nde).max()
    assert peak > 1e-5

    equivalent = tmp_path / "rig_pd_equivalent.fmu"
    equivalent_text = (ROOT / "configs" / "rig-pd.toml").read_text().replace("k_s = 2.3860e+06 ", "k_s = 2.346461e6 ")
    assert equivalent_text.count("k_s = 2.346461e6") == 2
    (tmp_path / "rig-pd-ig0.toml").write_text(equivalent_text)
    subprocess.run([str(ROOT / "target" / "release" / "rotorfmu"), "export", str(tmp_path / "rig-pd-ig0.toml"),
                    "-o", str(equivalent), "--binary",
                    str(ROOT / "target" / "x86_64-unknown-linux-gnu" / "release" / "libfmu_rotor.so")],
                   check=True, capture_output=True)
    force = np.array([(0.0, pulse), (length, pulse), (length, 0.0), (duration, 0.0)],
                     dtype=[("time", float), ("nde.Fz", float)])
    reference = simulate_fmu(str(equivalent), stop_time=duration, output_interval=1e-4, input=force,
                             output=["nde.rz"])
    ref = np.interp(times, reference["time"], reference["nde.rz"])
    window = np.array(times) <= length
    difference = np.abs(nde[window] - ref[window]).max()
    assert difference < 0.03 * peak, (difference, peak)
    # The response dies out: the loop is stable, as the equivalent model's modes are damped.
    assert np.abs(nde[-200:]).max() < 0.02 * peak
