"""scripts/long_run.py reduced to 1e6 steps per case, for CI; the 1e7-step figures are in
docs/ROBUSTNESS.md. Cases and bounds (justified in the script): the disk rotor's steady
unbalance orbit equals the closed-form radius to 1e-12 at every step after settling; every
radius of the rig rotor's steady orbit at the non-driven end in the first and the last tenth of
the run lies within 1e-12 of the others; the PD controller's DC current equals k_p u (1e-12);
the shipped rig's closed loop under `rotorfmu simulate` keeps its orbit's extreme radii (1e-8:
the step-size jitter of decimal communication points); and no case grows the resident set by
more than 512 kB after warm-up.
"""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_long_run_no_drift_no_growth(tmp_path):
    out = tmp_path / "long_run.json"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "long_run.py"), "--steps", "1000000", "--json", str(out)],
                          capture_output=True, text=True, timeout=900)
    results = json.loads(out.read_text())
    assert len(results) == 4, proc.stdout + proc.stderr
    for r in results:
        assert r["ok"], r
        assert r.get("rss_growth_kb", r.get("runner_rss_growth_kb")) <= 512, r
    disk, rig, controller, loop = results
    assert max(disk["max_rel_error_first"], disk["max_rel_error_last"]) <= 1e-12
    assert rig["rel_spread_both_windows"] <= 1e-12 and rig["mean_radius_last_m"] > 1e-6
    assert controller["max_rel_error"] <= 1e-12
    assert loop["rel_change_of_extremes"] <= 1e-8 and loop["steps"] == 1_000_000
    assert proc.returncode == 0, proc.stdout + proc.stderr
