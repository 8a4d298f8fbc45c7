#!/usr/bin/env python3
"""Assembles the regression references as an FMI cross-check vendor repository and runs fmpy's
cross-check on it.

    scripts/make_vendor_repo.py [--out target/cross-check] [--fmu-dir target/fmu] [--no-simulate]

Writes, for every folder of tests/regression/ whose FMU is built:

    <out>/fmus/2.0/cs/linux64/rotorfmu/<version>/<name>/
        <name>.fmu  <name>_in.csv  <name>_ref.csv  <name>_ref.opt  ReadMe.md

(the layout of the FMI cross-check rules, github.com/modelica/fmi-cross-check), then runs
fmpy's cross-check (as `python -m fmpy.cross_check --simulate` does) on <out>/fmus, which writes its results under
<out>/results/2.0/cs/linux64/FMPy/<fmpy version>/rotorfmu/<version>/<name>/ (`<name>_out.csv`,
`passed` or `failed`), and finally fmpy's `validate_vendor_repo` on <out>; prints its problems and
exits 1 if there are any or if a result did not pass.

The committed references stay in tests/regression/<name>/ under the FMU's modelIdentifier
(`rotorfmu verify --ref` and tests/test_regression.py read them there): the vendor layout needs the
built FMU inside each folder and the project's version in its path, both build products, so it
is assembled here rather than committed.
"""

import argparse
import re
import shutil
import sys
import zipfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REGRESSION = ROOT / "tests" / "regression"
PLATFORM_PATH = ("2.0", "cs", "linux64")
TOOL = "rotorfmu"


def project_version():
    """The workspace version of Cargo.toml ([workspace.package] version)."""
    text = (ROOT / "Cargo.toml").read_text()
    section = text[text.index("[workspace.package]"):]
    return re.search(r'^version\s*=\s*"([^"]+)"', section, re.M).group(1)


def model_identifier(fmu):
    with zipfile.ZipFile(fmu) as archive:
        root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    return root.find("CoSimulation").get("modelIdentifier")


def scenarios():
    """The "what it exercises" column of tests/regression/README.md, by folder name."""
    described = {}
    for line in (REGRESSION / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("| `") else []
        if len(cells) >= 4:
            for name in re.findall(r"`([a-z0-9_]+)`", cells[0]):
                described[name] = cells
    return described


def assemble(out, fmu_dir):
    """Copies FMUs and references into the vendor layout; returns the model names."""
    version = project_version()
    described = scenarios()
    names = []
    for folder in sorted(d for d in REGRESSION.iterdir() if d.is_dir()):
        fmu = fmu_dir / f"{folder.name}.fmu"
        if not fmu.is_file():
            raise SystemExit(f"{fmu}: not built (scripts/build-fmus); its reference is {folder}")
        identifier = model_identifier(fmu)
        model_dir = out.joinpath("fmus", *PLATFORM_PATH, TOOL, version, folder.name)
        model_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(fmu, model_dir / f"{folder.name}.fmu")
        for suffix in ("_in.csv", "_ref.csv", "_ref.opt"):
            source = folder / f"{identifier}{suffix}"
            if source.is_file():
                shutil.copyfile(source, model_dir / f"{folder.name}{suffix}")
            elif suffix != "_in.csv":
                raise SystemExit(f"{source}: missing (scripts/make_reference.py writes it)")
        cells = described.get(folder.name)
        if cells is None:
            raise SystemExit(f"{REGRESSION / 'README.md'}: no row describes {folder.name}")
        run, recorded, exercises = cells[1], cells[2], cells[3]
        (model_dir / "ReadMe.md").write_text(
            f"# {folder.name}\n\n{TOOL} {version}, {folder.name}.fmu (modelIdentifier `{identifier}`), "
            f"built from this repository by `scripts/build-fmus`.\n\n"
            f"- run: {run}\n- recorded: {recorded}\n- exercises: {exercises}\n\n"
            f"Reference data: fmpy's simulate_fmu of this FMU (scripts/make_reference.py); "
            f"tests/regression/README.md describes every scenario.\n"
        )
        names.append(folder.name)
    return version, names


def run_cross_check(out):
    """fmpy.cross_check's own loop (what `python -m fmpy.cross_check --simulate` runs: simulate_fmu
    on each _in.csv and _ref.opt, validate_result against _ref.csv, a `passed` or `failed` file),
    with its result plot drawn by matplotlib: fmpy draws it with plotly and kaleido, which the
    tests do not otherwise need."""
    import fmpy
    import fmpy.cross_check.cross_check as fmpy_cross_check
    from fmpy.util import read_csv

    def simulate(options):
        inputs = read_csv(options["input_filename"]) if "input_filename" in options else None
        return fmpy.simulate_fmu(filename=options["fmu_filename"], validate=False, step_size=options["step_size"],
                                 stop_time=options["stop_time"], input=inputs, output=options["output_variable_names"])

    def plot_result(result, reference=None, filename=None, **_):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        names = result.dtype.names[1:]
        figure, axes = plt.subplots(len(names), 1, sharex=True, figsize=(8, 1.6 * len(names) + 0.6), squeeze=False)
        for axis, name in zip(axes[:, 0], names):
            if reference is not None and name in reference.dtype.names:
                axis.plot(reference["time"], reference[name], color="0.6", linewidth=3, label="reference")
            axis.plot(result["time"], result[name], color="C0", linewidth=1, label="fmpy")
            axis.set_ylabel(name, rotation=0, ha="right", fontsize=8)
        axes[0, 0].legend(fontsize=8)
        axes[-1, 0].set_xlabel("time (s)")
        figure.tight_layout()
        figure.savefig(filename, dpi=80)
        plt.close(figure)

    def readme():
        return f"Results of fmpy {fmpy.__version__}'s cross-check (scripts/make_vendor_repo.py), Python {sys.version}\n"

    fmpy_cross_check.plot_result = plot_result
    fmpy_cross_check.cross_check(fmus_dir=str(out / "fmus"), report=str(out / "report.html"), result_dir=str(out / "results"),
                                 simulate=simulate, tool_name="FMPy", tool_version=fmpy.__version__, skip=lambda options: False,
                                 readme=readme)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "target" / "cross-check")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "target" / "fmu")
    parser.add_argument("--no-simulate", action="store_true", help="lay out the FMUs only; no fmpy run, no results")
    args = parser.parse_args()

    if args.out.exists():
        shutil.rmtree(args.out)
    version, names = assemble(args.out, args.fmu_dir)
    print(f"{len(names)} FMUs laid out under {args.out / 'fmus'}")
    failed = []
    if not args.no_simulate:
        import fmpy

        run_cross_check(args.out)
        results = args.out.joinpath("results", *PLATFORM_PATH, "FMPy", fmpy.__version__, TOOL, version)
        failed = [n for n in names if not (results / n / "passed").is_file()]
        for name in failed:
            print(f"{name}: fmpy's cross-check simulation did not pass ({results / name})")
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    fmu_count, result_count, problems = validate_repo(str(args.out))
    for problem in problems:
        print(problem)
    print(f"validate_vendor_repo: {len(problems)} problems, {fmu_count} FMUs, {result_count} results")
    return 1 if problems or failed else 0


if __name__ == "__main__":
    sys.exit(main())
