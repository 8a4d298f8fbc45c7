"""The CI snippets of docs/VERIFY.md ("Using verify in a CI pipeline"): both are valid YAML, write
their JUnit files where the job keeps them, and their verify loop, run as the runners run it
(bash -e), checks every FMU, leaves a report for each and fails the job when one FMU fails.
"""

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "rotorfmu"
DOC = (ROOT / "docs" / "VERIFY.md").read_text()


def snippets():
    section = DOC[DOC.index("## Using verify in a CI pipeline"):]
    section = section[:section.index("\n## ", 1)]
    blocks = re.findall(r"```yaml\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    return [yaml.safe_load(b) for b in blocks]


def github_loop():
    github, _ = snippets()
    steps = github["jobs"]["verify"]["steps"]
    upload = next(s for s in steps if s.get("uses", "").startswith("actions/upload-artifact"))
    assert upload["if"] == "always()"
    return next(s["run"] for s in steps if "rotorfmu verify" in s.get("run", "")), upload["with"]["path"]


def gitlab_loop():
    _, gitlab = snippets()
    job = gitlab["fmu-verify"]
    assert job["artifacts"]["when"] == "always"
    return next(line for line in job["script"] if "rotorfmu verify" in line), job["artifacts"]["reports"]["junit"]


def fmus(tmp_path, broken):
    """build/fmu/ with amb.fmu and, if asked, before it (the loop must go on after a failure) a copy
    whose causality is not an FMI value."""
    d = tmp_path / "build" / "fmu"
    d.mkdir(parents=True)
    amb = ROOT / "target" / "fmu" / "amb.fmu"
    shutil.copy(amb, d / "amb.fmu")
    if broken:
        with zipfile.ZipFile(amb) as src, zipfile.ZipFile(d / "a_broken.fmu", "w") as dst:
            for item in src.infolist():
                data = src.read(item)
                if item.filename == "modelDescription.xml":
                    data = data.decode().replace('causality="input"', 'causality="Input"', 1).encode()
                dst.writestr(item, data)


@pytest.mark.parametrize("which", ["github", "gitlab"])
@pytest.mark.parametrize("broken", [False, True], ids=["all-good", "one-broken"])
def test_the_ci_loop_checks_every_fmu_and_fails_the_job_on_a_finding(which, broken, tmp_path):
    script, kept = github_loop() if which == "github" else gitlab_loop()
    fmus(tmp_path, broken)
    env = {"PATH": f"{CLI.parent}:/usr/bin:/bin", "HOME": str(tmp_path)}
    run = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == (1 if broken else 0), run.stdout + run.stderr
    reports = sorted(tmp_path.glob(kept if which == "gitlab" else kept + "*.xml"))
    assert [p.name for p in reports] == (["a_broken.xml", "amb.xml"] if broken else ["amb.xml"])
    assert 'failures="0"' in (tmp_path / "reports/verify/amb.xml").read_text()
    if broken:
        text = (tmp_path / "reports/verify/a_broken.xml").read_text()
        assert 'failures="0"' not in text and 'type="xml.schema"' in text and "Input" in text
