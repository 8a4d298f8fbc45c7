"""The main job (scripts/run-rig -> scripts/rig_scenarios.py): the mass-loss experiment on the rig's
SSP archive, stepped by `rotorfmu simulate` (the main job's runner) and in libcosim (the scenario
scripts' runner), and scripts/scenario_mass_loss.py, at reduced duration (0.3 s, the mass loss at
0.1 s: 3000 steps of 0.1 ms, about half a second of wall clock each in libcosim).

The two runners step the same FMU binaries with the same step, the same Jacobi exchange and the
same communication points (docs/SYSTEMS.md; tests/test_simulate.py), so the FMUs see the same
doubles and compute the same numbers on any machine: the main job's results are compared with
libcosim's to rounding only (1e-12 of each signal's peak; observed: identical).

Reference for the SSP run: the same four FMUs wired by hand in libcosim (rotorfmu_scenarios.simulate_rig's
wire_rig_by_hand), driven by the same code. Both step the same FMUs with the same step and pass
outputs to inputs between steps, so they agree to rounding (tests/test_ssp.py: identical); the
bound 1e-9 of each signal's peak catches any wiring, start-value or step difference.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent

from rotorfmu_scenarios import rig_scenarios

DURATION, MASS_LOSS_TIME, OMEGA = 0.3, 0.1, 125.0
RELATIVE_BOUND = 1e-9  # to rounding: see the module doc


@pytest.fixture(scope="module")
def pd_run():
    return rig_scenarios.run_mass_loss(rig_scenarios.DEFAULT_SYSTEM, OMEGA, DURATION, MASS_LOSS_TIME, progress=False)


def test_main_job_writes_the_csv_and_the_plots_into_the_folder_it_names(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "rig_scenarios.py"), "--duration", str(DURATION),
         "--mass-loss-time", str(MASS_LOSS_TIME), "--out", str(out)],
        capture_output=True, text=True, timeout=120, check=True)
    assert f"output folder: {out}" in done.stdout
    assert "real-time factor" in done.stdout
    assert "100%" in done.stderr  # the progress bar ran to the end
    rows = np.loadtxt(out / "mass_loss.csv", delimiter=",", skiprows=1)
    header = (out / "mass_loss.csv").read_text().splitlines()[0].split(",")
    assert header == ["time"] + rig_scenarios.COLUMNS
    assert "nde.rz" in header and "s11.ry" in header and "amb_nde.i_y" in header
    assert rows.shape == (3000, 1 + len(rig_scenarios.COLUMNS))
    assert rows[-1, 0] == pytest.approx(DURATION)
    for name in ("displacement.png", "orbits.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name


def test_the_main_job_runner_gives_libcosims_numbers(pd_run):
    native = rig_scenarios.run_mass_loss_native(rig_scenarios.DEFAULT_SYSTEM, OMEGA, DURATION, MASS_LOSS_TIME, progress=False)
    assert native.runner == "rotorfmu simulate" and pd_run.runner == "libcosim"
    np.testing.assert_array_equal(native.time, pd_run.time)
    agree, line = rig_scenarios.compare_runs(native, pd_run)
    assert agree, line
    assert np.abs(pd_run.values).max() > 1e-5  # the mass loss moved the rotor: not a comparison of zeros


def test_the_main_job_runner_gives_libcosims_numbers_in_contact():
    """The 10-fold mass loss that throws node 15 into its auxiliary bearing (the contact stepper
    inside the rotor FMU: sub-steps, the Keogh-Cole Newton solve), through both runners."""
    experiment = (rig_scenarios.DEFAULT_SYSTEM, OMEGA, DURATION, MASS_LOSS_TIME, 10 * rig_scenarios.MASS_LOSS_KG_M)
    native = rig_scenarios.run_mass_loss_native(*experiment, progress=False)
    reference = rig_scenarios.run_mass_loss(*experiment, progress=False)
    assert (reference.contact_force > 0).sum() > 100
    agree, line = rig_scenarios.compare_runs(native, reference)
    assert agree, line
    np.testing.assert_allclose(native.contact_force, reference.contact_force, rtol=0, atol=1e-12 * reference.contact_force.max())


def test_the_main_job_runner_reports_a_run_that_fails_like_libcosim():
    """The soft H-infinity design of the first reading (inner sensors only, stable only near its
    151 rad/s) at 314 rad/s: the non-driven-end magnet refuses a step at its air gap
    (fmi2Discard). The Rust runner stops with an error, and the main job runs the experiment again
    in libcosim, whose report names the step."""
    ssp = rig_scenarios.SSP_DIR / "rig_hinf_soft_static.ssp"
    run = rig_scenarios.run_mass_loss_native(ssp, 314.0, 0.3, MASS_LOSS_TIME, progress=False)
    assert run.status == "unstable" and "failed" in run.reason, run.reason
    assert run.runner == "libcosim"


def test_the_main_job_cross_checks_with_libcosim_on_request(tmp_path):
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "rig_scenarios.py"), "--duration", str(DURATION), "--mass-loss-time", str(MASS_LOSS_TIME),
         "--out", str(tmp_path), "--no-progress", "--check-libcosim"],
        capture_output=True, text=True, timeout=120, check=True)
    assert "libcosim cross-check: agrees over 3000 steps" in done.stdout, done.stdout


def test_the_orbit_grows_after_the_mass_loss(pd_run):
    assert pd_run.status == "ok", pd_run.reason
    assert pd_run.eccentricity == pytest.approx(0.2 * 0.01 / 12.95)  # 200 g cm on the 12.95 kg disk4
    for station in ("s5", "s11", "nde"):
        # The rotor starts balanced and centred: nothing moves it before the loss.
        assert pd_run.steady_amplitude_before(station) == 0.0
        assert pd_run.steady_amplitude_after(station) > 1e-6, station
    # The overhung disk lost the mass: the non-driven end moves most.
    assert pd_run.steady_amplitude_after("nde") > pd_run.steady_amplitude_after("s11") > pd_run.steady_amplitude_after("s5")


def test_the_ssp_run_equals_the_hand_wired_loop(pd_run):
    from rotorfmu_scenarios import simulate_rig

    execution, index, refs = simulate_rig.wire_rig_by_hand("rig_pd")
    hand_wired = rig_scenarios.OpenedSystem(execution, index, refs, simulate_rig.STEP_NS * 1e-9, "pd", "hand-wired")
    reference = rig_scenarios.run_mass_loss(opened=hand_wired, omega=OMEGA, duration=DURATION, mass_loss_time=MASS_LOSS_TIME, progress=False)
    assert reference.values.shape == pd_run.values.shape
    np.testing.assert_array_equal(reference.time, pd_run.time)
    for column, name in enumerate(rig_scenarios.COLUMNS):
        scale = np.abs(reference.values[:, column]).max()
        assert scale > 0, name  # every signal moved: the comparison is not of zeros
        difference = np.abs(pd_run.values[:, column] - reference.values[:, column]).max()
        assert difference <= RELATIVE_BOUND * scale, (name, difference, scale)


def _linearity_deviation(small, large, factor):
    """Largest |large - factor * small| over every displacement and step, over large's peak."""
    columns = slice(0, len(rig_scenarios.ROTOR_OUTPUTS))
    return np.abs(large.values[:, columns] - factor * small.values[:, columns]).max() / np.abs(large.values[:, columns]).max()


