"""The thesis scenarios (SPEC 11) at reduced length, each checked against physics it must obey:
scripts/scenario_impulse.py, scenario_lti_lpv.py, scenario_runup.py and scenario_disk_bistability.py (the mass-loss
scripts, scripts/rig_scenarios.py and scenario_mass_loss.py, are tests/test_main_job.py's).

References, independent of the FMUs:
- the PD loop's linear model (rig_scenarios.pd_loop_response): the free rotor's receptances from
  `rotorfmu frf` closed by hand with the sampled PD law, the bearing's linearised law and
  low-pass and the co-simulation's holds;
- the H-infinity designs' linear closed loops on the 40-mode model (their reports,
  docs/rig-hinf-hard.json and docs/rig-lpv-hard.json: poles at each speed);
- for the disk system the closed forms of SPEC 9 / thesis (4.11)-(4.12).
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent

from rotorfmu_scenarios import rig_scenarios
from rotorfmu_scenarios import scenario_disk_bistability as bistability
from rotorfmu_scenarios import scenario_impulse as impulse
from rotorfmu_scenarios import scenario_lti_lpv as lti_lpv
from rotorfmu_scenarios import scenario_runup as runup

SSP = rig_scenarios.SSP_DIR


# --- Impulse (thesis 3.4.1) ---

@pytest.fixture(scope="module")
def pd_impulse():
    # 0.4 s: the PD loop (d_MB = 3500 N s/m) has settled to 5 % of the peak by 0.25 s
    # (scenario_impulse.py runs 0.5 s). The linear loop has no auxiliary bearing, and the 400 N
    # pulse swings node 15 to 870 um, past its 0.825 mm clearance: so the comparison is with the
    # contact-free rig (rig_rotor.fmu, wired by hand as rig_pd.ssp wires rig_contact_rotor.fmu).
    from rotorfmu_scenarios import simulate_rig

    execution, index, refs = simulate_rig.wire_rig_by_hand("rig_pd")
    contact_free = rig_scenarios.OpenedSystem(execution, index, refs, simulate_rig.STEP_NS * 1e-9, "pd", "rig_pd (contact-free)")
    return impulse.run_impulse(None, 0.0, 0.4, 400.0, 0.015, progress=False, opened=contact_free)


def test_the_pd_impulse_on_the_ssp_touches_the_auxiliary_bearing(pd_impulse):
    """rig_pd.ssp has the node-15 bearing: the same run as the contact-free rig until the first
    contact, then the first swing stops at the ring."""
    with_bearing = impulse.run_impulse(SSP / "rig_pd.ssp", 0.0, 0.1, 400.0, 0.015, progress=False)
    assert with_bearing.status == "ok", with_bearing.reason
    touching = with_bearing.contact_force > 0
    assert touching.any() and pd_impulse.peak("nde") > rig_scenarios.AUX_CLEARANCE
    first = np.argmax(touching)
    # The same until the first contact: bit for bit while node 15 is more than 1 % off the ring,
    # then the rotor FMU sub-steps (docs/CONTACT.md) and rounding differs (measured 1e-13 of
    # the peak; bound 1e-12).
    displacements = len(rig_scenarios.ROTOR_OUTPUTS)
    for column, name in enumerate(rig_scenarios.COLUMNS):
        scale = pd_impulse.peak("nde") if column < displacements else np.abs(pd_impulse.values[:, column]).max()
        assert np.abs(with_bearing.values[:first, column] - pd_impulse.values[:first, column]).max() <= 1e-12 * scale, name
    # Held at the ring: Keogh-Cole penetration of a few um at a few kN (docs/CONTACT.md).
    assert rig_scenarios.AUX_CLEARANCE < with_bearing.peak("nde") < rig_scenarios.AUX_CLEARANCE + 20e-6


def test_the_pulse_is_added_to_the_bearing_force_for_its_steps_only():
    """libcosim's scenario bias: the rotor's amb_nde.Fz input is the bearing's force (of the
    step before, the Jacobi transfer) plus the pulse while it lasts, the force alone after."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    import tempfile

    opened = rig_scenarios.open_ssp(SSP / "rig_pd.ssp")
    ex, index, refs = opened.execution, opened.index, opened.refs
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    scenario = CosimManipulator.create_scenario_manager()
    ex.add_manipulator(manipulator=scenario)
    with tempfile.TemporaryDirectory() as folder:
        assert ex.load_scenario(manipulator=scenario, scenario_file=str(impulse._pulse_scenario(400.0, 0.002, folder)))
        previous_bearing_force = 0.0
        for k in range(40):  # 20 steps of pulse (2 ms at 0.1 ms), 20 after
            assert ex.step(step_count=1)
            rotor_input = observer.last_real_values(slave_index=index["rotor"], variable_references=[refs["rotor"]["amb_nde.Fz"]])[0]
            bearing_force = observer.last_real_values(slave_index=index["amb_nde"], variable_references=[refs["amb_nde"]["Fz"]])[0]
            expected = previous_bearing_force + (400.0 if k < 20 else 0.0)
            assert rotor_input == pytest.approx(expected, abs=1e-9), k  # exact: a sum of two doubles
            previous_bearing_force = bearing_force
        assert abs(previous_bearing_force) > 1.0  # the bearing did push back: the comparison is not of zeros


