"""fmu-manipulation-toolbox's checker (`fmutool -check`: the FMI 2.0 schema, then its semantic
checks) passes every default FMU, and fails a copy with one broken attribute, so that its verdict
is not vacuous. Its exit status is the number of errors it found."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FMUS = sorted((ROOT / "target" / "fmu").glob("*.fmu"))
FMUTOOL = Path(sys.executable).parent / "fmutool"


def check(fmu):
    run = subprocess.run([str(FMUTOOL), "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120)
    return run.returncode, run.stdout + run.stderr


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_every_default_fmu_passes_the_toolbox_checker(fmu):
    status, text = check(fmu)
    assert status == 0, text
    assert "This FMU seems to be compliant with FMI-2.0." in text, text
    assert "No semantic error against the FMI-2 standard." in text, text


def test_the_toolbox_checker_fails_an_unknown_causality(tmp_path):
    broken = tmp_path / "amb.fmu"
    with zipfile.ZipFile(ROOT / "target" / "fmu" / "amb.fmu") as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert 'causality="input"' in text
                data = text.replace('causality="input"', 'causality="inptu"', 1).encode()
            dst.writestr(item, data)
    status, text = check(broken)
    assert status != 0, text
    assert "unknown causality 'inptu'" in text, text
