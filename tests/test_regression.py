"""Regression references (tests/regression/<name>/, written by scripts/make_reference.py): each built
target/fmu/<name>.fmu, rerun with fmpy on the reference's opt and in files, lies within the FMI
cross-check band of its committed result (fmpy.cross_check.validate_result), and a perturbed copy
of a reference is refused, so the comparison is not vacuous.

Run through scripts/test, which builds target/fmu/*.fmu first. Regenerate a reference only when a
change of the FMU's behaviour is intended: tests/regression/README.md.
"""

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result, validate_signal
from fmpy.util import read_csv, read_ref_opt_file

ROOT = Path(__file__).resolve().parent.parent
REGRESSION = ROOT / "tests" / "regression"
CASES = sorted(d.name for d in REGRESSION.iterdir() if d.is_dir())
# validate_result's limit: a signal fails with more than 10 % of its samples outside the band.
MAX_OUTLIER_FRACTION = 0.1
# The change a reference must notice, as a fraction of the signal's range (test below).
PERTURBATION = 0.2


def reference_files(name):
    """(<Model>_ref.opt, <Model>_ref.csv, <Model>_in.csv or None) of a regression folder."""
    folder = REGRESSION / name
    opts = list(folder.glob("*_ref.opt"))
    assert len(opts) == 1, f"{folder}: expected one *_ref.opt, found {opts}"
    model = opts[0].name[: -len("_ref.opt")]
    inputs = folder / f"{model}_in.csv"
    return opts[0], folder / f"{model}_ref.csv", inputs if inputs.exists() else None


@lru_cache(maxsize=None)
def rerun(name):
    """(options, reference, result): the FMU simulated as the cross-check prescribes, the
    communication step being StepSize, recording the reference's signals."""
    opt_file, ref_file, in_file = reference_files(name)
    options = read_ref_opt_file(str(opt_file))
    reference = read_csv(str(ref_file))
    result = simulate_fmu(str(ROOT / "target" / "fmu" / f"{name}.fmu"),
                          start_time=options["StartTime"], stop_time=options["StopTime"],
                          output_interval=options["StepSize"], relative_tolerance=options["RelTol"],
                          input=read_csv(str(in_file)) if in_file else None,
                          output=list(reference.dtype.names[1:]))
    return options, reference, result


def outlier_fractions(result, reference, t_start, t_stop):
    """Per reference signal, the fraction of result samples outside fmpy's band (validate_result
    stops at the first failing signal; this lists them all for the failure message)."""
    fractions = {}
    for signal in reference.dtype.names[1:]:
        _, _, _, outliers = validate_signal(t=result["time"], y=result[signal], t_ref=reference["time"],
                                            y_ref=reference[signal], t_start=t_start, t_stop=t_stop)
        fractions[signal] = float(np.sum(outliers)) / len(outliers)
    return fractions


def test_every_default_fmu_has_a_reference():
    from rotorfmu_scenarios import catalogue

    # The systems written as one FMU have none: tests/test_system_fmu.py requires them to equal
    # the run of their SSP bit for bit instead.
    systems = sorted(f.name for f in catalogue.system_fmus())
    fmus = sorted(f.stem for f in (ROOT / "target" / "fmu").glob("*.fmu"))
    assert fmus, "no FMUs in target/fmu: run scripts/build-fmus"
    assert sorted(set(fmus) - set(systems)) == CASES
    assert set(systems) <= set(fmus), "a system FMU of the catalogue was not built"


@pytest.mark.parametrize("name", CASES)
def test_rerun_lies_within_the_band_of_the_reference(name):
    options, reference, result = rerun(name)
    t_start, t_stop = options["StartTime"], options["StopTime"]
    failing = {s: f for s, f in outlier_fractions(result, reference, t_start, t_stop).items() if f > MAX_OUTLIER_FRACTION}
    assert failing == {}, f"signals with more than 10 % outliers: {failing}"
    assert validate_result(result, reference, t_start, t_stop) is None


