"""Very long runs through the C ABI: a rotor FMU and the rig PD controller FMU stepped --steps
times each (default 1e7, 1221 s of simulated time at h = 1/8192 s), and the shipped rig in
closed loop under the Rust runner, checking that nothing drifts and that the process does not
grow.

    .venv/bin/python scripts/long_run.py [--steps 10000000] [--json target/long_run.json]

The FMUs are loaded with fmpy (unzip, instantiate, initialise) and then stepped by calling the
binaries' fmi2SetReal / fmi2DoStep / fmi2GetReal directly through ctypes, one set, one step and
one get per step, as a master would.

Cases (each checked against something the code does not compute itself):

1. disk rotor (disk_rotor.fmu: the fmu_rotor binary on configs/disk.toml, a 50 kg mass on
   k = 1 MN/m, d = 1400 Ns/m, thesis 4.3) spinning at Omega = 300 rad/s with eps = 10 um: the
   steady orbit is a circle of the closed-form radius r = m eps Omega^2 / |k - m Omega^2 + i d
   Omega| (12.77 um). The radius at every step after the transient (t > 3 s: the envelope decays
   as exp(-zeta w t), zeta w = 14 1/s) must equal r to RADIUS_BOUND, at the start of the steady
   window as at the end.
2. the rig rotor on its PD-equivalent bearings (the same binary on configs/rig-pd.toml, the full
   60-DOF model: no modal reduction in that file, exported here), Omega = 300 rad/s, eps = 10 um
   on disk4: every orbit radius at the non-driven end in the first 10 % of the run (after 20 s
   of settling) and in the last 10 % must lie within STATIONARY_BOUND (relative) of each other
   (no closed form for the rig: the check is that the amplitude does not move, i.e. no secular
   growth or decay of the discrete-time solution). The spread max - min over both windows is
   the figure; a mean over 10^6 samples would carry its own summation error (~1e-11).
3. the rig PD controller (rig_pd.fmu) with a constant displacement u = 10 um on s5.rz: the two
   currents of amb_de settle to |i| = k_p |u| (the DC gain of k_p + k_d s / (1 + tau s) is k_p;
   the axis rotation keeps the length), and must stay there to DC_BOUND at every sample of the
   run.

4. the shipped rig in closed loop (target/ssp/rig_pd.ssp: rig_contact_rotor.fmu, two amb.fmu and
   rig_pd.fmu) run by `rotorfmu simulate` (the Rust master) for --steps steps of its 0.1 ms,
   Omega = 300 rad/s, eps = 10 um on disk4, the nde orbit streamed through a pipe: its extreme
   radii in the first and the last tenth (after 20 s) must agree to LOOP_BOUND; the runner's
   own RSS is sampled from /proc.

Memory: the resident set size (VmRSS, /proc/self/status) is sampled every --sample steps; after
the first 10 % of the run (allocator warm-up) it must not grow by more than RSS_BOUND_KB.
"""

import argparse
import ctypes
import json
import math
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from rotorfmu_scenarios import ROOT

FMUS = ROOT / "target" / "fmu"
H = 1.0 / 8192.0
OMEGA = 300.0
EPS = 10e-6
# Round-off: the steady orbit of a damped linear system stepped with an exact discretisation is
# a fixed point of the step map; each step adds ~1e-16 relative error, damped out (not
# accumulated) over the 1/(zeta w) settling time, so a radius error beyond 1e-12 relative (some
# 10^4 roundings) would be a drift or a discretisation error of the harmonic forcing.
# (Observed over 1e6 and 1e7 steps: 7e-15 at most, see docs/ROBUSTNESS.md.)
RADIUS_BOUND = 1e-12
STATIONARY_BOUND = 1e-12
DC_BOUND = 1e-12
# The closed loop's steady orbit, sampled: its extreme radii in the first and last tenth. Here
# the communication points are the runner's t_k = k * 100000 ns / 1e9 in doubles (0.1 ms is not
# a binary fraction), so each step size h_k = t_(k+1) - t_k jitters by one ulp of t: 1.1e-13 s
# near t = 1000 s, 1.1e-9 of h. Observed change of the extremes: 8e-11 over 1e6 steps (t = 100
# s, ulp / h = 1.4e-10) and 1.4e-9 over 1e7 (t = 1000 s, ulp / h = 1.1e-9): it follows ulp(t),
# as that jitter would. The bound allows ten times the jitter at the end of a 1e7-step run.
# (The stand-alone cases step h = 1/8192 s, an exact binary fraction: k * h is exact.)
LOOP_BOUND = 1e-8
RSS_BOUND_KB = 512  # a leak of one byte per step would be 10 MB over 1e7 steps


