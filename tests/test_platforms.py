"""FMUs with binaries of other platforms (`rotorfmu export --binary win64=FILE`, verify's rule
binary.platforms): packaging and the static PE checks, tested with the hand-written C FMU of
tests/data/lag_fmu built for Windows by Debian's mingw-w64 (the machine has no Rust standard
library for Windows), and one load-and-step run of that DLL under wine with a small Windows
master (tests/data/win_master), against the lag's closed form. .ci/run installs mingw-w64 and
wine."""

import math
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "rotorfmu"
LAG = ROOT / "tests" / "data" / "lag_fmu" / "lag.c"
MASTER = ROOT / "tests" / "data" / "win_master" / "win_master.c"
# This machine's binary, as scripts/build-fmus builds it (glibc 2.17 target).
HOST = ROOT / "target" / "x86_64-unknown-linux-gnu" / "release" / "libfmu_amb.so"
DESCRIPTION = ROOT / "configs" / "thesis-amb.toml"
LAG_GUID = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
WINE = shutil.which("wine64") or "/usr/lib/wine/wine64"


def mingw(tmp_path, out, *flags, compiler="x86_64-w64-mingw32-gcc", sources=(LAG,), libs=()):
    path = tmp_path / out
    subprocess.run([compiler, "-shared", "-O1", *flags, "-o", str(path), *map(str, sources), *libs], check=True, cwd=tmp_path)
    return path


def export(tmp_path, *binaries, out="amb.fmu"):
    fmu = tmp_path / out
    args = [str(CLI), "export", str(DESCRIPTION), "-o", str(fmu), "--binary", str(HOST)]
    for b in binaries:
        args += ["--binary", b]
    run = subprocess.run(args, capture_output=True, text=True, timeout=120)
    return run, fmu


def verify(fmu):
    run = subprocess.run([str(CLI), "verify", str(fmu)], capture_output=True, text=True, timeout=300)
    return run.returncode, run.stdout + run.stderr


def test_a_mingw_dll_is_packed_and_passes_verify(tmp_path):
    from fmpy.validation import validate_fmu

    dll = mingw(tmp_path, "lag.dll")
    run, fmu = export(tmp_path, f"win64={dll}")
    assert run.returncode == 0, run.stderr
    assert "binaries: linux64, win64" in run.stderr
    with zipfile.ZipFile(fmu) as z:
        assert z.read("binaries/win64/amb.dll") == dll.read_bytes()
        assert "binaries/linux64/amb.so" in z.namelist()
    assert validate_fmu(str(fmu)) == []
    status, text = verify(fmu)
    assert status == 0 and "PASS binary.platforms" in text, text


@pytest.mark.parametrize("what", ["missing file", "32-bit DLL", "ELF as win64", "PE as darwin64", "no fmi2CancelStep", "imports helper.dll", "unknown platform"])
def test_a_bad_binary_is_refused_naming_platform_and_reason(what, tmp_path):
    if what == "missing file":
        spec, reason = f"win64={tmp_path / 'nothing.dll'}", "cannot read it"
    elif what == "32-bit DLL":
        spec, reason = f"win64={mingw(tmp_path, 'lag32.dll', compiler='i686-w64-mingw32-gcc')}", "a PE file for I386, where win64 needs an x86-64 PE DLL"
    elif what == "ELF as win64":
        assert HOST.is_file(), f"{HOST}: run scripts/build-fmus"
        spec, reason = f"win64={HOST}", "an ELF file for X86_64, where win64 needs an x86-64 PE DLL"
    elif what == "PE as darwin64":
        spec, reason = f"darwin64={mingw(tmp_path, 'lag.dll')}", "a PE file for X86_64, where darwin64 needs an x86-64 Mach-O dynamic library"
    elif what == "no fmi2CancelStep":
        spec, reason = f"win64={mingw(tmp_path, 'lag.dll', '-DOMIT_CANCEL_STEP')}", "1 of the 34 fmi2 functions are not exported: fmi2CancelStep"
    elif what == "imports helper.dll":
        (tmp_path / "helper.c").write_text("int helper(void) { return 42; }\n")
        (tmp_path / "shim.c").write_text("extern int helper(void);\nint use_helper(void) { return helper(); }\n")
        mingw(tmp_path, "helper.dll", sources=(tmp_path / "helper.c",))
        dll = mingw(tmp_path, "lag.dll", sources=(LAG, tmp_path / "shim.c"), libs=("-L.", "-lhelper"))
        spec, reason = f"win64={dll}", "imports DLLs that are neither part of Windows nor in the FMU: helper.dll"
    else:
        spec, reason = f"win32={tmp_path / 'x.dll'}", "unknown platform 'win32' (known: linux64, win64, darwin64, aarch64-linux)"
    run, fmu = export(tmp_path, spec)
    assert run.returncode == 1, run.stderr
    assert f"--binary {spec}: {reason}" in run.stderr, run.stderr
    assert not fmu.exists()


def test_verify_checks_the_win64_binary_of_an_fmu_and_the_dlls_it_carries(tmp_path):
    (tmp_path / "helper.c").write_text("int helper(void) { return 42; }\n")
    (tmp_path / "shim.c").write_text("extern int helper(void);\nint use_helper(void) { return helper(); }\n")
    helper = mingw(tmp_path, "helper.dll", sources=(tmp_path / "helper.c",))
    importing = mingw(tmp_path, "lag_helper.dll", sources=(LAG, tmp_path / "shim.c"), libs=("-L.", "-lhelper"))
    run, good = export(tmp_path, f"win64={mingw(tmp_path, 'lag.dll')}")
    assert run.returncode == 0, run.stderr

    def copy_with(name, replaced, added=None):
        out = tmp_path / name
        with zipfile.ZipFile(good) as src, zipfile.ZipFile(out, "w") as dst:
            for item in src.infolist():
                data = replaced.read_bytes() if item.filename == "binaries/win64/amb.dll" else src.read(item)
                dst.writestr(item, data)
            if added:
                dst.writestr("binaries/win64/helper.dll", added.read_bytes())
        return out

    status, text = verify(copy_with("alone.fmu", importing))
    assert status == 1 and "FAIL binary.platforms: binaries/win64/amb.dll: imports DLLs that are neither part of Windows nor in the FMU: helper.dll" in text, text
    # The same DLL with helper.dll carried next to it, as FMI 2.0 (2.3) allows.
    status, text = verify(copy_with("carried.fmu", importing, helper))
    assert status == 0 and "PASS binary.platforms" in text, text


def test_the_packed_dll_loads_and_steps_under_wine(tmp_path):
    run, fmu = export(tmp_path, f"win64={mingw(tmp_path, 'lag.dll')}")
    assert run.returncode == 0, run.stderr
    with zipfile.ZipFile(fmu) as z:
        (tmp_path / "amb.dll").write_bytes(z.read("binaries/win64/amb.dll"))
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O1", "-o", "win_master.exe", str(MASTER)], check=True, cwd=tmp_path)
    env = dict(os.environ, WINEPREFIX=str(tmp_path / "wine"), WINEDEBUG="-all")
    out = subprocess.run([WINE, "win_master.exe", "amb.dll", LAG_GUID, "10", "0.01", "4"], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    rows = [tuple(map(float, line.split())) for line in out.stdout.split("\n") if line.strip() and line[0].isdigit()]
    assert len(rows) == 10
    # tau dy/dt = k u - y with k = 2, u = 1, tau = 0.1, y(0) = 0.5, solved exactly per step.
    for t, y in rows:
        assert abs(y - (2.0 - 1.5 * math.exp(-t / 0.1))) < 1e-12, (t, y)