def test_pd_impulse_peak_matches_the_linear_loop_and_decays(pd_impulse):
    assert pd_impulse.status == "ok", pd_impulse.reason
    linear = impulse.linear_pd_impulse(pd_impulse.time, 400.0, 0.015, impulse.REPORTED_STATIONS)
    for station in impulse.REPORTED_STATIONS:
        simulated = np.abs(pd_impulse.column(f"{station}.rz")).max()
        reference = np.abs(linear[station]).max()
        # 3 %: measured 1.0 % (amb_nde) and 0.9 % (nde) at 400 N; what is left is the bearing's
        # cubic nonlinearity at a third of the air gap and the holds treated as pure delays.
        assert simulated == pytest.approx(reference, rel=0.03), station
        # The same instant: the first swing is the same motion, not merely the same size.
        assert abs(pd_impulse.peak_time(station) - float(pd_impulse.time[np.argmax(np.abs(linear[station]))])) < 1e-3, station
        # Decays: below 5 % of the peak over the last 10 % of the 0.4 s run, as the linear loop
        # does (its tail, measured: 1.6 % against the simulation's 2.0 %; 1 % of the peak allowed).
        assert pd_impulse.residual(station) < impulse.SETTLED_FRACTION, station
        tail = pd_impulse.time > pd_impulse.time[-1] - 0.1 * pd_impulse.duration
        linear_tail = np.abs(linear[station])[tail].max() / reference
        assert abs(pd_impulse.residual(station) - linear_tail) < 0.01, station
    assert pd_impulse.verdict == "settled"
    # The non-driven end (overhung disk4) swings more than the magnet that pushed it.
    assert pd_impulse.peak("nde") > pd_impulse.peak("amb_nde")


def test_first_reading_designs_at_rest_do_not_settle_and_do_at_their_design_speed(pd_impulse):
    """The LTI H-infinity designs of the first reading (inner sensors only, static W_yi) at
    151 rad/s are unstable at rest on the linear 40-mode model (docs/CONTROL.md: stable only
    within 111-193 / 127-179 rad/s): after the pulse their loops
    grow until a step fails or the bearing's limits hold a limit cycle. At 151 rad/s both take
    the pulse with a smaller first swing than PD (thesis 3.4.1: the hard controller's peak is
    15-20 % below PD's)."""
    for name in ("rig_hinf_hard_static", "rig_hinf_soft_static"):
        at_rest = impulse.run_impulse(SSP / f"{name}.ssp", 0.0, 0.25, 400.0, 0.015, progress=False)
        assert at_rest.verdict in ("unstable", "not settled"), name
        if at_rest.status == "ok":  # held by the current limits: the orbit is still near its peak
            assert at_rest.residual("amb_nde") > 0.5, name
        spinning = impulse.run_impulse(SSP / f"{name}.ssp", 151.0, 0.05, 400.0, 0.015, progress=False)
        assert spinning.status == "ok", (name, spinning.reason)
        for station in impulse.REPORTED_STATIONS:
            assert spinning.peak(station) < pd_impulse.peak(station), (name, station)