def rss_kb():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


class Raw:
    """An FMU initialised through fmpy, stepped through its raw ctypes entry points."""

    def __init__(self, fmu_path, real_inputs):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(fmu_path))
        self.unzip = extract(str(fmu_path), unzipdir=tempfile.mkdtemp(prefix="long-run-"))
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="long_run")
        self.refs = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        if real_inputs:
            self.slave.setReal([self.refs[n] for n in real_inputs], list(real_inputs.values()))
        self.slave.exitInitializationMode()
        dll = self.slave.dll
        self.do_step, self.get_real, self.set_real = dll.fmi2DoStep, dll.fmi2GetReal, dll.fmi2SetReal
        self.component = self.slave.component

    def vr(self, names):
        return (ctypes.c_uint * len(names))(*[self.refs[n] for n in names])

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.unzip, ignore_errors=True)


def check_status(status, what, k):
    if status != 0:
        raise RuntimeError(f"{what} returned status {status} at step {k}")


class Window:
    """Running statistics of the radius over a window of steps (no per-step storage: the run
    must not grow the process itself)."""

    def __init__(self, reference=None):
        self.n, self.total, self.low, self.high, self.reference, self.worst = 0, 0.0, math.inf, 0.0, reference, 0.0
        self.carry = 0.0  # Neumaier's compensation: the mean of 1e6 samples to ~1e-16

    def add(self, r):
        self.n += 1
        t = self.total + r
        self.carry += (self.total - t) + r if abs(self.total) >= abs(r) else (r - t) + self.total
        self.total = t
        self.low, self.high = min(self.low, r), max(self.high, r)
        if self.reference is not None:
            self.worst = max(self.worst, abs(r - self.reference) / self.reference)

    @property
    def mean(self):
        return (self.total + self.carry) / self.n


def run_rotor(fmu, inputs, output_names, steps, sample, settle_steps, reference=None):
    """Steps a rotor FMU with held inputs; the orbit radius of the two outputs over the first and
    the last 10 % of the steps after settle_steps, the RSS samples, the wall time, the peak."""
    raw = Raw(fmu, inputs)
    out_vr = raw.vr(output_names)
    out = (ctypes.c_double * 2)()
    rss = []
    first, last = Window(reference), Window(reference)
    first_end = settle_steps + (steps - settle_steps) // 10
    last_start = steps - (steps - settle_steps) // 10
    peak = 0.0
    try:
        do_step, get_real, comp = raw.do_step, raw.get_real, raw.component
        start, cpu = time.perf_counter(), time.process_time()
        for k in range(steps):
            check_status(do_step(comp, k * H, H, 1), "fmi2DoStep", k)
            check_status(get_real(comp, out_vr, 2, out), "fmi2GetReal", k)
            r = math.hypot(out[0], out[1])
            if r > peak:
                peak = r
            if settle_steps <= k < first_end:
                first.add(r)
            elif k >= last_start:
                last.add(r)
            if k % sample == 0:
                rss.append((k, rss_kb()))
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        rss.append((steps, rss_kb()))
    finally:
        raw.close()
    return first, last, rss, (wall, cpu), peak


