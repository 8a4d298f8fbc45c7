"""`rotorfmu verify` against fmpy: the same verdict as `fmpy validate` on every default FMU, on a
hand-written C FMU (tests/data/lag_fmu, compiled here with cc) and on broken copies of both;
inputs applied as fmpy's simulate_fmu applies them (bit for bit); the reference band rule
giving fmpy.cross_check.validate_result's verdict and validate_signal's outlier count.

Run through scripts/test, which builds target/fmu/*.fmu and target/release/rotorfmu first.
"""

import json
import re
import shutil
import sys
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result, validate_signal
from fmpy.util import read_csv, write_csv
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "rotorfmu"
FMUS = sorted((ROOT / "target" / "fmu").glob("*.fmu"))
LAG = ROOT / "tests" / "data" / "lag_fmu"
REGRESSION = ROOT / "tests" / "regression" / "amb"


def verify(fmu, *args):
    run = subprocess.run([str(CLI), "verify", str(fmu), *map(str, args)], capture_output=True, text=True, timeout=600)
    assert run.returncode in (0, 1), run.stdout + run.stderr
    return run.returncode == 0, run.stdout + run.stderr


def rewrite_xml(fmu, out, edit):
    """A copy of fmu with modelDescription.xml passed through edit."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                new = edit(data.decode())
                assert new != data.decode(), "the edit changed nothing"
                data = new.encode()
            dst.writestr(item, data)
    return out


def lag_fmu(tmp_path, xml=None):
    so = tmp_path / "lag.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-o", str(so), str(LAG / "lag.c"), "-lm"], check=True)
    fmu = tmp_path / "lag.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", xml if xml is not None else (LAG / "modelDescription.xml").read_text())
        z.write(so, "binaries/linux64/lag.so")
    return fmu


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_every_default_fmu_passes_as_fmpy_validate_does(fmu, tmp_path):
    assert validate_fmu(str(fmu)) == []
    ok, text = verify(fmu, "--junit", tmp_path / "r.xml")
    assert ok, text
    assert 'failures="0"' in (tmp_path / "r.xml").read_text()


def test_a_hand_written_c_fmu_passes_as_fmpy_validate_and_simulate_do(tmp_path):
    fmu = lag_fmu(tmp_path)
    assert validate_fmu(str(fmu)) == []
    result = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.01)
    assert np.all(np.isfinite(result["y"]))
    ok, text = verify(fmu)
    assert ok, text


# (description, edit of modelDescription.xml of amb.fmu, the rule verify must name)
def _drop_first_output(x):
    i = x.index("<Outputs>")
    j = x.index("<Unknown", i)
    return x[:j] + x[x.index("/>", j) + 2:]


AMB_BREAKAGES = [
    ("output missing in ModelStructure", _drop_first_output, "structure.outputs"),
    ("parameter made continuous", lambda x: x.replace('name="s0" valueReference="3" description="Nominal air gap (Table 2.2)" causality="parameter" variability="fixed"',
                                                         'name="s0" valueReference="3" description="Nominal air gap (Table 2.2)" causality="parameter" variability="continuous"'), "xml.causality-variability"),
    ("duplicate name", lambda x: x.replace('name="A_Fe"', 'name="alpha_M"', 1), "xml.unique-names"),
    ("undefined unit", lambda x: x.replace('<Real unit="A" ', '<Real unit="ampere" ', 1), "xml.units"),
    ("undefined display unit", lambda x: x.replace('displayUnit="mm"', 'displayUnit="furlong"', 1), "xml.units"),
    ("parameter without start", lambda x: re.sub(r'(name="i0".*?<Real [^>]*?) start="5"', r"\1", x, count=1, flags=re.S), "xml.start-values"),
    ("calculated output with a start", lambda x: re.sub(r'(name="Fz".*?<Real )', r'\1start="1" ', x, count=1, flags=re.S), "xml.start-values"),
    ("calculated parameter missing in InitialUnknowns", lambda x: re.sub(r'<InitialUnknowns>\s*<Unknown [^>]*/>', "<InitialUnknowns>", x, count=1), "structure.initial-unknowns"),
    ("illegal structured name", lambda x: x.replace('name="i_g"', 'name="i g"', 1), "xml.structured-names"),
]


@pytest.mark.parametrize("what,edit,rule", AMB_BREAKAGES, ids=[b[0] for b in AMB_BREAKAGES])
def test_broken_copies_fail_as_in_fmpy_validate(what, edit, rule, tmp_path):
    broken = rewrite_xml(ROOT / "target" / "fmu" / "amb.fmu", tmp_path / "broken.fmu", edit)
    problems = validate_fmu(str(broken))
    ok, text = verify(broken)
    assert problems, f"fmpy accepts the {what}"
    assert not ok, f"verify accepts the {what}:\n{text}"
    assert f"FAIL {rule}:" in text, text


def test_a_broken_c_fmu_fails_as_in_fmpy_validate(tmp_path):
    xml = (LAG / "modelDescription.xml").read_text().replace(
        'name="y" valueReference="4" causality="output" variability="continuous"', 'name="y" valueReference="4" causality="output" variability="fixed"')
    fmu = lag_fmu(tmp_path, xml)
    assert validate_fmu(str(fmu))
    ok, text = verify(fmu)
    assert not ok and "FAIL xml.causality-variability: ModelVariables: variable 'y'" in text, text


def test_inputs_are_applied_as_fmpy_applies_them(tmp_path):
    """verify's reference run against fmpy's simulate_fmu with the same inputs: identical."""
    fmu = ROOT / "target" / "fmu" / "amb.fmu"
    ok, text = verify(fmu, "--ref", REGRESSION, "--keep", "--json", tmp_path / "r.json")
    assert ok, text
    report = json.loads((tmp_path / "r.json").read_text())
    ours = read_csv(str(Path(report["info"]["extracted_to"]) / "reference-result.csv"))
    shutil.rmtree(report["info"]["extracted_to"])
    inputs = read_csv(str(REGRESSION / "amb_in.csv"))
    fmpys = simulate_fmu(str(fmu), stop_time=0.02, output_interval=0.0001220703125, input=inputs, output=["Fz", "Fy"])
    assert np.array_equal(ours["time"], fmpys["time"])
    for name in ["Fz", "Fy"]:
        assert np.array_equal(ours[name], fmpys[name]), name
    # The committed regression reference (scripts/make_reference.py) still holds, exactly.
    assert report["info"]["reference"]["max_deviation"] == 0.0


@pytest.mark.parametrize("scale", [1.0, 1.02, 1.2, 1.5])
def test_the_band_rule_is_fmpys(scale, tmp_path):
    reference = read_csv(str(REGRESSION / "amb_ref.csv"))
    for name in ["Fz", "Fy"]:
        reference[name] = reference[name] * scale
    ref_dir = tmp_path / "ref"
    ref_dir.mkdir()
    write_csv(str(ref_dir / "amb_ref.csv"), reference)
    shutil.copy(REGRESSION / "amb_ref.opt", ref_dir)
    shutil.copy(REGRESSION / "amb_in.csv", ref_dir)
    ok, text = verify(ROOT / "target" / "fmu" / "amb.fmu", "--ref", ref_dir, "--keep", "--json", tmp_path / "r.json")
    report = json.loads((tmp_path / "r.json").read_text())
    extracted = Path(report["info"]["extracted_to"])
    result = read_csv(str(extracted / "reference-result.csv"))
    shutil.rmtree(extracted)
    fmpy_problem = validate_result(result, reference, 0.0, 0.02)
    assert ok == (fmpy_problem is None), f"fmpy: {fmpy_problem}\n{text}"
    for signal in report["info"]["reference"]["per_signal"]:
        _, _, _, outliers = validate_signal(result["time"], result[signal["name"]], reference["time"], reference[signal["name"]], 0.0, 0.02)
        assert signal["outliers"] == int(np.sum(outliers)), signal
    if scale == 1.5:
        assert not ok and "FAIL reference.band: amb_ref.csv: signal 'Fz'" in text, text


PYTHON_GAIN = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Gain(Fmi2Slave):
    """y = 3 u."""

    author = "rotorfmu tests"
    description = "Gain"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 1.0
        self.y = 3.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.y = 3.0 * self.u
        return True
'''


def test_a_pythonfmu_fmu_gets_fmpys_verdict(tmp_path):
    """pythonfmu 0.7.0 leaves its output out of InitialUnknowns: fmpy and verify both refuse it,
    naming the same variable. verify also finds that the binary cannot be loaded outside a
    Python process (it leaves the CPython symbols to the host), which fmpy, itself Python, cannot
    see."""
    pytest.importorskip("pythonfmu")
    source = tmp_path / "Gain.py"
    source.write_text(PYTHON_GAIN)
    subprocess.run([str(Path(sys.executable).parent / "pythonfmu"), "build", "-f", str(source), "-d", str(tmp_path)], check=True, capture_output=True)
    fmu = tmp_path / "Gain.fmu"
    problems = validate_fmu(str(fmu))
    ok, text = verify(fmu)
    assert not ok and problems
    assert any("InitialUnknowns" in p and "{y}" in p for p in problems), problems
    assert "FAIL structure.initial-unknowns: ModelStructure/InitialUnknowns: variable 'y'" in text, text
