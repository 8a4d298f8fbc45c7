"""scripts/sweep.py: a Monte-Carlo unbalance sweep of the rig's PD closed loop on a local Dask
cluster (two single-threaded worker processes), checked against the same points run one after the
other in this process, with one transient failure (retried by Dask) and one point the FMU refuses
(reported, the other points kept).

Size: 400 random points plus the refused one, 0.05 s each (410 steps of 1/8192 s, about 2.4
revolutions at 300 rad/s: the unbalance transient from rest, not the steady orbit; a production
run takes --duration 0.5 or more). A point costs about 30 ms in fmpy's Python master (the four
FMUs' steps are a few us of it), so the cluster run takes ~10 s and the in-process reference
~15 s on 2 cores.
"""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
from rotorfmu_scenarios import sweep

pytest.importorskip("distributed", reason="dask[distributed] is in requirements-test.txt: run scripts/setup-venv")

POINTS = 400
DURATION = 0.05
SEED = 11
TRANSIENT_FAILURE = 7  # index of the point that fails once (the retry must run it)

PLUGIN = '''
import math
from rotorfmu_scenarios import sweep

def points(args):
    """The Monte-Carlo points plus one the rotor FMU refuses: a NaN eccentricity (fmi2Error)."""
    p = sweep.monte_carlo_points(args)
    p.append({**p[0], "index": len(p), "disk2.eps": math.nan})
    return p
'''


def read_rows(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k, v in r.items():
            if k != "status" and v != "":
                r[k] = int(v) if k == "index" else float(v)  # float(repr(x)) == x exactly
    return rows


@pytest.fixture(scope="module")
def cluster_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    (tmp / "sweep_plugin.py").write_text(PLUGIN)
    marker = tmp / "failed-once"
    env = dict(os.environ, ROTORFMU_SWEEP_FAIL_ONCE=f"{marker}:{TRANSIENT_FAILURE}",
               PYTHONPATH=str(tmp))  # the workers import the plug-in by name
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "sweep.py"), "--points", str(POINTS), "--duration", str(DURATION),
         "--seed", str(SEED), "--workers", "2", "--retries", "2", "--points-function", "sweep_plugin:points",
         "--out", str(tmp), "--no-progress"],
        capture_output=True, text=True, env=env, timeout=300,
    )
    return proc, tmp, marker


def test_sweep_on_the_cluster_equals_the_points_run_one_by_one(cluster_run):
    proc, tmp, _ = cluster_run
    # Exit status 1: one point (the NaN one) failed; anything else is a crash.
    assert proc.returncode == 1, proc.stdout + proc.stderr
    rows = read_rows(tmp / "sweep.csv")
    assert [r["index"] for r in rows] == list(range(POINTS + 1))
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == POINTS

    class Args:
        points, seed, omega_min, omega_max, eps_max = POINTS, SEED, 50.0, 600.0, 20e-6

    points = sweep.monte_carlo_points(Args)
    reference = sweep.run_points_in_process(sweep.unbalance_point, points, DURATION)
    for got, want in zip(ok, reference):
        assert want["status"] == "ok"
        # Exact: the same binaries, the same inputs in the same order; the CSV holds repr().
        for column in ["Omega"] + [f"{d}.{q}" for d in sweep.DISKS for q in ("eps", "eps_phase")] + sweep.RESULT_COLUMNS:
            assert got[column] == want[column], (got["index"], column)
        assert got["peak_nde"] > 0.0
    assert (tmp / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_refused_point_is_reported_and_the_others_kept(cluster_run):
    proc, tmp, _ = cluster_run
    failed = read_rows(tmp / "sweep.csv")[POINTS]
    assert failed["status"].startswith("failed: PointFailed"), failed["status"]
    assert "fmi2SetReal" in failed["status"]
    assert f"point {POINTS}:" in proc.stdout and "1 failed" in proc.stdout


def test_a_transient_failure_is_retried(cluster_run):
    _, tmp, marker = cluster_run
    # The marker is created by the failing first attempt; the row is ok, so a retry ran it.
    assert marker.exists()
    assert read_rows(tmp / "sweep.csv")[TRANSIENT_FAILURE]["status"] == "ok"


def test_the_unbalance_response_is_linear_and_vanishes_without_unbalance():
    """Independent of the code's own numbers: the closed loop is linear for small orbits (the
    bearings' force law is smooth about the centre, its relative curvature over an orbit of r
    about r / s0 = 1e-5 / 1.2e-3 < 1e-2), so doubling every eccentricity doubles every peak to
    1e-2; and with no gravity a balanced rotor stays exactly at the centre."""
    p = {"index": None, "Omega": 350.0}
    for d, phase in zip(sweep.DISKS, (0.3, 1.9, 4.0, 5.5)):
        p[f"{d}.eps"], p[f"{d}.eps_phase"] = 5e-6, phase
    single = sweep.unbalance_point(p, DURATION)
    double = sweep.unbalance_point({**p, **{f"{d}.eps": 10e-6 for d in sweep.DISKS}}, DURATION)
    for column in sweep.RESULT_COLUMNS:
        assert single[column] > 0.0
        assert double[column] / single[column] == pytest.approx(2.0, rel=1e-2), column
    balanced = sweep.unbalance_point({"index": None, "Omega": 350.0}, DURATION)
    assert all(v == 0.0 for v in balanced.values()), balanced


def test_a_point_function_plug_in_given_as_a_file(tmp_path):
    """The plug-in path a recovery map (thesis Fig. 5.11) would take: a point function in its own
    file, sent to the workers by the sweep; its results land in the CSV as returned."""
    plugin = tmp_path / "double_speed.py"
    plugin.write_text("def point(params, duration):\n"
                      "    return {'twice_omega': 2.0 * params['Omega'], 'duration': duration}\n")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "sweep.py"), "--points", "20", "--duration", "0.01", "--workers", "2",
         "--point-function", f"{plugin}:point", "--out", str(tmp_path), "--no-progress"],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rows = read_rows(tmp_path / "sweep.csv")
    assert len(rows) == 20 and all(r["status"] == "ok" for r in rows)
    # Exact: a doubling is exact in binary floating point.
    assert all(r["twice_omega"] == 2.0 * r["Omega"] and r["duration"] == 0.01 for r in rows)


def test_a_worker_that_dies_loses_no_point(tmp_path):
    """A worker process killed in the middle of a point (as a segfault in an FMU would kill it):
    the point and every other are still computed, with the same results as in-process."""
    marker = tmp_path / "died-once"
    env = dict(os.environ, ROTORFMU_SWEEP_FAIL_ONCE=f"{marker}:3:exit")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "sweep.py"), "--points", "12", "--duration", str(DURATION),
         "--seed", str(SEED), "--workers", "2", "--out", str(tmp_path), "--no-progress"],
        capture_output=True, text=True, env=env, timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert marker.exists()  # the first attempt did run, and died
    rows = read_rows(tmp_path / "sweep.csv")

    class Args:
        points, seed, omega_min, omega_max, eps_max = 12, SEED, 50.0, 600.0, 20e-6

    reference = sweep.run_points_in_process(sweep.unbalance_point, sweep.monte_carlo_points(Args), DURATION)
    assert [r["status"] for r in rows] == ["ok"] * 12
    for got, want in zip(rows, reference):
        assert all(got[c] == want[c] for c in sweep.RESULT_COLUMNS), got["index"]
