"""The H-infinity fixtures the Rust tests check against (rotorsim/tests/data/hinf/*.json) are
live SLICOT results: for each committed plant, python-control's hinfsyn (slycot SB10AD) is run
again here and must give the recorded gamma, and SB10AD at a fixed gamma must accept gamma a
little above the recorded optimum and refuse it a little below. So a slycot update or a hand
edit of a fixture cannot leave the Rust comparison (rotorsim/tests/hinf.rs, gamma to 1e-3 and in
practice 1.7e-5) checking against stale numbers.

How close to the optimum SLICOT's answer can be asked for on another machine: near the optimum
SB10AD's feasibility test is decided by rounding (the Riccati solutions grow without bound as
gamma falls to the optimum), and rounding differs between CPUs and BLAS builds. Measured by
repeating rotorfmu_scenarios.hinf_reference's bisection and hinfsyn on each plant with its matrices
multiplied entrywise by 1 + 1e-16 x (standard normal), i.e. rounding-sized changes of the data
(20 draws): SB10AD's feasibility threshold moves by up to 6.4e-7 relative (mimo_rigid_rotor;
mimo_distillation 6.4e-8, the others below 1e-8) and is not even monotone inside that band, and
hinfsyn's gamma moves by up to 4e-7 (6e-7 at 1e-15). The fixtures bracket the optimum to 1e-9,
which held on the machine that wrote them but not on another (an AMD EPYC machine found
`gamma_opt_feasible` infeasible for mimo_distillation and mimo_rigid_rotor). So the assertions
are at +-1e-5, fifteen times the largest band measured and still a hundred times tighter than
the Rust comparison's 1e-3."""

import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = sorted((ROOT / "rotorsim" / "tests" / "data" / "hinf").glob("*.json"))
# How far from the optimum SB10AD's feasibility (and hinfsyn's gamma) is the same on any machine:
# the module doc.
MACHINE_BAND = 1e-5


def reference_module():
    """rotorfmu_scenarios.hinf_reference, imported when a test needs it (it imports slycot)."""
    from rotorfmu_scenarios import hinf_reference

    return hinf_reference


@pytest.mark.parametrize("path", FIXTURES, ids=[p.stem for p in FIXTURES])
def test_fixture_is_what_slycot_computes(path):
    import control as ct

    ref = reference_module()
    f = json.loads(path.read_text())
    plant = ct.ss(np.array(f["A"]), np.array(f["B"]), np.array(f["C"]), np.array(f["D"]))
    _, closed_loop, gamma, _ = ct.hinfsyn(plant, f["ny"], f["nu"])
    # To what SLICOT's answers on any machine support (module doc): 1e-5 relative.
    assert float(gamma) == pytest.approx(f["gamma_hinfsyn"], rel=MACHINE_BAND)
    assert np.all(np.real(closed_loop.poles()) < 0)
    assert ref.feasible(plant, f["nu"], f["ny"], f["gamma_opt_feasible"] * (1 + MACHINE_BAND))
    assert not ref.feasible(plant, f["nu"], f["ny"], f["gamma_opt_infeasible"] * (1 - MACHINE_BAND))
    # The fixture itself: a bracket of width 1e-9 (scripts/hinf_reference.py), not a machine's answer.
    assert f["gamma_opt_feasible"] - f["gamma_opt_infeasible"] <= 2e-9 * f["gamma_opt_feasible"]


@pytest.mark.parametrize("path", FIXTURES, ids=[p.stem for p in FIXTURES])
def test_rotorfmu_design_hinf_matches_slycot(path, tmp_path):
    """End to end: `rotorfmu design hinf` on the plant file gives SB10AD's optimal gamma (to
    1e-3 relative, the issue's bound; the synthesis stops 1e-5 above its smallest feasible
    gamma), a stable closed loop, and an independently computed closed-loop norm below gamma."""
    import control as ct
    import subprocess

    report_path = tmp_path / "report.json"
    subprocess.run([str(ROOT / "target" / "release" / "rotorfmu"), "design", "hinf", str(path), "-o", str(report_path)],
                   check=True, capture_output=True)
    report = json.loads(report_path.read_text())
    f = json.loads(path.read_text())
    plant = ct.ss(np.array(f["A"]), np.array(f["B"]), np.array(f["C"]), np.array(f["D"]))
    _, _, gamma_slycot, _ = ct.hinfsyn(plant, f["ny"], f["nu"])
    optimum = f["gamma_opt_feasible"]
    assert abs(report["gamma"] / optimum - 1) < 1e-3, (report["gamma"], optimum)
    assert report["gamma"] <= float(gamma_slycot) * (1 + 1e-3)
    assert report["closed_loop_spectral_abscissa"] < 0
    assert report["closed_loop_hinf_norm"] <= report["gamma"] * (1 + 1e-6)
    # The controller in the report closes a loop whose norm python-control computes the same.
    k = report["controller"]
    controller = ct.ss(np.array(k["A"]), np.array(k["B"]), np.array(k["C"]), np.array(k["D"]))
    closed = plant.lft(controller)  # lower LFT: the controller's inputs and outputs set the sizes
    assert float(ct.norm(closed, p="inf")) == pytest.approx(report["closed_loop_hinf_norm"], rel=1e-4)
