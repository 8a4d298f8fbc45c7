"""The recovery map of thesis Fig. 5.11 (scripts/recovery_map.py): the convention of the
synchronous force F_r, the sweep on a local Dask cluster through scripts/sweep.py, and the
physics at the contact node 15."""

import cmath
import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
from rotorfmu_scenarios import recovery_map
from rotorfmu_scenarios import sweep

pytestmark = pytest.mark.skipif(not (ROOT / "target" / "fmu" / "rig_contact_rotor.fmu").exists(),
                                reason="run scripts/build-fmus first")

# A shortened schedule for the grid test: as the thesis's up to the ramp (contact from the base
# shake at 0.25 s; the contact mode builds up over 0.4 .. 0.6 s and is established by 0.75 s), then
# the ramp over 0.75 .. 0.85 s instead of 0.75 .. 1 s and the judgement over 1.15 .. 1.3 s instead
# of 1.5 .. 1.75 s: 0.3 s after the ramp's end instead of 0.5 s. The contact-free PD loop forgets a
# transient by a factor of about 15 per 0.25 s at 151 rad/s (the linear-response run below: ripple
# 6.5e-3 0.35 s after its ramp, 4e-4 0.6 s after), so 0.3 s leaves a few per cent of it. The same
# 12 points with the thesis's schedule give the same classes (checked when this test was written,
# docs/RECOVERY.md). The full-length map uses the thesis's schedule.
SHORT = {"t_ramp0": 0.75, "t_ramp1": 0.85, "t_eval0": 1.15, "t_eval1": 1.3}
SHORT_DURATION = 1.3


def rotating_frame_mean(rec, t0, t1):
    t = np.array(rec["t"])
    w = (np.array(rec["nde.rz"]) + 1j * np.array(rec["nde.ry"])) * np.exp(-1j * np.array(rec["phi"]))
    sel = (t >= t0) & (t < t1)
    return w[sel].mean(), np.abs(w[sel] - w[sel].mean()).max()


def test_force_convention_equals_the_rotor_fmus_unbalance():
    """F_r = m eps Omega^2 at phase 0 on disk4 (no eccentricity) must move the rotor exactly as
    the FMU's own eccentricity eps at eps_phase 0 (docs/ROTOR.md: F_z + j F_y = m eps Omega^2
    e^{j phi}): this pins `phase` to the unbalance direction with no model in between. eps =
    0.1 mm keeps the orbit (0.21 mm) clear of the auxiliary bearing, so the comparison is linear."""
    eps = 0.1e-3
    # The force acts from t = 0 like the unbalance (ramp complete before the start), no shake.
    free = {"t_ramp0": -1.0, "t_ramp1": -1.0, "t_eval0": 0.2, "t_eval1": 0.3, "shake": None}
    f_u = recovery_map.DISK4_MASS * eps * recovery_map.OMEGA ** 2
    by_eps, by_force = {}, {}
    recovery_map.simulate({"station": "nde", "amplitude": 0.0, "phase": 0.0, "eps": eps, **free}, 0.3, record=by_eps)
    recovery_map.simulate({"station": "disk4", "amplitude": f_u, "phase": 0.0, "eps": 0.0, **free}, 0.3, record=by_force)
    assert not any(by_eps["in_contact"]) and not any(by_force["in_contact"])
    a = np.array(by_eps["nde.rz"]) + 1j * np.array(by_eps["nde.ry"])
    b = np.array(by_force["nde.rz"]) + 1j * np.array(by_force["nde.ry"])
    # 1e-4: the force is held over each step at its mid-step value while the FMU integrates the
    # rotating unbalance exactly (docs/ROTOR.md); the hold's error is of order (Omega h)^2 / 24 =
    # 1.4e-5 of the force; measured 1.3e-5. Without the half-step advance of phi (an error of
    # Omega h / 2 = 0.0092 rad) the difference is 9.2e-3; a sign or quarter-turn error is O(1).
    assert np.abs(a - b).max() < 1e-4 * np.abs(a).max()
    assert np.abs(a).max() > 1e-4  # the orbit is real (0.2 mm), not a trivial zero


