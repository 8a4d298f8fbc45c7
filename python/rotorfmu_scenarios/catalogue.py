"""The catalogue of the default FMUs and systems, configs/fmus.toml (the one list: scripts/build-fmus
builds it, scripts/update-golden writes its golden files, the FMU crates' golden tests and
tests/test_catalogue.py check against it).

    .venv/bin/python -m rotorfmu_scenarios.catalogue fmus|golden|crates|systems|system-fmus

prints one line per entry for the shell scripts: `name library description` of every FMU (fmus)
or of those with a golden modelDescription/<name>.xml (golden), where library is the crate's
`lib<library>.so`; the FMU crates (crates, fmu-system among them when there are system FMUs); the
system names (systems); the systems also written as one FMU (system-fmus).
"""

import sys
import tomllib
from dataclasses import dataclass

from rotorfmu_scenarios import ROOT

CATALOGUE = ROOT / "configs" / "fmus.toml"


@dataclass(frozen=True)
class Fmu:
    name: str  # target/fmu/<name>.fmu
    crate: str  # the Cargo package whose binary it packs
    description: str  # its description file, relative to the checkout
    golden: bool  # whether modelDescription/<name>.xml is its reviewed golden copy

    @property
    def library(self):
        """The crate's library name: target/<triple>/release/lib<library>.so."""
        return self.crate.replace("-", "_")


def _read():
    with open(CATALOGUE, "rb") as fh:
        return tomllib.load(fh)


def fmus():
    """Every default FMU, in the catalogue's order."""
    return [Fmu(**entry) for entry in _read()["fmu"]]


def systems():
    """The default systems: target/ssp/<name>.ssp from configs/systems/<name>.toml."""
    return list(_read()["systems"])


def system_fmus():
    """The systems written as one FMU: target/fmu/<name>_system.fmu from configs/systems/<name>.toml
    (crate fmu-system), as Fmu entries (no golden file, no regression reference)."""
    return [Fmu(name=f"{n}_system", crate="fmu-system", description=f"configs/systems/{n}.toml", golden=False) for n in _read().get("system_fmus", [])]


def main(argv=None):
    what = (sys.argv[1:] if argv is None else argv) or ["fmus"]
    if what == ["fmus"] or what == ["golden"]:
        for fmu in fmus():
            if what == ["fmus"] or fmu.golden:
                print(fmu.name, fmu.library, fmu.description)
    elif what == ["crates"]:
        print("\n".join(dict.fromkeys(fmu.crate for fmu in fmus() + system_fmus())))
    elif what == ["systems"]:
        print("\n".join(systems()))
    elif what == ["system-fmus"]:
        print("\n".join(_read().get("system_fmus", [])))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
