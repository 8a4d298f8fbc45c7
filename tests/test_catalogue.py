"""The catalogue of the default FMUs, configs/fmus.toml, against what names FMUs elsewhere: the
README's table lists exactly its FMUs with their description files, every FMU has a regression
scenario (rotorfmu_scenarios.make_reference) and its reference in tests/regression/, and every
system a description. The build (scripts/build-fmus) and the golden tests (the FMU crates,
fmi2_export::catalogue) read the catalogue itself."""

import re
from pathlib import Path

from rotorfmu_scenarios import catalogue

ROOT = Path(__file__).resolve().parent.parent


def readme_table():
    """(FMU name, description file) of each FMU in the README's table of default FMUs: a row names
    one or more `X.fmu` in its first cell and as many `configs/...` files, in order, in its last."""
    text = (ROOT / "README.md").read_text()
    start = text.index("| FMU | what | description file |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        names = re.findall(r"`([a-z0-9_]+)\.fmu`", cells[0])
        files = re.findall(r"`(configs/[^`]+\.toml)`", cells[-1])
        assert len(names) == len(files), line
        rows += zip(names, files)
    return rows


def test_the_readme_table_lists_exactly_the_catalogue():
    listed = readme_table()
    assert len(set(listed)) == len(listed), "an FMU twice in the README's table"
    assert sorted(listed) == sorted((fmu.name, fmu.description) for fmu in catalogue.fmus() + catalogue.system_fmus())


def test_every_fmu_has_its_description_and_a_regression_reference():
    from rotorfmu_scenarios import make_reference

    names = [fmu.name for fmu in catalogue.fmus()]
    assert len(set(names)) == len(names)
    assert sorted(make_reference.SCENARIOS) == sorted(names)
    for fmu in catalogue.fmus():
        assert (ROOT / fmu.description).is_file(), fmu
        assert (ROOT / fmu.crate / "Cargo.toml").is_file(), fmu
        assert (ROOT / "tests" / "regression" / fmu.name).is_dir(), fmu
    assert sorted(p.name for p in (ROOT / "tests" / "regression").iterdir() if p.is_dir()) == sorted(names)


def test_every_golden_file_is_a_catalogue_entry_and_back():
    golden = sorted(f"{fmu.name}.xml" for fmu in catalogue.fmus() if fmu.golden)
    assert sorted(p.name for p in (ROOT / "modelDescription").glob("*.xml")) == golden


def test_every_system_has_its_description():
    systems = catalogue.systems()
    assert len(set(systems)) == len(systems)
    for name in systems:
        assert (ROOT / "configs" / "systems" / f"{name}.toml").is_file(), name
    # A system written as one FMU is one of the systems (its SSP is what the FMU must equal).
    for fmu in catalogue.system_fmus():
        assert fmu.name.removesuffix("_system") in systems, fmu
