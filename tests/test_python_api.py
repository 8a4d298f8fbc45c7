"""The Python package `rotorfmu` (python/rotorfmu-native, PyO3; scripts/setup-venv installs it):
`rotorfmu.System` runs an SSP's system in process.

- Equal to `rotorfmu simulate` of the same SSP, with the same --set and --change, bit for bit
  (the same steps in the same order: the system FMU's runner, crate fmu-system).
- Bad input raises: an unknown variable KeyError, a missing or malformed SSP FileNotFoundError or
  ValueError, a model's error RuntimeError with the model's message.
- Reuse: 100 runs in one System equal 100 runs in fresh Systems; 10^4 runs do not grow the
  process's memory.
"""

import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

import rotorfmu

ROOT = Path(__file__).resolve().parent.parent
SSP = ROOT / "target" / "ssp"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"


def simulate(name, stop, sets, changes, tmp_path):
    out = tmp_path / f"{name}.csv"
    args = [str(ROTORFMU), "simulate", str(SSP / f"{name}.ssp"), "--stop", repr(stop), "--out", str(out)]
    for k, v in sets.items():
        args += ["--set", f"{k}={v!r}"]
    for t, k, v in changes:
        args += ["--change", f"{t!r}:{k}={v!r}"]
    subprocess.run(args, check=True, capture_output=True, timeout=300)
    header = out.read_text().splitlines()[0].split(",")
    return header, np.loadtxt(out, delimiter=",", skiprows=1)


@pytest.mark.parametrize("name", ["rig_pd", "rig_lpv", "rig_recovery"])
def test_a_run_equals_rotorfmu_simulate_bit_for_bit(name, tmp_path):
    sets = {"rotor.nde.Fz": 50.0}
    changes = [(0.05, "rotor.nde.Fz", 0.0), (0.1, "rotor.disk4.eps", 1e-4)]
    header, reference = simulate(name, 0.2, sets, changes, tmp_path)
    system = rotorfmu.System(SSP / f"{name}.ssp")
    for k, v in sets.items():
        system.set(k, v)
    result = system.run(0.2, changes=changes)
    assert list(result) == header  # time and every connected output, as simulate records
    for column, key in enumerate(header):
        assert np.array_equal(result[key], reference[:, column]), key
    assert np.ptp(result["rotor.amb_nde.rz"]) > 1e-5  # the rotor moved: not a comparison of zeros


def test_bad_input_raises_with_the_reason(tmp_path):
    system = rotorfmu.System(SSP / "rig_pd.ssp")
    with pytest.raises(KeyError, match="'rotor.nowhere' is not a variable"):
        system.set("rotor.nowhere", 1.0)
    with pytest.raises(KeyError, match="'pd.nothing'"):
        system.run(0.01, record=["pd.nothing"])
    with pytest.raises(KeyError, match="'amb_de.nope'"):
        system.run(0.01, changes=[(0.0, "amb_de.nope", 1.0)])
    with pytest.raises(ValueError, match="is a output; only parameters and inputs"):
        system.set("amb_de.Fz", 1.0)
    with pytest.raises(ValueError, match="not a whole number of the system's step"):
        system.run(0.00015)
    # A model refuses its parameters: the bias and gravity currents together exceed the amplifier.
    system.set("amb_de.i_g", 6.0)
    with pytest.raises(RuntimeError, match="part 'amb_de'.*i_g"):
        system.run(0.01)
    system.reset()
    assert len(system.run(0.01)["time"]) == 101  # usable again after the error

    with pytest.raises(FileNotFoundError):
        rotorfmu.System(tmp_path / "none.ssp")
    (tmp_path / "junk.ssp").write_text("not a zip")
    with pytest.raises(ValueError, match="not an SSP archive"):
        rotorfmu.System(tmp_path / "junk.ssp")
    with zipfile.ZipFile(tmp_path / "empty.ssp", "w") as z:
        z.writestr("readme.txt", "no SSD")
    with pytest.raises(ValueError, match="no SystemStructure.ssd"):
        rotorfmu.System(tmp_path / "empty.ssp")


def test_runs_in_one_system_equal_runs_in_fresh_systems():
    forces = [10.0 * k for k in range(100)]
    reused = rotorfmu.System(SSP / "rig_pd.ssp")
    for force in forces:
        reused.set("rotor.nde.Fz", force)
        mine = reused.run(0.01, record=["rotor.nde.rz", "pd.amb_nde.i_z"])
        fresh = rotorfmu.System(SSP / "rig_pd.ssp")
        fresh.set("rotor.nde.Fz", force)
        theirs = fresh.run(0.01, record=["rotor.nde.rz", "pd.amb_nde.i_z"])
        for key in mine:
            assert np.array_equal(mine[key], theirs[key]), (force, key)
    assert np.abs(mine["rotor.nde.rz"]).max() > 1e-6


def test_a_state_branches_a_run():
    system = rotorfmu.System(SSP / "rig_lpv.ssp")
    system.set("rotor.nde.Fz", 50.0)
    whole = system.run(0.02, record=["rotor.nde.rz"])
    system.run(0.01, record=["rotor.nde.rz"])
    state = system.get_state()
    first = system.resume(0.01, record=["rotor.nde.rz"])
    system.set_state(state)
    again = system.resume(0.01, record=["rotor.nde.rz"])
    assert np.array_equal(first["rotor.nde.rz"], again["rotor.nde.rz"])
    # resume continues the run exactly: rows after steps 101..200 of the whole run.
    assert np.array_equal(first["rotor.nde.rz"], whole["rotor.nde.rz"][101:])
    assert np.array_equal(first["time"], whole["time"][101:])


def resident_kib():
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def test_ten_thousand_runs_do_not_grow_the_memory():
    system = rotorfmu.System(SSP / "rig_pd.ssp")
    for _ in range(500):  # allocator pools settle
        system.run(0.0001, record=["rotor.nde.rz"])
    before = resident_kib()
    for k in range(10_000):
        system.set("rotor.nde.Fz", float(k % 7))
        system.run(0.0001, record=["rotor.nde.rz"])
    growth = resident_kib() - before
    # A leak of 100 bytes per run would be 1000 KiB.
    assert growth < 1000, f"{growth} KiB more after 10^4 runs"
