#!/usr/bin/env python3
"""Writes FMI cross-check reference data for one FMU with fmpy, for `rotorfmu verify --ref`:
<Model>_in.csv (inputs), <Model>_ref.opt (StartTime, StopTime, StepSize, RelTol) and
<Model>_ref.csv (fmpy's simulate_fmu result with those inputs, every output).

    .venv/bin/python scripts/make_reference.py [--fmu target/fmu/amb.fmu] [--out tests/regression/amb]

The default is the bearing FMU of scripts/build-fmus over 20 ms at its 8192 Hz DefaultExperiment
step: a 1 A step of i_z at 5 ms (a time event: the repeated time row), a ramp of i_y to -0.5 A
between 10 and 15 ms (interpolated by fmpy at every communication point) and a displacement rz
of 0.1 mm from 12 ms, so every input path and both outputs move. Regenerate only when the
bearing's physics is meant to change; the committed data is the regression reference.
"""

import argparse
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv

ROOT = Path(__file__).resolve().parent.parent


def amb_inputs():
    rows = [
        # time, i_z, i_y, rz, ry
        (0.0, 0.0, 0.0, 0.0, 0.0),
        (0.005, 0.0, 0.0, 0.0, 0.0),
        (0.005, 1.0, 0.0, 0.0, 0.0),
        (0.010, 1.0, 0.0, 0.0, 0.0),
        (0.012, 1.0, -0.2, 0.0, 0.0),
        (0.012, 1.0, -0.2, 1e-4, 0.0),
        (0.015, 1.0, -0.5, 1e-4, 0.0),
        (0.020, 1.0, -0.5, 1e-4, 0.0),
    ]
    names = ["time", "i_z", "i_y", "rz", "ry"]
    return np.array(rows, dtype=[(n, np.float64) for n in names])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=Path, default=ROOT / "target" / "fmu" / "amb.fmu")
    parser.add_argument("--out", type=Path, default=ROOT / "tests" / "regression" / "amb")
    parser.add_argument("--stop-time", type=float, default=0.02)
    args = parser.parse_args()

    md = read_model_description(str(args.fmu))
    model = md.coSimulation.modelIdentifier
    step = float(md.defaultExperiment.stepSize)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    inputs = amb_inputs()
    rel_tol = 1e-6

    result = simulate_fmu(str(args.fmu), start_time=0.0, stop_time=args.stop_time, output_interval=step,
                          input=inputs, output=outputs, relative_tolerance=rel_tol)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(str(args.out / f"{model}_in.csv"), inputs)
    write_csv(str(args.out / f"{model}_ref.csv"), result)
    (args.out / f"{model}_ref.opt").write_text(
        f"StartTime, 0.0\nStopTime, {args.stop_time!r}\nStepSize, {step!r}\nRelTol, {rel_tol!r}\n")
    print(f"wrote {args.out}/{model}_{{in,ref}}.csv, {model}_ref.opt: {len(result)} rows of {', '.join(outputs)}")


if __name__ == "__main__":
    main()
