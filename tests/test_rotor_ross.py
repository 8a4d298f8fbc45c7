"""The rotor model against ROSS (PyPI ross-rotordynamics 3.1.0), an independent open-source
rotordynamics code: damped natural frequencies, damping ratios and whirl over speed.

ROSS runs in its own venv (Python 3.13, scripts/setup-ross-venv) through scripts/ross_eigen.py,
which maps our description format onto ROSS's elements. Both codes use the same Timoshenko
element family (Friswell et al.) and Cowper's shear factor, so they agree to the solver's
rounding: the tolerance, 1e-7 relative on frequencies and 1e-6 absolute on damping ratios, is
far below any modelling difference (a 1 % change of one bearing moves a frequency ~1e-3).
"""

import csv
import io
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "rotorfmu"
ROSS_PYTHON = ROOT / ".venv-ross" / "bin" / "python"


def read(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {(float(r["omega_rad_s"]), int(r["mode"])): r for r in rows}


def ours(config, speeds, modes):
    out = subprocess.run([str(CLI), "campbell", str(config), "--speeds", speeds, "--modes", str(modes)],
                         check=True, capture_output=True, text=True).stdout
    return read(out)


def ross(config, speeds, modes):
    out = subprocess.run([str(ROSS_PYTHON), str(ROOT / "scripts" / "ross_eigen.py"), str(config),
                          "--speeds", speeds, "--modes", str(modes)],
                         check=True, capture_output=True, text=True).stdout
    return read(out)


def rig_on_collocated_bearings(tmp_path):
    """The thesis rig rotor (configs/rig.toml) on collocated bearings k = 1 MN/m, d = 3500 Ns/m
    at the magnets, without internal damping: ROSS cannot represent the non-collocated PD bearing
    of rig-pd.toml or the internal damping."""
    # Without the rig's internal damping eta_v, which ROSS's shaft element does not have.
    text = (ROOT / "configs" / "rig.toml").read_text().replace("[model.reduction]\nmodes = 20", "")
    assert "\neta_v = 4.0e-06 " in text
    text = text.replace("\neta_v = 4.0e-06 ", "\neta_v = 0.0 ")
    for node in (4, 12):
        text += f"\n[[model.bearings]]\nnode = {node}\nk = 1.0e6\nd = 3500.0\n"
    path = tmp_path / "rig-collocated.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("config", ["ross-check.toml", "ross-check-damped.toml", "rig"])
def test_campbell_matches_ross(config, tmp_path):
    path = rig_on_collocated_bearings(tmp_path) if config == "rig" else ROOT / "configs" / config
    speeds, modes = ("0:628:5", 10) if config == "rig" else ("0:800:5", 8)
    a, b = ours(path, speeds, modes), ross(path, speeds, modes)
    assert len(a) == len(b) == 5 * modes
    for omega in sorted({k[0] for k in a}):
        # Sort each side by frequency at this speed: mode tracking orders differ between codes.
        mine = sorted((a[(omega, m)] for m in range(1, modes + 1)), key=lambda r: float(r["freq_hz"]))
        theirs = sorted((b[(omega, m)] for m in range(1, modes + 1)), key=lambda r: float(r["freq_hz"]))
        for x, y in zip(mine, theirs):
            fx, fy = float(x["freq_hz"]), float(y["freq_hz"])
            assert abs(fx - fy) <= 1e-7 * fy, (config, omega, fx, fy)
            assert abs(float(x["damping_ratio"]) - float(y["damping_ratio"])) <= 1e-6, (config, omega, x, y)
            # ROSS calls a whirl only when every node agrees; compare where it does, and not at
            # rest, where isotropic pairs are degenerate.
            if omega > 0 and y["whirl"] in ("forward", "backward"):
                assert x["whirl"] == y["whirl"], (config, omega, fx, x["whirl"], y["whirl"])
