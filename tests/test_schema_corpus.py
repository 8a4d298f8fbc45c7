"""verify's xml.schema against fmpy on the schema corpus (tests/data/schema_corpus, written by its
make_corpus.py from tests/data/drive_fmu/modelDescription.xml): every malformed copy is rejected
by the FMI 2.0 XSD that fmpy ships (through lxml, as fmpy validates), by `fmpy validate`, and by
`rotorfmu verify` with an xml.schema finding that names the problem; every unusual but valid copy
is accepted by all three. Each is packaged with the drive FMU's binary, compiled here with cc.
"""

import os
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy.validation import validate_fmu
from lxml import etree

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "rotorfmu"
CORPUS = ROOT / "tests" / "data" / "schema_corpus"
DRIVE = ROOT / "tests" / "data" / "drive_fmu"
SCHEMA = etree.XMLSchema(file=os.path.join(os.path.dirname(fmpy.__file__), "schema", "fmi2", "fmi2ModelDescription.xsd"))


def rows(table):
    return [line.split("\t") for line in (CORPUS / table).read_text().splitlines() if not line.startswith("#")]


MALFORMED = rows("cases.tsv")
VALID = rows("valid.tsv")


@pytest.fixture(scope="module")
def drive_so(tmp_path_factory):
    so = tmp_path_factory.mktemp("drive") / "drive.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-o", str(so), str(DRIVE / "drive.c")], check=True)
    return so


def fmu_of(xml_file, so, tmp_path):
    fmu = tmp_path / (xml_file.stem + ".fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(xml_file, "modelDescription.xml")
        z.write(so, "binaries/linux64/drive.so")
    return fmu


def verify(fmu):
    run = subprocess.run([str(CLI), "verify", str(fmu)], capture_output=True, text=True, timeout=120)
    assert run.returncode in (0, 1), run.stdout + run.stderr
    return run.returncode, run.stdout


def test_the_corpus_is_large_enough_and_up_to_date(tmp_path):
    assert len(MALFORMED) >= 40
    files = sorted(p.name for p in CORPUS.glob("*.xml"))
    assert files == sorted([r[0] for r in MALFORMED] + [r[0] for r in VALID])
    # Regenerating writes the same files (the corpus is the script's output, not edited by hand).
    copy = tmp_path / "corpus"
    copy.mkdir()
    (copy / "make_corpus.py").write_text((CORPUS / "make_corpus.py").read_text())
    (tmp_path / "drive_fmu").mkdir()
    (tmp_path / "drive_fmu" / "modelDescription.xml").write_text((DRIVE / "modelDescription.xml").read_text())
    subprocess.run([os.sys.executable, str(copy / "make_corpus.py")], check=True, capture_output=True)
    for name in files + ["cases.tsv", "valid.tsv"]:
        assert (copy / name).read_text() == (CORPUS / name).read_text(), name


@pytest.mark.parametrize("name,what,expect", MALFORMED, ids=[r[0][:-4] for r in MALFORMED])
def test_a_malformed_description_is_rejected_by_the_xsd_fmpy_and_verify(name, what, expect, drive_so, tmp_path):
    xml = CORPUS / name
    assert not SCHEMA.validate(etree.parse(str(xml))), f"the XSD accepts {what}"
    fmu = fmu_of(xml, drive_so, tmp_path)
    assert validate_fmu(str(fmu)) != [], f"fmpy accepts {what}"
    code, text = verify(fmu)
    assert code == 1, text
    findings = [line for line in text.splitlines() if line.strip().startswith("FAIL xml.schema:")]
    assert any(expect in line for line in findings), f"{what}: no xml.schema finding with {expect!r}:\n{text}"


@pytest.mark.parametrize("name,what", VALID, ids=[r[0][:-4] for r in VALID])
def test_an_unusual_valid_description_is_accepted_by_the_xsd_fmpy_and_verify(name, what, drive_so, tmp_path):
    xml = CORPUS / name
    assert SCHEMA.validate(etree.parse(str(xml))), SCHEMA.error_log
    fmu = fmu_of(xml, drive_so, tmp_path)
    assert validate_fmu(str(fmu)) == []
    code, text = verify(fmu)
    assert code == 0 and "PASS xml.schema\n" in text, text