@pytest.mark.parametrize("station, receptance, mag_tol, phase_tol", [
    # Tolerances from what the model difference can do, not from the convention: the receptances
    # are of the continuous PD-equivalent bearings of configs/rig-pd.toml, the simulation has the
    # sampled PD controller with its derivative filter (tau = 80 us) and the master's step delays
    # (about 2 steps = 0.24 ms), which take some 800 Ns/m off the 3500 Ns/m of bearing damping.
    # H_15,15 is near the overhung mode and sensitive to it: with d = 2700 instead of 3500 Ns/m
    # rig-pd.toml gives a -0.11 rad phase and -6 % magnitude change of H_15,15, but only -0.014 rad
    # of H_15,12. Measured: H_15,15 ratio 0.992 e^-j0.152, H_15,12 1.025 e^j0.016. A convention
    # error (conjugate, sign, quarter turn) moves the phase by 1.4 rad or more at phase 0.7.
    ("nde", "H_15_15", 0.05, 0.2),
    ("amb_nde", "H_15_12", 0.05, 0.05),
])
def test_small_force_gives_the_linear_response_of_the_receptances(station, receptance, mag_tol, phase_tol):
    """A 20 N synchronous force at angle 0.7 rad on the balanced, contact-free rotor: the
    rotating-frame displacement at node 15 is H * F_r (thesis (5.8))."""
    force = 20.0 * cmath.exp(0.7j)
    rec = {}
    recovery_map.simulate({"station": station, "amplitude": abs(force), "phase": cmath.phase(force), "eps": 0.0, "shake": None,
                           "t_ramp0": 0.05, "t_ramp1": 0.15, "t_eval0": 0.8, "t_eval1": 1.0}, 1.0, record=rec)
    assert not any(rec["in_contact"])
    w, ripple = rotating_frame_mean(rec, 0.75, 1.0)
    # Steady: the rotating-frame displacement is constant (a circular forward orbit) to 0.1 %.
    assert ripple < 1e-3 * abs(w)
    ratio = w / (recovery_map.prediction()[receptance] * force)
    assert abs(abs(ratio) - 1.0) < mag_tol
    assert abs(cmath.phase(ratio)) < phase_tol


PLUGIN = """
import math
from rotorfmu_scenarios import recovery_map

SHORT = SHORT_SCHEDULE


def points(args):
    \"\"\"3 amplitudes (0.6, 1.1, 1.6 |F_d|) x 4 phases (the predicted optimum + k pi/2) at node 15.\"\"\"
    pred = recovery_map.prediction()["nde"]
    out = []
    for factor in (0.6, 1.1, 1.6):
        for k in range(4):
            out.append({"index": len(out), "station": "nde", "amplitude": factor * pred["amplitude"],
                        "phase": (pred["phase"] + k * math.pi / 2) % (2 * math.pi), **SHORT})
    return out
""".replace("SHORT_SCHEDULE", repr(SHORT))


def read_rows(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k, v in r.items():
            if k not in ("status", "station", "outcome") and v != "":
                r[k] = int(v) if k == "index" else float(v)  # float(repr(x)) == x exactly
    return rows


@pytest.fixture(scope="module")
def small_grid(tmp_path_factory):
    """The 12 points of PLUGIN with the shortened schedule, swept by scripts/sweep.py on a local
    cluster of 2 workers with recovery_map's point function as its plug-in, and the same points
    run one by one in this process."""
    tmp = tmp_path_factory.mktemp("recovery_map")
    (tmp / "recovery_map_points.py").write_text(PLUGIN)
    env = dict(os.environ, PYTHONPATH=str(tmp))  # the workers import the plug-in by name
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "sweep.py"), "--point-function", "recovery_map:recovery_point",
         "--points-function", "recovery_map_points:points", "--duration", str(SHORT_DURATION), "--workers", "2",
         "--retries", "0", "--out", str(tmp), "--no-progress"],
        capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    points = sweep.load_callable(f"{tmp / 'recovery_map_points.py'}:points")(None)
    local_rows = sweep.run_points_in_process(recovery_map.recovery_point, points, SHORT_DURATION)
    return recovery_map.prediction()["nde"], read_rows(tmp / "sweep.csv"), local_rows


def test_cluster_sweep_equals_the_same_points_in_process(small_grid):
    _, cluster_rows, local_rows = small_grid
    assert all(r["status"] == "ok" for r in cluster_rows), [r["status"] for r in cluster_rows]
    assert [r["index"] for r in cluster_rows] == list(range(12))
    # Exact: the same deterministic fixed-step code on the same FMUs in another process; the CSV
    # holds repr() of every double.
    for got, want in zip(cluster_rows, local_rows):
        assert want["status"] == "ok"
        for column in ["station", "amplitude", "phase"] + recovery_map.RESULT_COLUMNS:
            assert got[column] == want[column], (got["index"], column)


def test_node_15_force_at_the_predicted_phase_recovers_and_the_opposite_does_not(small_grid):
    pred, rows, _ = small_grid
    # Every run was in the contact mode before the ramp (the base shake did its job): in contact
    # for 40-60 % of the time over 0.5 .. 0.75 s (measured 0.50), as a bouncing mode is.
    assert all(r["contact_fraction_before_ramp"] > 0.2 for r in rows)
    by = {(round(r["amplitude"] / pred["amplitude"], 2), round((r["phase"] - pred["phase"]) % (2 * math.pi) / (math.pi / 2)) % 4): r
          for r in rows}
    # 1.1 |F_d| at the predicted phase angle(F_d) + pi: the disturbance at node 15 is cancelled
    # with 10 % to spare; the opposite phase doubles it.
    assert by[(1.1, 0)]["recovered"] == 1.0
    assert by[(1.1, 2)]["recovered"] == 0.0
    assert by[(1.6, 0)]["recovered"] == 1.0 and by[(0.6, 0)]["recovered"] == 1.0
    assert by[(1.6, 2)]["recovered"] == 0.0 and by[(0.6, 2)]["recovered"] == 0.0


def test_bad_station_is_named():
    with pytest.raises(ValueError, match="station 'x'"):
        recovery_map.simulate({"station": "x", "amplitude": 1.0, "phase": 0.0}, 1.75)
