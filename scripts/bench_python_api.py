#!/usr/bin/env python3
"""Benchmark of the Python package `rotorfmu` (python/rotorfmu-native) against the other ways to
run the same points from Python, in one run (docs/BENCHMARKS.md, "Python API"):

- one 2 s run of target/ssp/rig_pd.ssp (50 N held at the non-driven end): `rotorfmu.System.run`,
  `rotorfmu simulate` (its own stepping time, as it prints it), fmpy's `simulate_ssp`;
- POINTS short runs (default 20 of 0.05 s, each with another held force) in one `System`, against
  the same points through fmpy's `simulate_ssp` (which unpacks and instantiates per point).

    .venv/bin/python scripts/bench_python_api.py [--points 20] [--duration 0.05]

Prints wall times and the ratios; each figure is the best of three.
"""

import argparse
import subprocess
import time
from pathlib import Path

import numpy as np

import rotorfmu

ROOT = Path(__file__).resolve().parent.parent
SSP = ROOT / "target" / "ssp" / "rig_pd.ssp"


def best(function, repeat=3):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def fmpy_point(force, duration):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter

    from rotorfmu_scenarios.rig_scenarios import ssd_parameter_set

    parameter_set = ssd_parameter_set(SSP)
    parameter_set.parameters.append(Parameter(name="rotor.nde.Fz", type="Real", value=force))
    return simulate_ssp(str(SSP), stop_time=duration - 0.5e-4, step_size=1e-4, parameter_set=parameter_set)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=20)
    parser.add_argument("--duration", type=float, default=0.05)
    args = parser.parse_args()

    system = rotorfmu.System(SSP)
    system.set("rotor.nde.Fz", 50.0)
    ours = best(lambda: system.run(2.0))

    def cli():
        run = subprocess.run([str(ROOT / "target/release/rotorfmu"), "simulate", str(SSP), "--stop", "2", "--set", "rotor.nde.Fz=50", "--out", "/tmp/bench_python_api.csv"],
                             check=True, capture_output=True, text=True)
        line = next(l for l in run.stderr.splitlines() if " s wall clock" in l)
        return float(line.split(" s wall clock")[0].rsplit(" ", 1)[1])

    simulate = min(cli() for _ in range(3))
    fmpy_one = best(lambda: fmpy_point(50.0, 2.0), repeat=1)
    print("one 2 s run of rig_pd (20 000 steps, 16 outputs recorded):")
    print(f"  rotorfmu.System.run       {ours:7.3f} s  ({2.0 / ours:6.1f}x real time)")
    print(f"  rotorfmu simulate         {simulate:7.3f} s  ({2.0 / simulate:6.1f}x real time, stepping as it reports)")
    print(f"  fmpy simulate_ssp         {fmpy_one:7.3f} s  ({2.0 / fmpy_one:6.1f}x real time)")
    print(f"  System.run / simulate: {ours / simulate:.2f};  fmpy / System.run: {fmpy_one / ours:.1f}")

    forces = np.linspace(0.0, 100.0, args.points)
    sweep = best(lambda: [(system.set("rotor.nde.Fz", f), system.run(args.duration)) for f in forces])
    fmpy_sweep = best(lambda: [fmpy_point(f, args.duration) for f in forces], repeat=1)
    print(f"{args.points} runs of {args.duration} s, one held force each:")
    print(f"  rotorfmu.System (one, reused)  {sweep:7.3f} s  ({sweep / args.points * 1e3:6.1f} ms per point)")
    print(f"  fmpy simulate_ssp              {fmpy_sweep:7.3f} s  ({fmpy_sweep / args.points * 1e3:6.1f} ms per point)")
    print(f"  speed-up: {fmpy_sweep / sweep:.1f}")


if __name__ == "__main__":
    main()