@pytest.mark.parametrize("name", CASES)
def test_every_signal_of_the_reference_is_compared(name):
    """Each reference signal in turn, offset in memory by PERTURBATION of its range (twice the
    band's widening of 10 % of the range on either side): validate_result must name it. A
    signal that does not move (range 0, offset 0) is reported too: every recorded output must
    move. An offset and not a scaling: the band scales with the signal, so no 5 % gain change is
    seen by this rule, and scaling a spiky contact force is never seen, the band's 21-point
    minimum / maximum already spanning 0 to the peak (tests/regression/README.md, measured)."""
    options, reference, result = rerun(name)
    unnoticed = []
    for signal in reference.dtype.names[1:]:
        perturbed = reference.copy()
        perturbed[signal] = perturbed[signal] + PERTURBATION * np.ptp(reference[signal])
        problem = validate_result(result, perturbed, options["StartTime"], options["StopTime"])
        if problem is None or f'"{signal}"' not in problem:
            unnoticed.append((signal, problem))
    assert unnoticed == [], f"perturbations not reported as such: {unnoticed}"


# A rerun is the same computation as the reference's, so it may differ only by rounding
# (floating-point code paths chosen per CPU, amplified by the dynamics over a short run): 1e-6
# of each signal's range. The band rule above is far coarser: it passed contact-in-rotor FMUs
# built before a change of the contact code that moved the rig's nde.Fcz by 13.2 kN of its
# 15.3 kN range (tests/regression/README.md).
MAX_DEVIATION_OF_RANGE = 1e-6


@pytest.mark.parametrize("name", CASES)
def test_rerun_equals_the_reference_to_rounding(name):
    _, reference, result = rerun(name)
    assert np.array_equal(result["time"], reference["time"]), f"{name}: the rerun's time grid differs from the reference's"
    worst = {}
    for signal in reference.dtype.names[1:]:
        span = float(np.ptp(reference[signal]))
        deviation = float(np.max(np.abs(result[signal].astype(float) - reference[signal].astype(float))))
        if deviation > MAX_DEVIATION_OF_RANGE * max(span, np.finfo(float).tiny):
            worst[signal] = (deviation, span)
    assert worst == {}, f"{name}: (deviation, range) beyond {MAX_DEVIATION_OF_RANGE} of the range: {worst}"


# The LPV controller's reference (rig_lpv) moves its scheduling input Omega across the whole
# range (rotorfmu_scenarios.make_reference.lpv_controller_inputs). The reference must depend on that
# schedule, not only on the sensor inputs: rerun with Omega held at either vertex, the currents
# are far from the reference (measured: up to 33 % of a signal's range held at 0 rad/s, 16 % at
# 628 rad/s), and held at 0 the band rule itself refuses it.
@pytest.mark.parametrize("held", [0.0, 628.0])
def test_the_lpv_reference_depends_on_the_schedule(held):
    options, reference, _ = rerun("rig_lpv")
    _, _, in_file = reference_files("rig_lpv")
    inputs = read_csv(str(in_file))
    assert np.ptp(inputs["Omega"]) == 628.0  # the schedule spans both vertices
    inputs["Omega"] = held
    result = simulate_fmu(str(ROOT / "target" / "fmu" / "rig_lpv.fmu"), start_time=options["StartTime"], stop_time=options["StopTime"],
                          output_interval=options["StepSize"], relative_tolerance=options["RelTol"], input=inputs,
                          output=list(reference.dtype.names[1:]))
    # The reference has one more row (the repeated time of the 19 ms speed step; fmpy's rerun
    # keeps one): compare on the rerun's grid.
    worst = max(float(np.max(np.abs(np.interp(result["time"], reference["time"], reference[s]) - result[s]))) / float(np.ptp(reference[s]))
                for s in reference.dtype.names[1:])
    # 10 %: the band's half-width, so the schedule moves the currents by more than the band rule
    # tolerates at some point; far beyond the 1e-6 rounding bound above.
    assert worst > 0.1, worst
    if held == 0.0:
        assert validate_result(result, reference, options["StartTime"], options["StopTime"]) is not None
