"""Contact recovery end to end (SPEC.md sections 10, 11; thesis 5.1.2, 5.2.4, Figure 5.10): the
disk system's rotor FMU with its auxiliary bearing integrated (configs/disk-contact.toml) and the
recovery controller FMU (configs/disk-recovery-controller*.toml), wired by hand in fmpy
(scripts/scenario_recovery.py). Every run must end contact-free and report "recovered", except
the one with a deliberate phase error beyond the guaranteed-recovery margin (5.7), which must
report "failed" while the rotor is still in contact."""
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

from rotorfmu_scenarios import scenario_recovery as sr

CLEARANCE = 0.8e-3


def test_recovery_controller_fmu_validates(tmp_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    fmu = sr.export(sr.disk_controller_text(180), tmp_path / "c.fmu", sr.CONTROLLER_SO)
    assert validate_fmu(str(fmu)) == []
    names = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    for n in ["phi", "recovery.state", "recovery.attempts", "recovery.force", "recovery.force_phase", "recovery.contact_phase"]:
        assert n in names
    assert names["phi"].causality == "input"
    assert names["recovery.state"].variability == "discrete"


@pytest.mark.parametrize("name", ["disk180-known", "disk180-unknown", "disk300-known", "disk300-unknown"])
def test_disk_recovers_contact_free(name, tmp_path):
    speed, eps0, eps_loss, *_ = sr.SCENARIOS[name]
    rec = sr.run_scenario(name, 7.0, tmp_path)
    s = sr.summary(rec)
    assert s["contact_ever"], "the scenario must start a contact for the recovery to act"
    assert s["state"] == "recovered" and s["attempts"] == 1, s
    # Contact-free: no contact in the last 0.5 s, the orbit well inside the clearance.
    assert not s["contact_in_tail"], s
    assert s["max_r_tail"] < 0.5 * CLEARANCE, s
    # The final force cancels most of the unbalance force |F_u| = eps m Omega^2 (thesis 5.2.4:
    # "the final value of |F_r| is comparable with the total unbalance force"): the residue
    # |F_u + F_r| must be small enough for the linear orbit to fit the clearance, so |F_r| is
    # within the clearance-orbit force (0.8 mm x |k - m Omega^2 + j Omega d|) of |F_u|, and
    # it can be at most one ramp cycle (0.375 s of 25 N per 0.1 s, < 100 N) above the force at
    # which contact ended.
    f_u = (eps0 + eps_loss) * 50.0 * speed**2
    orbit_force = CLEARANCE * abs(complex(1.0e6 - 50.0 * speed**2, speed * 1400.0))
    assert abs(s["force"] - f_u) < orbit_force, (s["force"], f_u, orbit_force)


def test_disk_estimated_contact_phase_agrees_with_table_5_2(tmp_path):
    # Independent check of the rotating-frame convention and the estimate: at 300 rad/s with
    # |F_d| = 900 N (eps = 0.2 mm, F_d at angle 0) the measured contact point is psi of
    # Table 5.2 case A, -0.3362 rad. Allowance 0.1 rad: the median of one 0.25 s window of a
    # bounce whose phase wobbles (sigma ~ 0.2 rad here), and our base-shake start versus the
    # thesis's mass loss.
    rec = sr.run_scenario("disk300-known", 4.0, tmp_path)
    phi_m = sr.summary(rec)["contact_phase"]
    assert abs(phi_m - (-0.3362)) < 0.1, phi_m


def test_unknown_unbalance_phase_within_the_margin(tmp_path):
    # Unknown unbalance at 180 rad/s (|F_d| = 648 N): the recovery force phase from (5.13) with
    # psi_e = -0.36 must lie within e = arcsin(F_dmin / |F_d|) = 0.339 rad (Table 5.2 case B) of
    # the ideal angle(F_d) + pi = pi.
    rec = sr.run_scenario("disk180-unknown", 4.0, tmp_path)
    s = sr.summary(rec)
    error = math.remainder(s["force_phase"] - math.pi, 2 * math.pi)
    assert abs(error) < 0.339, s


def test_phase_error_beyond_the_margin_reports_failure(tmp_path):
    # Thesis Figure 5.10: F_d estimated 0.36 rad off (> e = 0.339 rad): |F_d + F_r| never drops
    # below F_dmin; one attempt allowed, the controller must end in "failed" (force removed),
    # and the rotor must indeed still be in contact (no false success).
    rec = sr.run_scenario("disk180-phase-error", 7.0, tmp_path)
    s = sr.summary(rec)
    assert s["state"] == "failed", s
    assert s["force"] == 0.0
    assert s["contact_in_tail"], s
    assert (rec["recovery.state"] != 4).all(), "never reported recovered"


@pytest.mark.parametrize("name", ["rig151", "rig226"])
def test_rig_recovers_through_the_node_12_bearing(name, tmp_path):
    # The flexible rig (thesis 5.3.3): PD control, eps on the non-driven-end disk, contact at
    # node 15 started by a base shake. Without recovery the contact persists (a contact
    # fraction of >20 % in the last second: the bounce mode, not a transient); with the
    # recovery force through amb_nde the run ends contact-free, "recovered" at one attempt.
    clearance = 0.825e-3
    base = sr.run_rig_scenario(name, 5.0, tmp_path, recovery=False)
    last = base["t"] > 4.0
    assert base["in_contact"][last].mean() > 0.2, "without recovery the contact must persist"
    rec = sr.run_rig_scenario(name, 5.0, tmp_path)
    s = sr.summary(rec, clearance=clearance, tail=1.0)
    assert s["state"] == "recovered" and s["attempts"] == 1, s
    assert not s["contact_in_tail"], s
    assert s["max_r_tail"] < clearance, s


def test_recovery_with_a_communication_step_that_is_not_a_multiple(tmp_path):
    # 100 us communication against 8192 Hz sampling (zero or one controller sample per step,
    # the recovery every 4th): the controller's sample clock is independent of the step, so the
    # unknown-unbalance recovery at 180 rad/s still ends contact-free at one attempt.
    rec = sr.run_scenario("disk180-unknown", 6.0, tmp_path, step=1e-4)
    s = sr.summary(rec)
    assert s["state"] == "recovered" and s["attempts"] == 1, s
    assert not s["contact_in_tail"], s