def test_impulse_script_writes_its_table_and_plots(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_impulse.py"), "--duration", "0.03",
                           "--out", str(tmp_path), "--no-progress"], capture_output=True, text=True, timeout=300, check=True)
    assert f"output folder: {tmp_path}" in done.stdout
    rows = (tmp_path / "impulse.csv").read_text().splitlines()
    assert len(rows) == 1 + 8  # four controllers (PD, hard and soft LTI, LPV), at rest and at 151 rad/s
    assert all(row.split(",")[4] in ("settled", "not settled", "unstable") for row in rows[1:])
    for name in ("impulse_rest.png", "impulse_151.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


# --- LTI against LPV (thesis 3.6.3, Fig. 3.25) ---

LTI_LPV_DURATION = 0.4  # scenario_lti_lpv.py runs 1 s; the LTI loop at 314 rad/s is stopped at 0.19 s


@pytest.fixture(scope="module")
def lti_lpv_runs():
    """{(label, speed): run}: 1000 N for 1 ms at disk4, the hard LTI (151 rad/s) and LPV designs
    at 151 and 314 rad/s (every speed input held: rotor and, in rig_lpv, the controller)."""
    return {(label, speed): lti_lpv.run_pulse(SSP / f"{system}.ssp", speed, LTI_LPV_DURATION, label=label, progress=False)
            for speed in (151.0, 314.0) for label, system in lti_lpv.CONTROLLERS.items()}


def test_the_lti_design_diverges_at_314_rad_s_like_its_linear_model(lti_lpv_runs):
    """Thesis: "The system became unstable although the initial response is almost identical."
    The linear loop on the 40-mode model has a pole at +16.0 + 925.2j 1/s at 314 rad/s (its
    sampled form at the controller's 8192 Hz: +23.6 1/s); the co-simulated loop must grow at
    that rate and frequency until the auxiliary bearing and the magnet's air gap stop it."""
    run, at_design = lti_lpv_runs[("LTI", 314.0)], lti_lpv_runs[("LTI", 151.0)]
    status, reason = run.verdict
    assert status == "unstable" and run.status == "unstable", reason
    assert run.time[-1] < LTI_LPV_DURATION  # stopped (measured: a failed amb step at 0.1905 s)
    # Node 15 hit its ring before the stop (measured: first contact at 0.1818 s).
    assert (run.contact_force > 0).any() and run.time[np.argmax(run.contact_force > 0)] < run.time[-1]
    max_re, sampled = lti_lpv.linear_model("rig_hinf_hard_static", 314.0)
    assert max_re == pytest.approx(16.0, abs=0.05) and sampled == pytest.approx(23.6, abs=0.1)
    # The envelope at the magnet, where the growing mode dominates first, before the first
    # contact: measured +24.9 1/s, 5 % above the sampled loop's rate (the co-simulation adds the
    # 0.1 ms holds, 1.5 steps on the control path: 8 degrees at 147 Hz, and the bearing is
    # nonlinear at up to half its air gap). Bound: between the continuous model's rate and 25 %
    # above the sampled one; a loop that merely rang would have a rate <= 0.
    growth = run.growth_rate("amb_nde")
    assert max_re <= growth <= 1.25 * sampled, growth
    # The growing oscillation is the linear model's unstable pole: 925.2 rad/s (147.3 Hz). The
    # spectrum of the orbit (rz + j ry) over 0.09 s before the first contact (measured
    # 924.2 rad/s; the FFT's zero-padded peak of a growing oscillation in 0.09 s, 2 %).
    window = (run.time > 0.09) & (run.time < 0.18)
    orbit = run.column("amb_nde.rz")[window] + 1j * run.column("amb_nde.ry")[window]
    n = 1 << 16
    frequency = np.fft.fftfreq(n, run.time[1] - run.time[0])[np.argmax(np.abs(np.fft.fft(orbit * np.hanning(len(orbit)), n)))]
    assert abs(2 * np.pi * frequency) == pytest.approx(925.19, rel=0.02)
    # The initial response is that of the design speed: first swings within 2 % (measured 0.02 %
    # at nde and disk4, 0.7 % at the magnet; the unstable mode has grown by e^(24.9 x 0.012) =
    # 1.3 from its small start by the first peak).
    for station in lti_lpv.REPORTED_STATIONS:
        assert run.first_swing_peak(station) == pytest.approx(at_design.first_swing_peak(station), rel=0.02), station


def test_the_lpv_design_decays_at_both_speeds_well_inside_the_clearances(lti_lpv_runs):
    """Thesis: "The gain-scheduled controller performs equally well at both speeds." Its linear
    loop is stable at every speed of [0, 628] rad/s (slowest pole -2.23 1/s at 151, -2.48 at 314)."""
    for speed in (151.0, 314.0):
        run = lti_lpv_runs[("LPV", speed)]
        status, reason = run.verdict
        assert run.status == "ok" and status == "stable", (speed, reason)
        assert not (run.contact_force > 0).any(), speed  # node 15 never touches its ring
        # The first swing is the largest: 0.50 of node 15's clearance and 0.11 of the magnet's
        # air gap (measured); bounds with a fifth of margin.
        assert run.peak("nde") < 0.6 * rig_scenarios.AUX_CLEARANCE, speed
        assert run.peak("amb_nde") < 0.13 * rig_scenarios.AIR_GAP, speed
        for station in lti_lpv.REPORTED_STATIONS:
            # Decaying over the second half (measured -1.5 to -4.7 1/s) ...
            assert run.growth_rate(station) < 0, (speed, station)
            # ... to below half of the first swing over the last 10 % of the run (measured 0.11
            # to 0.35). An orbit decaying at the linear loop's slowest rate from the first swing
            # at 12 ms would be at e^(-2.23 x 0.35) = 0.46 there.
            assert run.residual(station) < 0.5, (speed, station)
    # Equally well: the first swings at the two speeds within 2 % (measured 0.01 % at nde and
    # disk4, 0.5 % at the magnet; the schedule moves only the gyroscopic part).
    for station in lti_lpv.REPORTED_STATIONS:
        assert lti_lpv_runs[("LPV", 314.0)].first_swing_peak(station) == pytest.approx(
            lti_lpv_runs[("LPV", 151.0)].first_swing_peak(station), rel=0.02), station


def test_lti_and_lpv_take_the_pulse_alike_at_the_design_speed(lti_lpv_runs):
    """Thesis 3.6.3 (Fig. 3.24 at 125 rad/s, and Fig. 3.25's 151 rad/s panel): "The time response
    characteristics of the LTI and LPV H-infinity controllers are similar." First swings within
    15 % at each NDE station: measured LPV above LTI by 8.7 % at the magnet, 2.7 % at node 15,
    2.3 % at disk4. The bound tells the two hard designs apart from the other controllers: with
    the same pulse at 151 rad/s the soft H-infinity design's disk4 peak is 18 % above the hard
    LTI's and PD's 31 % (measured for this bound)."""
    lti, lpv = lti_lpv_runs[("LTI", 151.0)], lti_lpv_runs[("LPV", 151.0)]
    assert lti.status == "ok" and not (lti.contact_force > 0).any(), lti.reason
    for station in lti_lpv.REPORTED_STATIONS:
        ratio = lpv.first_swing_peak(station) / lti.first_swing_peak(station)
        assert 1 / 1.15 < ratio < 1.15, (station, ratio)
        # The same first swing in time too (within 1 ms of each other; measured 0.1-0.5 ms).
        assert abs(lpv.peak_time(station) - lti.peak_time(station)) < 1e-3, station


def test_lti_lpv_script_writes_its_table_and_plots(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_lti_lpv.py"), "--duration", "0.25",
                           "--out", str(tmp_path), "--no-progress"], capture_output=True, text=True, timeout=300, check=True)
    assert f"output folder: {tmp_path}" in done.stdout
    import csv

    with open(tmp_path / "lti_lpv.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["controller"], float(r["omega_rad_s"])) for r in rows] == [("LTI", 151.0), ("LPV", 151.0), ("LTI", 314.0), ("LPV", 314.0)]
    assert [r["status"] for r in rows] == ["stable", "stable", "unstable", "stable"]
    assert float(rows[2]["nde_first_contact_s"]) < 0.25 and float(rows[2]["linear_max_re_per_s"]) > 0
    for name in ("lti_lpv.png", "lti_lpv_stations.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


# --- Run-up (thesis 3.4.3) ---

def test_pd_runup_follows_the_linear_synchronous_response():
    # 16 -> 28 Hz in 6 s (2 Hz/s) around the PD loop's resonance at 20 Hz, with a quarter of the
    # thesis's 200 g cm so that the bearing's cubic term (+1.4 % at the peak with the full
    # unbalance) stays out of a comparison with the linear loop.
    unbalance = runup.UNBALANCE_KG_M / 4
    run = runup.run_runup(start_hz=16.0, stop_hz=28.0, duration=6.0, unbalance=unbalance, progress=False)
    assert run.status == "ok", run.reason
    speeds = runup.grid(16.0, 28.0, 1.0)
    linear = runup.linear_amplitudes(speeds, unbalance=unbalance)
    for station in runup.REPORTED_STATIONS:
        simulated = run.amplitude(station, speeds)
        # 6 %: measured at most 4.7 % here (3.7 % at 1 Hz/s: part of it is the ramp); the
        # linear loop treats the 10 kHz holds and the 8192 Hz sampling as delays.
        np.testing.assert_allclose(simulated, linear[station], rtol=0.06, err_msg=station)
        simulated_speed, simulated_peak = runup.simulated_peak(run, station)
        linear_speed, linear_peak = runup.peak(speeds, linear[station])
        # The critical speed: within 2 rad/s (measured 0.8-1.3 rad/s at 1 Hz/s; the parabola
        # through a 1 Hz grid and the ramp's lag of about 0.3 Hz at 2 Hz/s).
        assert abs(simulated_speed - linear_speed) * 2 * math.pi < 2.0, station
        assert simulated_peak == pytest.approx(linear_peak, rel=0.06), station
    # The PD resonance lies between 120 and 135 rad/s (the loop's first bending mode, 125 rad/s;
    # the thesis measured its PD maximum at 120-130 rad/s: docs/SCENARIOS.md).
    assert 120 < runup.peak(speeds, linear["nde"])[0] * 2 * math.pi < 135


def test_lpv_runup_is_stable_over_the_whole_range_and_follows_its_linear_loop():
    # The gain-scheduled design (thesis 3.7.2), its controller scheduled on the ramp's speed at
    # every step, over the whole 2-30 Hz range at 4 Hz/s: four times the scenario's rate, a harder
    # test of a time-varying speed (certified on the linear 18-mode design model by a common
    # Lyapunov matrix, docs/CONTROL.md; here the nonlinear co-simulation). A tenth of the 200 g cm: with the full unbalance the run reaches the auxiliary
    # bearing at 22.7 Hz and the air gap at 23.3 Hz, on the loop's 25 Hz bending pair (decay
    # -2.2 1/s; docs/SCENARIOS.md), which the co-simulation and the linear loop agree on.
    unbalance = runup.UNBALANCE_KG_M / 10
    run = runup.run_runup(SSP / "rig_lpv.ssp", start_hz=2.0, stop_hz=30.0, duration=7.0, unbalance=unbalance, progress=False)
    assert run.status == "ok", run.reason
    assert run.speed[-1] > 2 * math.pi * 29.9
    assert not (run.contact_force > 0).any()
    # Bounded: at most 0.4 of the clearance at node 15 (measured 0.28 at 2 Hz/s) and 0.05 of the air gap at the magnet.
    assert run.radius("nde").max() < 0.4 * rig_scenarios.AUX_CLEARANCE
    assert run.radius("amb_nde").max() < 0.05 * rig_scenarios.AIR_GAP
    # Away from the bending pair's resonance (22-28 Hz: its 0.45 s decay time is not short against
    # the ramp) the orbit is the linear loop's synchronous response with the LPV law at each speed.
    # Measured at 1 Hz/s (the scenario): within 0.5 % from 3 to 20.5 Hz and from 27.5 Hz up, 2.3 %
    # at 22 Hz (the PD run-up: 0.4 % below 12 Hz, 6 % at its resonance). At 4 Hz/s the ramp's lag
    # and, at 4 Hz, the start-up transient add to it: measured 1.7 % at 4 Hz, 1.2 % at 19 Hz, below
    # 0.8 % between; bound 3 %.
    speeds = np.array([4.0, 7.0, 10.0, 13.0, 16.0, 19.0])
    linear = runup.system_linear_amplitudes("rig_lpv", speeds, unbalance)
    for station in runup.REPORTED_STATIONS:
        np.testing.assert_allclose(run.amplitude(station, speeds), linear[station], rtol=0.03, err_msg=station)


def test_first_reading_lti_runup_leaves_the_air_gap_outside_its_stable_band():
    # The hard LTI design of the first reading for 151 rad/s is stable on the linear 40-mode model
    # only in 111-193 rad/s (stability_onset in docs/rig-hinf-hard-static.json). From 2 Hz (the
    # thesis's start) it leaves the air gap within a second, far below the band's lower edge.
    import json

    band = json.loads((ROOT / "docs" / "rig-hinf-hard-static.json").read_text())["stability_onset"]
    low, high = band["below_design_speed_rad_s"], band["above_design_speed_rad_s"]
    from_rest = runup.run_runup(SSP / "rig_hinf_hard_static.ssp", start_hz=2.0, stop_hz=30.0, duration=28.0, progress=False)
    assert from_rest.status == "unstable" and from_rest.time[-1] < 2.0
    assert from_rest.speed[-1] < low
    # From inside the band (28 Hz = 176 rad/s) up through its upper edge at 2 Hz/s, with 2 g cm
    # (the 25 Hz pair, almost undamped at 151 rad/s, makes 20 g cm reach the auxiliary bearing
    # on the way through its resonance from 20 Hz): it runs past the linear model's onset, then
    # the growing oscillation at the bending pair's frequency, not the synchronous one, takes the
    # rotor to its auxiliary bearing and the air gap (measured: stopped at 249 rad/s, 25 Hz).
    run = runup.run_runup(SSP / "rig_hinf_hard_static.ssp", start_hz=28.0, stop_hz=40.0, duration=6.0, unbalance=2e-5, progress=False)
    assert run.status == "unstable", "the LTI design stayed stable up to 40 Hz"
    assert high < run.speed[-1] < 2 * math.pi * 40
    touching = run.contact_force > 0
    assert not touching[run.speed < high].any()
    first = int(np.argmax(touching)) if touching.any() else len(run.time)
    window = slice(max(0, first - 8000), first)  # 0.8 s before the first contact (or the stop)
    signal = run.values[window, rig_scenarios.COLUMNS.index("amb_nde.rz")]
    spectrum = np.abs(np.fft.rfft((signal - signal.mean()) * np.hanning(len(signal))))
    freqs = np.fft.rfftfreq(len(signal), run.time[1] - run.time[0])
    dominant = freqs[np.argmax(spectrum[3:]) + 3]
    # The least damped closed-loop pair of the design: -0.60 +- 156.5j 1/s (24.9 Hz) at 151 rad/s
    # (docs/CONTROL.md); +-2 Hz for its drift with speed and the 1.25 Hz resolution of 0.8 s.
    assert 22.9 < dominant < 26.9, dominant
    assert run.speed[first - 1] / (2 * math.pi) > dominant + 8  # far from the synchronous frequency


def test_the_general_sampled_law_loop_is_the_pd_loop_for_the_pd_law():
    """law_loop_response with the PD description's sampled law (rig_scenarios.sampled_law, the
    backward-Euler filter as a 4 x 4 state space, both planes and both bearings closed at once)
    reproduces pd_loop_response's scalar forward receptance, and the orbit is the circle p_y =
    -j p_z (an isotropic law): to rounding (measured 1e-15; bound 1e-11 of the response)."""
    law = rig_scenarios.sampled_law(rig_scenarios._read_toml(rig_scenarios.PD_DESCRIPTION), 130.0)
    freqs = np.array([5.0, 77.5, 150.0])  # an even grid (`rotorfmu frf`)
    for speed in (60.0, 130.0):
        general = rig_scenarios.law_loop_response(freqs, speed, "disk4", ["s11", "nde"], law)
        scalar = rig_scenarios.pd_loop_response(freqs, speed, "disk4", ["s11", "nde"])
        for station in ("s11", "nde"):
            p_z, p_y = general[station]
            np.testing.assert_allclose(p_z, scalar[station], rtol=1e-11, err_msg=station)
            np.testing.assert_allclose(p_y, -1j * scalar[station], rtol=1e-11, err_msg=station)
            np.testing.assert_allclose(rig_scenarios.mean_orbit_radius(p_z, p_y), np.abs(scalar[station]), rtol=1e-11)


def test_the_lpv_law_is_its_vertex_at_the_vertex_speeds_and_their_combination_between():
    """sampled_law of the LPV description packed in rig_lpv.ssp: at 0 and 628 rad/s the zero-order
    hold of that vertex (Phi = e^{A T_s}, checked against the series sum_k (A T)^k / k! to 1e-12);
    halfway the mean of the two (3.41), clamped beyond the range."""
    _, description = rig_scenarios.controller_description_in_ssp(SSP / "rig_lpv.ssp")
    vertices = description["model"]["lpv"]["vertices"]
    period = 1.0 / description["model"]["sample_rate"]
    low, high = rig_scenarios.sampled_law(description, 0.0), rig_scenarios.sampled_law(description, 628.0)
    a = np.array(vertices[0]["A"]) * period
    series, term = np.eye(len(a)), np.eye(len(a))
    for k in range(1, 30):
        term = term @ a / k
        series = series + term
    np.testing.assert_allclose(low.phi, series, atol=1e-12 * np.abs(series).max())
    np.testing.assert_array_equal(low.c, np.array(vertices[0]["C"]))
    np.testing.assert_array_equal(high.d, np.array(vertices[1]["D"]))
    middle = rig_scenarios.sampled_law(description, 314.0)
    for name in ("phi", "gamma", "c", "d"):
        np.testing.assert_allclose(getattr(middle, name), 0.5 * (getattr(low, name) + getattr(high, name)), rtol=0, atol=1e-12 *
                                   np.abs(getattr(low, name)).max())
    np.testing.assert_array_equal(rig_scenarios.sampled_law(description, 700.0).phi, high.phi)


def test_runup_script_writes_its_table_and_plot(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_runup.py"), "--start-hz", "20", "--stop-hz", "22",
                           "--duration", "0.5", "--grid-hz", "1", "--out", str(tmp_path), "--no-progress"],
                          capture_output=True, text=True, timeout=300, check=True)
    assert "peak" in done.stdout
    header = (tmp_path / "runup.csv").read_text().splitlines()[0]
    assert "nde_sim_um" in header and "nde_linear_um" in header
    assert (tmp_path / "runup.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_runup_script_runs_several_systems_into_one_table(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_runup.py"), "--systems", "rig_pd,rig_lpv",
                           "--start-hz", "20", "--stop-hz", "22", "--duration", "0.5", "--grid-hz", "1", "--unbalance-gcm", "20",
                           "--out", str(tmp_path), "--no-progress"], capture_output=True, text=True, timeout=300, check=True)
    assert "rig_pd:" in done.stdout and "rig_lpv:" in done.stdout
    lines = (tmp_path / "runup.csv").read_text().splitlines()
    assert lines[0].startswith("system,speed_hz") and {line.split(",")[0] for line in lines[1:]} == {"rig_pd", "rig_lpv"}
    assert (tmp_path / "runup.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- Disk system bistability (thesis 4.4) ---

@pytest.fixture(scope="module")
def bistable():
    # The full 16 s ramp; a 0.25 ms step still has two or more points inside each ~0.6 ms impact.
    return bistability.run_bistability(180.0, 0.4e-3, 16.0, 2.5e-4)


def test_contact_free_orbit_is_the_closed_form(bistable):
    assert bistable.status == "ok", bistable.reason
    eps_c = bistability.contact_threshold(180.0)
    assert eps_c == pytest.approx(0.3305e-3, rel=1e-3)  # SPEC 9 / docs/CONTACT.md
    rate = bistable.eps_max / (bistable.duration / 2)
    eps_at_output = bistable.eps + rate * bistable.step / 2  # eps is held at the step's midpoint
    free = bistable.up & (bistable.time > 1.0) & (bistable.eps < 0.95 * eps_c)  # the start transient decays as e^{-14 t}
    assert not bistable.in_contact[free].any()
    ramp = bistability.contact_free_radius(eps_at_output[free], 180.0, rate)
    # The ramp's exact particular solution: measured 4e-7 (at a 0.1 ms step); 1e-5 allows for the
    # transient's remainder e^{-14} and the staircase of eps.
    np.testing.assert_allclose(bistable.radius[free], ramp, rtol=1e-5)
    # The synchronous steady state |F_d| / |K_w| itself, to the ramp's lag: measured 0.27 % for eps > 0.15 mm.
    late = free & (bistable.eps > 0.15e-3)
    np.testing.assert_allclose(bistable.radius[late], bistability.contact_free_radius(eps_at_output[late], 180.0), rtol=0.005)


def test_contact_starts_at_the_threshold_and_persists_below_it(bistable):
    eps_c = bistability.contact_threshold(180.0)
    first, last = bistable.first_contact(), bistable.last_contact()
    # Up: contact once |F_d| exceeds s_c |K_w|, late only by the ramp's lag (measured +0.12 %).
    assert eps_c < first < 1.005 * eps_c
    # Down: hysteresis. Contact persists well below eps_c (thesis 4.4: "almost until the minimum
    # unbalance for stable contact modes", eps = 0.133 mm = 0.40 eps_c); measured 0.1258 mm.
    assert last < 0.6 * eps_c
    assert last == pytest.approx(bistability.THESIS_MIN_CONTACT_ECCENTRICITY, rel=0.10)
    # Free again at the end: the orbit is back on the closed form.
    end = bistable.time > bistable.duration - 1.0
    assert not bistable.in_contact[end].any()


def test_bistability_script_writes_its_table_and_plot(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_disk_bistability.py"), "--duration", "2",
                           "--step", "1e-3", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300, check=True)
    assert "eps_c = " in done.stdout
    assert (tmp_path / "bistability.csv").read_text().splitlines()[0] == "time,eps_m,radius_m,Fr_N,in_contact"
    assert (tmp_path / "bistability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- Contact recovery (thesis 5.2-5.3) and the recovery map (Fig. 5.11): the scripts' command lines ---

def test_scenario_recovery_script_writes_csv_and_png_at_reduced_duration():
    # 1.2 s: the disk's base shake at 0.5 s and detection start; the full runs (7 s) and their
    # physics are tests/test_recovery.py's.
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "scenario_recovery.py"), "--duration", "1.2", "--only", "disk180-known"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "disk180-known" in done.stdout
    out = ROOT / "target" / "recovery"
    rows = (out / "disk180-known.csv").read_text().splitlines()
    assert rows[0].startswith("t,") and len(rows) > 1000
    # The shake at 0.5 s reaches the bearing within the reduced run.
    header = rows[0].split(",")
    data = np.loadtxt(out / "disk180-known.csv", delimiter=",", skiprows=1)
    radius = np.hypot(data[:, header.index("aux.rz")], data[:, header.index("aux.ry")])
    assert radius.max() > 0.8e-3
    assert (out / "disk180-known.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_recovery_map_script_runs_a_small_grid(tmp_path):
    # Two phases at the predicted amplitude at node 15 (--grid 1 2), thesis timing (1.75 s per
    # point); the map's physics are tests/test_recovery_map.py's.
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "recovery_map.py"), "--grid", "1", "2", "--stations", "nde",
                           "--workers", "1", "--out", str(tmp_path), "--no-progress"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    rows = (tmp_path / "recovery_map.csv").read_text().splitlines()
    assert len(rows) == 1 + 2
    assert (tmp_path / "recovery_map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- The eight-signal H-infinity designs in the thesis's experiments (thesis 3.4; docs/SCENARIOS.md) ---
#
# rig_hinf_{hard,soft}_0 (0 rad/s) and rig_hinf_{hard,soft} (151 rad/s): all four sensor planes,
# disturbances at the AMBs and the disks, first-order W_yi and W_a (docs/CONTROL.md). The loops
# are the exported FMUs in libcosim, with the nonlinear bearings and the node-15 auxiliary bearing.

def test_hinf_impulse_at_rest_beats_pd_as_in_the_thesis():
    """Thesis 3.4.1, 400 N for 15 ms at the non-driven-end magnet, rotor at rest: the hard design's
    peak at the magnet "15-20 % smaller than with PD control" and "the settling time is reduced by
    a factor of four"; the soft design's peak "slightly larger" than PD's (measured: hard 385 um
    against PD's 486 um, -21 %, settling 0.060 s against 0.218 s; soft 568 um, +17 %)."""
    runs = {name: impulse.run_impulse(SSP / f"{name}.ssp", 0.0, 0.4, 400.0, 0.015, progress=False)
            for name in ("rig_pd", "rig_hinf_hard_0", "rig_hinf_soft_0")}
    for name, run in runs.items():
        assert run.status == "ok" and run.verdict == "settled", (name, run.reason)
    pd, hard, soft = runs["rig_pd"], runs["rig_hinf_hard_0"], runs["rig_hinf_soft_0"]
    reduction = 1 - hard.peak("amb_nde") / pd.peak("amb_nde")
    assert 0.10 <= reduction <= 0.25, reduction  # the accepted band around the thesis's 15-20 %
    assert pd.settling_time("amb_nde") >= 3 * hard.settling_time("amb_nde")
    assert soft.peak("amb_nde") > pd.peak("amb_nde")  # "slightly larger due to the softness"
    assert soft.settling_time("amb_nde") < pd.settling_time("amb_nde")


@pytest.fixture(scope="module")
def hinf_mass_loss():
    """{(system, speed): run}: 200 g cm lost at disk4 at 0.5 s, 1.5 s simulated."""
    return {(name, omega): rig_scenarios.run_mass_loss(SSP / f"{name}.ssp", omega, 1.5, 0.5, progress=False)
            for name in ("rig_pd", "rig_hinf_hard", "rig_hinf_soft") for omega in (125.0, 151.0)}


def test_hinf_mass_loss_at_125_rad_s_leaves_half_the_pd_orbit(hinf_mass_loss):
    """Thesis 3.4.2 at 125 rad/s: "the displacements with PD control are indeed much larger than
    with H-infinity control" (measured, steady orbits at s5 / s11 / nde: PD 155 / 203 / 376 um,
    hard 29 / 52 / 140 um, soft 11 / 42 / 164 um)."""
    pd = hinf_mass_loss[("rig_pd", 125.0)]
    for name in ("rig_hinf_hard", "rig_hinf_soft"):
        run = hinf_mass_loss[(name, 125.0)]
        assert run.status == "ok", (name, run.reason)
        for station in ("s5", "s11", "nde"):
            assert pd.steady_amplitude_after(station) >= 2 * run.steady_amplitude_after(station), (name, station)


def test_hinf_mass_loss_at_151_rad_s_has_the_thesis_overshoots(hinf_mass_loss):
    """Thesis 3.4.2 at 151 rad/s: similar steady orbits, an overshoot of "roughly 25 %" under PD
    against "nearly 0 %" (hard) and "less than 10 %" (soft), and no contact (measured overshoots
    at s5 / s11 / nde: PD 68 / 24 / 2 %, hard 4 / 2.5 / 1 %, soft 7 / 4 / 1 %)."""
    pd = hinf_mass_loss[("rig_pd", 151.0)]
    assert 0.15 <= pd.overshoot("s11") <= 0.35, pd.overshoot("s11")
    for name, limit in (("rig_hinf_hard", 0.05), ("rig_hinf_soft", 0.10)):
        run = hinf_mass_loss[(name, 151.0)]
        assert run.status == "ok", (name, run.reason)
        for station in ("s5", "s11", "nde"):
            assert run.overshoot(station) <= limit, (name, station, run.overshoot(station))
        assert not (run.contact_force > 0).any(), name


def test_hinf_runup_with_200_gcm_is_stable_and_follows_its_linear_loop():
    """Thesis 3.4.3: the 151 rad/s designs "proved to be stable at all rotational speeds reached"
    in the 2-30 Hz run-up with 200 g cm at the non-driven-end disk. Both stay off the auxiliary
    bearing and follow their linear synchronous response (the sampled law closed by hand,
    rig_scenarios.law_loop_response) within 3 % (measured 1.0-1.6 %; the nonlinear bearings at a
    quarter of the air gap)."""
    speeds = np.array([4.0, 10.0, 16.0, 22.0, 27.0, 29.0])
    for name in ("rig_hinf_hard", "rig_hinf_soft"):
        # 2 Hz/s (14 s; the scenario runs 1 Hz/s): slow against the
        # loops' decay near the 27-29 Hz resonance (damping ratio above 0.1, time constant 0.06 s).
        run = runup.run_runup(SSP / f"{name}.ssp", start_hz=2.0, stop_hz=30.0, duration=14.0, progress=False)
        assert run.status == "ok", (name, run.reason)
        assert run.speed[-1] > 2 * math.pi * 29.9
        assert not (run.contact_force > 0).any(), name
        linear = runup.system_linear_amplitudes(name, speeds, runup.UNBALANCE_KG_M)
        for station in runup.REPORTED_STATIONS:
            np.testing.assert_allclose(run.amplitude(station, speeds), linear[station], rtol=0.03, err_msg=f"{name} {station}")


def test_eight_signal_lpv_designs_in_the_impulse_at_rest_and_the_runup():
    """Thesis 3.7.1-3.7.2 with the eight-signal LPV designs (rig_lpv8_hard, rig_lpv8_soft; the
    controller scheduled on the speed at every step): at rest, 400 N for 15 ms at the NDE magnet,
    the hard LPV loop's peak below PD's and its settling faster ("superior disturbance
    rejection", "the settling time is always lower for the robust controllers"; measured 380 um,
    0.061 s against PD's 486 um, 0.218 s); the 2-30 Hz run-up with 200 g cm stable, off the
    auxiliary bearing, with the peak at node 15 within 20 % of the LTI hard design's (measured
    290 against 299 um: "only a small difference between the hard LPV and LTI controllers")."""
    pd = impulse.run_impulse(SSP / "rig_pd.ssp", 0.0, 0.4, 400.0, 0.015, progress=False)
    hard = impulse.run_impulse(SSP / "rig_lpv8_hard.ssp", 0.0, 0.4, 400.0, 0.015, progress=False)
    assert hard.status == "ok" and hard.verdict == "settled", hard.reason
    assert hard.peak("amb_nde") < pd.peak("amb_nde")
    assert hard.settling_time("amb_nde") < pd.settling_time("amb_nde")
    peaks = {}
    for name in ("rig_lpv8_hard", "rig_hinf_hard"):
        run = runup.run_runup(SSP / f"{name}.ssp", start_hz=2.0, stop_hz=30.0, duration=14.0, progress=False)
        assert run.status == "ok", (name, run.reason)
        assert run.speed[-1] > 2 * math.pi * 29.9
        assert not (run.contact_force > 0).any(), name
        peaks[name] = run.radius("nde").max()
    assert abs(peaks["rig_lpv8_hard"] / peaks["rig_hinf_hard"] - 1) <= 0.2, peaks