def rss_growth(rss):
    """Growth of the RSS after the first 10 % of the samples (the allocator's warm-up)."""
    tail = rss[len(rss) // 10:]
    return max(v for _, v in tail) - tail[0][1]


def case_disk(steps, sample):
    m, k, d = 50.0, 1.0e6, 1400.0  # configs/disk.toml
    radius = m * EPS * OMEGA**2 / abs(complex(k - m * OMEGA**2, d * OMEGA))
    settle = int(3.0 / H)  # the transient's envelope is down to exp(-14 * 3) = 6e-19
    first, last, rss, wall, _ = run_rotor(FMUS / "disk_rotor.fmu", {"Omega": OMEGA, "disk.eps": EPS},
                                          ["disk.rz", "disk.ry"], steps, sample, settle, reference=radius)
    errors = {"first": first.worst, "last": last.worst}
    return {"case": "disk rotor, steady unbalance orbit", "steps": steps, "wall_s": wall[0], "cpu_s": wall[1],
            "cpu_ns_per_step": wall[1] / steps * 1e9, "closed_form_radius_m": radius,
            "max_rel_error_first": errors["first"], "max_rel_error_last": errors["last"],
            "bound": RADIUS_BOUND, "rss_growth_kb": rss_growth(rss), "rss_kb": rss[-1][1],
            "ok": max(errors.values()) <= RADIUS_BOUND and rss_growth(rss) <= RSS_BOUND_KB}


def export_rig_pd_rotor(tmp):
    so = ROOT / "target" / "x86_64-unknown-linux-gnu" / "release" / "libfmu_rotor.so"
    fmu = Path(tmp) / "rig_pd_rotor.fmu"
    subprocess.run([str(ROOT / "target" / "release" / "rotorfmu"), "export", str(ROOT / "configs" / "rig-pd.toml"),
                    "-o", str(fmu), "--binary", str(so)], check=True, capture_output=True)
    return fmu


def case_rig(steps, sample, tmp):
    fmu = export_rig_pd_rotor(tmp)
    settle = min(int(20.0 / H), steps // 2)
    first_w, last_w, rss, wall, peak = run_rotor(fmu, {"Omega": OMEGA, "disk4.eps": EPS}, ["nde.rz", "nde.ry"],
                                                 steps, sample, settle)
    first, last = first_w.mean, last_w.mean
    ripple = last_w.high - last_w.low
    change = (max(first_w.high, last_w.high) - min(first_w.low, last_w.low)) / first_w.low
    return {"case": "rig rotor on PD-equivalent bearings, steady unbalance orbit at nde", "steps": steps,
            "wall_s": wall[0], "cpu_s": wall[1], "cpu_ns_per_step": wall[1] / steps * 1e9, "mean_radius_first_m": first,
            "mean_radius_last_m": last, "rel_spread_both_windows": change, "radius_ripple_last_m": ripple,
            "peak_radius_m": peak, "bound": STATIONARY_BOUND, "rss_growth_kb": rss_growth(rss),
            "rss_kb": rss[-1][1], "ok": change <= STATIONARY_BOUND and rss_growth(rss) <= RSS_BOUND_KB}


def case_controller(steps, sample):
    k_p = 6012.807  # configs/rig-pd-controller.toml
    u = 10e-6
    raw = Raw(FMUS / "rig_pd.fmu", {})
    in_vr = raw.vr(["s5.rz", "s5.ry", "s11.rz", "s11.ry"])
    out_vr = raw.vr(["amb_de.i_z", "amb_de.i_y"])
    inputs = (ctypes.c_double * 4)(u, 0.0, 0.0, 0.0)
    out = (ctypes.c_double * 2)()
    expected = k_p * u
    settle = 8192  # 1 s: the derivative filter (tau = 80 us) settles in a few samples
    worst = 0.0
    rss = []
    try:
        do_step, get_real, set_real, comp = raw.do_step, raw.get_real, raw.set_real, raw.component
        start, cpu = time.perf_counter(), time.process_time()
        for k in range(steps):
            check_status(set_real(comp, in_vr, 4, inputs), "fmi2SetReal", k)
            check_status(do_step(comp, k * H, H, 1), "fmi2DoStep", k)
            check_status(get_real(comp, out_vr, 2, out), "fmi2GetReal", k)
            if k >= settle:
                worst = max(worst, abs(math.hypot(out[0], out[1]) - expected) / expected)
            if k % sample == 0:
                rss.append((k, rss_kb()))
        wall = time.perf_counter() - start, time.process_time() - cpu
        rss.append((steps, rss_kb()))
    finally:
        raw.close()
    return {"case": "rig PD controller, constant input: DC current k_p u", "steps": steps, "wall_s": wall[0], "cpu_s": wall[1],
            "cpu_ns_per_step": wall[1] / steps * 1e9, "expected_current_a": expected, "max_rel_error": worst,
            "bound": DC_BOUND, "rss_growth_kb": rss_growth(rss), "rss_kb": rss[-1][1],
            "ok": worst <= DC_BOUND and rss_growth(rss) <= RSS_BOUND_KB}


def case_rig_loop(steps, sample):
    """The shipped rig in closed loop (target/ssp/rig_pd.ssp: rig_contact_rotor.fmu, two amb.fmu,
    rig_pd.fmu) run by `rotorfmu simulate` for `steps` steps of its 0.1 ms, Omega = 300 rad/s,
    eps = 10 um on disk4, the nde orbit streamed through a pipe (no file) and the runner's RSS
    sampled from /proc while it runs."""
    ssp = ROOT / "target" / "ssp" / "rig_pd.ssp"
    step = 1e-4  # the SSP's step (configs/systems/rig_pd.toml)
    cmd = [str(ROOT / "target" / "release" / "rotorfmu"), "simulate", str(ssp), "--stop", repr(steps * step),
           "--record", "rotor.nde.rz,rotor.nde.ry", "--set", f"rotor.Omega={OMEGA!r}",
           "--set", f"rotor.disk4.eps={EPS!r}", "--out", "/dev/stdout"]
    settle = min(int(20.0 / step), steps // 2)
    first_end = settle + (steps - settle) // 10
    last_start = steps - (steps - settle) // 10
    first, last = Window(), Window()
    rss = []
    start = time.perf_counter()
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1 << 20) as proc:
        status = Path(f"/proc/{proc.pid}/status")
        header = proc.stdout.readline()
        assert header.strip() == "time,rotor.nde.rz,rotor.nde.ry", header
        k = -1  # row 0 is the state after initialisation, row k after step k
        for k, line in enumerate(proc.stdout):
            _, rz, ry = line.split(",")
            r = math.hypot(float(rz), float(ry))
            if settle <= k < first_end:
                first.add(r)
            elif k >= last_start:
                last.add(r)
            if k % sample == 0:
                for entry in status.read_text().splitlines():
                    if entry.startswith("VmRSS:"):
                        rss.append((k, int(entry.split()[1])))
        err = proc.stderr.read()
    wall = time.perf_counter() - start
    if proc.returncode != 0 or k != steps:
        raise RuntimeError(f"rotorfmu simulate: status {proc.returncode}, {k + 1} rows of {steps + 1}: {err[-2000:]}")
    # The orbit is not a circle here (its radius ripples by 7e-4 within a revolution), so the
    # figure is its extremes, which dense incommensurate sampling (1e5 and more samples per
    # window) pins far below the bound.
    change = max(abs(last.low - first.low) / first.low, abs(last.high - first.high) / first.high)
    return {"case": "shipped rig PD closed loop (rotorfmu simulate rig_pd.ssp), steady nde orbit",
            "steps": steps, "wall_s": wall, "mean_radius_first_m": first.mean, "mean_radius_last_m": last.mean,
            "rel_change_of_extremes": change,
            "rel_change_of_mean": abs(last.mean - first.mean) / first.mean, "radius_range_first_m": [first.low, first.high],
            "radius_range_last_m": [last.low, last.high], "bound": LOOP_BOUND,
            "runner_rss_growth_kb": rss_growth(rss), "runner_rss_kb": rss[-1][1],
            "ok": change <= LOOP_BOUND and rss_growth(rss) <= RSS_BOUND_KB}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=10_000_000)
    ap.add_argument("--sample", type=int, default=10_000, help="RSS sampling period [steps]")
    ap.add_argument("--cases", default="disk,rig,controller,rig-loop")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    if args.steps < 20 * 8192 and "disk" in args.cases:
        ap.error(f"--steps {args.steps}: at least {20 * 8192} (20 s) so that the transients settle")
    results = []
    with tempfile.TemporaryDirectory(prefix="long-run-") as tmp:
        for case in args.cases.split(","):
            result = {"disk": lambda: case_disk(args.steps, args.sample),
                      "rig": lambda: case_rig(args.steps, args.sample, tmp),
                      "controller": lambda: case_controller(args.steps, args.sample),
                      "rig-loop": lambda: case_rig_loop(args.steps, args.sample)}[case]()
            results.append(result)
            print(json.dumps(result), flush=True)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0 if all(r["ok"] for r in results) else 1

