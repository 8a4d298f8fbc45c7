"""`rotorfmu simulate` (the project's own master, target/release/rotorfmu) against libcosim on the
same SSPs (target/ssp/rig_pd.ssp, the two LTI H-infinity rigs and the gain-scheduled rig_lpv.ssp
at its SSD speed, 151 rad/s on rotor and controller): the same FMUs, the same 0.1 ms
step, the same Jacobi exchange (libcosim's FixedStepAlgorithm steps every instance, then
transfers every connection: docs/SYSTEMS.md), the same communication points and step sizes
(whole nanoseconds / 1e9, the step as a difference of doubles) and the same force pulse (100 N
for 15 ms at nde: --change in ours, the override manipulator in libcosim). So the two should
agree to the last bit (observed: they do, difference 0); the bound is 1e-12 of each signal's
peak, i.e. rounding only.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
from rotorfmu_scenarios import rig_scenarios

SSP = ROOT / "target" / "ssp"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"

STEP = 1e-4
STEPS = 500  # 0.05 s
PULSE, PULSE_STEPS = 100.0, 150  # 15 ms
RELATIVE_BOUND = 1e-12


def run_rotorfmu(ssp, out):
    subprocess.run(
        [str(ROTORFMU), "simulate", str(ssp), "--stop", str(STEPS * STEP), "--out", str(out),
         "--change", f"0:rotor.nde.Fz={PULSE}", "--change", f"{PULSE_STEPS * STEP}:rotor.nde.Fz=0"],
        check=True, capture_output=True,
    )
    with open(out) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(out, delimiter=",", skiprows=1)


def run_libcosim(ssp, columns):
    """The same scenario in libcosim; row k is the values after step k + 1."""
    pulse = {0: [("rotor.nde.Fz", PULSE)], PULSE_STEPS: [("rotor.nde.Fz", 0.0)]}
    rows, end_ns = rig_scenarios.run_in_libcosim(ssp, STEPS, columns, pulse)
    assert end_ns == STEPS * 100_000  # ns: the SSD's 0.1 ms step
    return rows


# The connected outputs of each system: 16, and 20 where the controller also reads the rotor-end
# sensor planes (coupling, nde; the eight-signal H-infinity designs, docs/CONTROL.md).
@pytest.mark.parametrize("name, outputs", [("rig_pd", 16), ("rig_hinf_hard", 20), ("rig_hinf_soft", 20), ("rig_hinf_hard_static", 16), ("rig_lpv", 16), ("rig_lpv8_hard", 20)])
def test_rotorfmu_simulate_agrees_with_libcosim(name, outputs, tmp_path):
    ssp = SSP / f"{name}.ssp"
    header, ours = run_rotorfmu(ssp, tmp_path / f"{name}.csv")
    assert header[0] == "time" and len(header) == 1 + outputs  # time and the connected outputs
    assert ours.shape == (STEPS + 1, 1 + outputs)
    np.testing.assert_allclose(ours[:, 0], np.arange(STEPS + 1) * STEP, rtol=0, atol=1e-15)
    theirs = run_libcosim(ssp, header[1:])
    ours = ours[1:, 1:]  # row 0 is after initialization; libcosim's first row is after step 1
    peak_rz = np.abs(ours[:, header.index("rotor.amb_nde.rz") - 1]).max()
    assert peak_rz > 1e-5  # the pulse moved the rotor: the comparison is not of zeros
    worst = 0.0
    for column, signal in enumerate(header[1:]):
        scale = np.abs(theirs[:, column]).max()
        assert scale > 0, signal  # every recorded output moved
        difference = np.abs(ours[:, column] - theirs[:, column]).max()
        worst = max(worst, difference / scale)
        assert difference <= RELATIVE_BOUND * scale, (signal, difference, scale)
    print(f"{name}: largest difference {worst:.3g} of the signal's peak, peak amb_nde.rz {peak_rz:.3g} m")
