"""The H-infinity fixtures the Rust tests check against (rotorsim/tests/data/hinf/*.json) are
live SLICOT results: for each committed plant, python-control's hinfsyn (slycot SB10AD) is run
again here and must give the recorded gamma, and SB10AD at a fixed gamma must accept the
recorded upper bracket of the optimum and refuse the lower one. So a slycot update or a hand
edit of a fixture cannot leave the Rust comparison (rotorsim/tests/hinf.rs, gamma to 1e-3 and in
practice 1.7e-5) checking against stale numbers."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = sorted((ROOT / "rotorsim" / "tests" / "data" / "hinf").glob("*.json"))


def reference_module():
    spec = importlib.util.spec_from_file_location("hinf_reference", ROOT / "scripts" / "hinf_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("path", FIXTURES, ids=[p.stem for p in FIXTURES])
def test_fixture_is_what_slycot_computes(path):
    import control as ct

    ref = reference_module()
    f = json.loads(path.read_text())
    plant = ct.ss(np.array(f["A"]), np.array(f["B"]), np.array(f["C"]), np.array(f["D"]))
    _, closed_loop, gamma, _ = ct.hinfsyn(plant, f["ny"], f["nu"])
    assert float(gamma) == pytest.approx(f["gamma_hinfsyn"], rel=1e-6)
    assert np.all(np.real(closed_loop.poles()) < 0)
    assert ref.feasible(plant, f["nu"], f["ny"], f["gamma_opt_feasible"])
    assert not ref.feasible(plant, f["nu"], f["ny"], f["gamma_opt_infeasible"])
    assert f["gamma_opt_feasible"] - f["gamma_opt_infeasible"] <= 2e-9 * f["gamma_opt_feasible"]