def test_the_pd_response_scales_linearly_with_the_mass_loss(pd_run):
    """The closed loop is linear for small orbits: half the mass loss gives half the response. The
    bearing's differential magnet pair is odd in displacement and current, so what is left is
    cubic: the deviation from linearity falls with the square of the orbit. Measured at 125 rad/s
    (the PD loop's first resonance): 1.17e-2 of the peak for 100 -> 200 g cm (steady orbits up to
    0.36 mm at the non-driven end, 1.2 mm air gap; a cubic remainder is at most of the order of
    (0.36 / 1.2)^2 = 0.09, 3e-2 asserted), 4.8e-4 for 20 -> 40 g cm, a ratio of 0.041 = (1/5)^2."""
    def run(fraction):
        result = rig_scenarios.run_mass_loss(rig_scenarios.DEFAULT_SYSTEM, OMEGA, DURATION, MASS_LOSS_TIME,
                                             mass_loss=fraction * rig_scenarios.MASS_LOSS_KG_M, progress=False)
        assert result.status == "ok", result.reason
        return result

    half, tenth, fifth = run(0.5), run(0.1), run(0.2)
    for station in ("s5", "s11", "nde"):
        # Steady orbit radius: twice the mass loss, twice the orbit (measured: +0.15 % to +0.7 %).
        assert pd_run.steady_amplitude_after(station) / half.steady_amplitude_after(station) == pytest.approx(2.0, rel=1e-2), station
    at_thesis_size = _linearity_deviation(half, pd_run, 2.0)
    at_fifth_size = _linearity_deviation(tenth, fifth, 2.0)
    assert 0 < at_thesis_size < 3e-2
    # Cubic remainder: five times smaller orbits, 25 times smaller deviation.
    assert at_fifth_size / at_thesis_size == pytest.approx(1 / 25, rel=0.1)


