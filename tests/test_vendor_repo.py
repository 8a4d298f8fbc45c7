"""The regression references as an FMI cross-check vendor repository (scripts/make_vendor_repo.py):
fmpy's cross-check simulation passes every FMU, and fmpy's validate_vendor_repo finds no problem
in the layout, the FMUs, the opt and CSV files or the results. A reference shifted by its
signal's range is reported, so the validation compares the data and not only the layout."""

import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "make_vendor_repo.py"
REFERENCES = sorted(d.name for d in (ROOT / "tests" / "regression").iterdir() if d.is_dir())


def test_the_vendor_repository_validates_and_every_fmu_passes_the_cross_check(tmp_path):
    out = tmp_path / "cross-check"
    run = subprocess.run([sys.executable, str(SCRIPT), "--out", str(out)], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    count = len(REFERENCES)
    assert f"validate_vendor_repo: 0 problems, {count} FMUs, {count} results" in run.stdout, run.stdout
    passed = sorted(p.parent.name for p in (out / "results").rglob("passed"))
    assert passed == REFERENCES
    assert not list((out / "results").rglob("failed"))

    # Shift one reference signal by its range: validate_vendor_repo must report that result.
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    reference = next((out / "fmus").rglob("rig_pd_ref.csv"))
    lines = reference.read_text().splitlines()
    table = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    column = 1
    table[:, column] += np.ptp(table[:, column])
    reference.write_text("\n".join([lines[0]] + [",".join(f"{x:.17g}" for x in row) for row in table]) + "\n")
    _, _, problems = validate_repo(str(out))
    assert len(problems) == 1 and "rig_pd_out.csv" in problems[0], problems
