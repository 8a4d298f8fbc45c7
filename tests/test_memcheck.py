"""scripts/memcheck: every default FMU (target/fmu/*.fmu) run in fmpy under valgrind memcheck
(instantiate, initialise, 100 steps with every Real read, FMU state get / set / serialise / free,
reset, terminate, free) with zero invalid accesses, uninitialised-value uses and definitely or
indirectly lost bytes whose stack has a frame of ours; and the check shown to work: an amb.fmu
instance never freed must appear as definitely lost bytes from amb.so. About a minute per
valgrind run on 2 cores (Python's start-up under valgrind is most of it).
"""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MEMCHECK = ROOT / "scripts" / "memcheck"

pytestmark = pytest.mark.skipif(
    shutil.which("valgrind") is None,
    reason="valgrind is not installed: apt-get install -y -qq valgrind (.ci/run does it)",
)


def run(tmp_path, *extra):
    return subprocess.run([sys.executable, str(MEMCHECK), "--steps", "100", "--xml", str(tmp_path / "memcheck.xml"), *extra],
                          capture_output=True, text=True, timeout=600)


def summary(stdout):
    m = re.search(r"invalid accesses (\d+), definitely lost (\d+) bytes, indirectly lost (\d+) bytes", stdout)
    assert m, stdout
    return tuple(int(g) for g in m.groups())


def test_no_invalid_access_or_leak_of_ours_in_any_fmu(tmp_path):
    fmus = sorted((ROOT / "target" / "fmu").glob("*.fmu"))
    assert len(fmus) >= 10, "run scripts/build-fmus"
    proc = run(tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    assert f"memcheck: {len(fmus)} FMUs" in proc.stdout
    assert summary(proc.stdout) == (0, 0, 0)
    # The run was a real one: valgrind saw Python's own records (noise, not ours), so the filter
    # had something to filter.
    assert int(re.search(r"reported (\d+) errors", proc.stdout).group(1)) > 0


def test_a_seeded_leak_is_found(tmp_path):
    proc = run(tmp_path, "--seed-leak", str(ROOT / "target" / "fmu" / "amb.fmu"))
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    assert "seeded leak found" in proc.stdout
    invalid, definitely, _ = summary(proc.stdout)
    assert invalid == 0
    # At least the instance itself (the amb model, its variables and buffers: a few kB).
    assert definitely > 1000, proc.stdout