def test_a_run_that_leaves_the_air_gap_is_reported_unstable_not_raised():
    # 10 times the thesis's mass loss throws the non-driven end (0.36 mm for 200 g cm) past the
    # 1.2 mm air gap in the contact-free rig (the hand-wired rig_rotor.fmu: the rig SSPs' rotor has
    # the node-15 auxiliary bearing, which catches it: next test).
    from rotorfmu_scenarios import simulate_rig

    execution, index, refs = simulate_rig.wire_rig_by_hand("rig_pd")
    contact_free = rig_scenarios.OpenedSystem(execution, index, refs, simulate_rig.STEP_NS * 1e-9, "pd", "hand-wired")
    run = rig_scenarios.run_mass_loss(opened=contact_free, omega=OMEGA, duration=DURATION, mass_loss_time=MASS_LOSS_TIME,
                                      mass_loss=10 * rig_scenarios.MASS_LOSS_KG_M, progress=False)
    assert run.status == "unstable"
    assert "air gap" in run.reason
    assert MASS_LOSS_TIME < run.time[-1] < DURATION  # it stopped where it left the gap
    assert np.abs(run.values[-1, : len(rig_scenarios.ROTOR_OUTPUTS)]).max() > rig_scenarios.AIR_GAP
    assert run.contact_force is None


def test_the_auxiliary_bearing_catches_the_non_driven_end():
    """The same 10-fold mass loss on rig_pd.ssp: node 15 runs into its 0.825 mm auxiliary bearing
    and stays there, the magnets inside their air gap. The penetration stays that of the
    Keogh-Cole law (2.17) at the forces reached (docs/CONTACT.md: 10 um at 10.6 kN, 50 um at
    75 kN; measured 11.4 kN and 0.836 mm at most): below 20 um beyond the clearance."""
    run = rig_scenarios.run_mass_loss(rig_scenarios.DEFAULT_SYSTEM, OMEGA, DURATION, MASS_LOSS_TIME,
                                      mass_loss=10 * rig_scenarios.MASS_LOSS_KG_M, progress=False)
    assert run.status == "ok", run.reason
    touching = run.contact_force > 0
    assert not touching[run.time <= MASS_LOSS_TIME].any()  # balanced: no contact before the loss
    assert touching.sum() > 100 and run.contact_force.max() > 1e3
    assert rig_scenarios.AUX_CLEARANCE < run.radius("nde").max() < rig_scenarios.AUX_CLEARANCE + 20e-6
    assert max(run.radius(s).max() for s in ("amb_de", "amb_nde")) < rig_scenarios.AIR_GAP
    assert "in contact" in rig_scenarios.summary(run)


def test_the_main_job_does_not_touch_the_auxiliary_bearing(pd_run):
    # PD at 125 rad/s, 200 g cm: the orbit (0.36 mm at node 15) stays well inside the clearance,
    # so the run equals the contact-free rig (test_the_ssp_run_equals_the_hand_wired_loop).
    assert pd_run.contact_force is not None and not (pd_run.contact_force > 0).any()
    assert pd_run.radius("nde").max() < 0.5 * rig_scenarios.AUX_CLEARANCE


def test_the_scenario_script_compares_the_three_controllers_at_both_speeds(tmp_path):
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "scenario_mass_loss.py"), "--duration", "0.2", "--mass-loss-time", "0.05",
         "--out", str(tmp_path), "--no-progress"],
        capture_output=True, text=True, timeout=180, check=True)
    assert f"output folder: {tmp_path}" in done.stdout
    import csv

    for tag in ("125", "151"):
        with open(tmp_path / f"mass_loss_{tag}.csv") as fh:
            rows = list(csv.DictReader(fh))
        assert [r["system"] for r in rows] == ["rig_pd", "rig_hinf_hard", "rig_hinf_soft", "rig_lpv"]
        for row in rows:
            assert row["status"] in ("ok", "unstable"), row
            if row["status"] == "ok":
                assert float(row["nde_steady_um"]) > 0 and float(row["nde_peak_um"]) >= float(row["nde_steady_um"])
            else:
                assert row["reason"] and row["nde_steady_um"] == ""
        assert rows[0]["status"] == "ok"  # PD is stable at both speeds
        assert (tmp_path / f"mass_loss_{tag}.png").read_bytes()[:4] == b"\x89PNG"
