"""Parameter sweeps at scale: many closed-loop rig simulations spread over a Dask cluster.

The default study is a Monte-Carlo unbalance study of the thesis rig: each point draws a speed
Omega and, on each of the rig's four disks, an unbalance eccentricity eps (uniform in
[0, --eps-max]) and phase (uniform in [0, 2 pi)), runs the closed loop (rig_rotor.fmu, two amb.fmu
and the PD controller rig_pd.fmu, wired as in scripts/simulate_rig.py) in fmpy for --duration
seconds and returns the peak orbit radius sqrt(rz^2 + ry^2) at the two sensors (s5, s11), the
non-driven end (nde) and the peak coil current. `--grid NSPEED NEPS` replaces the random draw by
a grid of speed x unbalance magnitude (all four disks at eps, in phase).

    .venv/bin/python scripts/sweep.py [--points 1000] [--duration 0.5] [--seed 1]
        [--grid 20 10] [--scheduler tcp://HOST:8786] [--workers 2] [--retries 2]
        [--point-function MODULE:FUNCTION] [--out target/sweep]

writes sweep.csv (one row per point: its index, parameters, results and status) and
sweep.png into --out, with a progress bar on stderr. Without --scheduler a local cluster of
--workers single-threaded worker processes is started; with it, the points go to that scheduler
(start one with `dask scheduler` and `dask worker ADDRESS --nthreads 1` on each machine; this
package is sent to the workers, and they need fmpy and the FMUs at --fmu-dir, e.g. on a shared
file system).

A failing point does not stop the sweep: Dask retries it (--retries), and if it still fails its
row says `failed: <the error>` and the exit status is 1. To see the retry at work,
ROTORFMU_SWEEP_FAIL_ONCE=MARKER_FILE:INDEX makes the point INDEX raise once (the first attempt
creates MARKER_FILE; the retry finds it and runs normally); MARKER_FILE:INDEX:exit kills the
worker process instead (as a crash in an FMU would): the nanny restarts it and the scheduler
reruns the point (and any other the worker held) on a live worker.

The point function is a plug-in (--point-function MODULE:FUNCTION, MODULE a module of this
package by its short name, e.g. `sweep` or `recovery_map`, any importable module, or a .py file):
any `f(params, duration) -> dict of floats`, e.g. a recovery-map point (thesis Fig. 5.11) that
drops the rotor on its auxiliary bearings from given initial conditions and returns whether it
relevitated. --points-function
likewise replaces the generator of the parameter dicts (`g(args) -> list of dicts`).
"""

import argparse
import atexit
import csv
import importlib
import importlib.util
import math
import os
import shutil
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from rotorfmu_scenarios import ROOT

# Where the point function finds the FMUs; set on each worker from the client's --fmu-dir (the
# module itself may run from a worker's scratch space, far from this repository).
FMU_DIR = ROOT / "target" / "fmu"
# The controller's own sample period (8192 Hz) and the FMUs' default step: one sample per
# communication step, so the master adds no more delay than one sample.
STEP = 1.0 / 8192.0
DISKS = ["disk1", "disk2", "disk3", "disk4"]
BEARINGS = {"amb_de": "s5", "amb_nde": "s11"}  # bearing -> the sensor next to it
RESULT_COLUMNS = ["peak_s5", "peak_s11", "peak_nde", "peak_current"]
FAIL_ONCE_ENV = "ROTORFMU_SWEEP_FAIL_ONCE"


class PointFailed(RuntimeError):
    """A point whose simulation could not complete (an FMU returned fmi2Error or fmi2Discard)."""


# ---------------------------------------------------------------------------------------------
# The point function: one closed-loop simulation in fmpy.

_EXTRACTED = {}  # FMU name -> (model description, unzip dir), once per worker process


def _fmu(name):
    from fmpy import extract, read_model_description

    if name not in _EXTRACTED:
        path = Path(FMU_DIR) / f"{name}.fmu"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run scripts/build-fmus")
        unzip = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"sweep-{name}-"))
        atexit.register(shutil.rmtree, unzip, True)  # when the worker process ends
        _EXTRACTED[name] = (read_model_description(str(path)), unzip)
    return _EXTRACTED[name]


def _instance(fmu_name, instance_name):
    from fmpy.fmi2 import FMU2Slave

    md, unzip = _fmu(fmu_name)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=instance_name)
    slave.instantiate()
    refs = {v.name: v.valueReference for v in md.modelVariables}
    return slave, refs


def _maybe_fail_once(index):
    """The failure injection of the module docstring (a transient fault: fails the first attempt)."""
    spec = os.environ.get(FAIL_ONCE_ENV)
    if not spec or index is None:
        return
    how = "raise"
    if spec.endswith(":exit"):
        spec, how = spec[: -len(":exit")], "exit"
    marker, _, which = spec.rpartition(":")
    if int(which) != index:
        return
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return  # already failed once: run normally
    os.close(fd)
    if how == "exit":
        # The worker process dies as on a crash inside an FMU: the nanny restarts it and the
        # scheduler reruns its tasks elsewhere.
        os._exit(70)
    raise RuntimeError(f"injected failure of point {index} ({FAIL_ONCE_ENV}={spec})")


def unbalance_point(params, duration):
    """One closed-loop rig run at constant speed params["Omega"] [rad/s] with the unbalance
    params["<disk>.eps"] [m], params["<disk>.eps_phase"] [rad]; returns the peak orbit radii [m]
    at s5, s11, nde and the peak coil current [A] over the run.

    Master: fixed step STEP, Jacobi (every FMU steps from the outputs of the last communication
    point), the wiring of scripts/simulate_rig.py: sensors -> PD -> currents -> bearings ->
    forces on the rotor, bearing journal displacements -> bearings. No gravity (i_g = 0), so a
    balanced rotor floats at the centre and every displacement is due to the unbalance."""
    from fmpy.fmi1 import FMICallException

    _maybe_fail_once(params.get("index"))
    instances = []
    initialized = False
    try:
        rotor, rr = _instance("rig_rotor", "rotor")
        instances.append(rotor)
        ambs = {}
        for bearing in BEARINGS:
            ambs[bearing] = _instance("amb", bearing)
            instances.append(ambs[bearing][0])
        pd, pr = _instance("rig_pd", "pd")
        instances.append(pd)

        for slave in instances:
            slave.setupExperiment(startTime=0.0)
        for bearing, (amb, ar) in ambs.items():
            amb.setReal([ar["i_g"]], [0.0])
        # Speed and unbalance are inputs of the rotor FMU, held for the whole run.
        names = ["Omega"] + [f"{d}.{q}" for d in DISKS for q in ("eps", "eps_phase")]
        rotor.setReal([rr[n] for n in names], [float(params.get(n, 0.0)) for n in names])
        for slave in instances:
            slave.enterInitializationMode()
        for slave in instances:
            slave.exitInitializationMode()
        initialized = True

        sensors = [f"{s}.r{a}" for s in BEARINGS.values() for a in "zy"]
        journals = [f"{b}.r{a}" for b in BEARINGS for a in "zy"]
        rotor_out = [rr[n] for n in sensors + journals + ["nde.rz", "nde.ry"]]
        forces_in = [rr[f"{b}.F{a}"] for b in BEARINGS for a in "zy"]
        pd_in = [pr[n] for n in sensors]
        pd_out = [pr[f"{b}.i_{a}"] for b in BEARINGS for a in "zy"]
        amb_in = {b: [ar[n] for n in ("rz", "ry", "i_z", "i_y")] for b, (amb, ar) in ambs.items()}
        amb_out = {b: [ar["Fz"], ar["Fy"]] for b, (amb, ar) in ambs.items()}

        peaks = dict.fromkeys(RESULT_COLUMNS, 0.0)
        steps = int(round(duration / STEP))
        t = 0.0
        for k in range(steps):
            y = rotor.getReal(rotor_out)
            currents = pd.getReal(pd_out)
            forces = []
            for j, bearing in enumerate(BEARINGS):
                amb, _ = ambs[bearing]
                forces += amb.getReal(amb_out[bearing])
                amb.setReal(amb_in[bearing], [y[4 + 2 * j], y[5 + 2 * j], currents[2 * j], currents[2 * j + 1]])
            pd.setReal(pd_in, y[0:4])
            rotor.setReal(forces_in, forces)
            peaks["peak_s5"] = max(peaks["peak_s5"], math.hypot(y[0], y[1]))
            peaks["peak_s11"] = max(peaks["peak_s11"], math.hypot(y[2], y[3]))
            peaks["peak_nde"] = max(peaks["peak_nde"], math.hypot(y[8], y[9]))
            peaks["peak_current"] = max([peaks["peak_current"]] + [abs(c) for c in currents])
            # Jacobi: the communication time is k * STEP exactly (no accumulated round-off).
            t = k * STEP
            for slave in instances:
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        return peaks
    except FMICallException as e:
        raise PointFailed(f"point {params.get('index')}: {e}") from None
    finally:
        for slave in instances:
            if initialized:
                try:
                    slave.terminate()
                except FMICallException:
                    pass  # an instance in the error state refuses terminate; freeing it still works
            slave.freeInstance()


# ---------------------------------------------------------------------------------------------
# Point generators.


def monte_carlo_points(args):
    """--points random points from --seed: Omega uniform in [--omega-min, --omega-max], on each
    disk eps uniform in [0, --eps-max] and phase uniform in [0, 2 pi)."""
    import numpy as np

    rng = np.random.default_rng(args.seed)
    points = []
    for index in range(args.points):
        p = {"index": index, "Omega": float(rng.uniform(args.omega_min, args.omega_max))}
        for d in DISKS:
            p[f"{d}.eps"] = float(rng.uniform(0.0, args.eps_max))
            p[f"{d}.eps_phase"] = float(rng.uniform(0.0, 2.0 * math.pi))
        points.append(p)
    return points


def grid_points(args):
    """--grid NSPEED NEPS: speeds evenly spaced in [--omega-min, --omega-max] x magnitudes evenly
    spaced in (0, --eps-max], all four disks at that eps and phase 0 (the worst case, in phase)."""
    n_speed, n_eps = args.grid
    points = []
    for i in range(n_speed):
        omega = args.omega_min + (args.omega_max - args.omega_min) * i / max(n_speed - 1, 1)
        for j in range(n_eps):
            eps = args.eps_max * (j + 1) / n_eps
            p = {"index": len(points), "Omega": omega}
            for d in DISKS:
                p[f"{d}.eps"] = eps
                p[f"{d}.eps_phase"] = 0.0
            points.append(p)
    return points


# ---------------------------------------------------------------------------------------------
# The sweep.


def load_callable(spec):
    """MODULE:FUNCTION, MODULE a module of this package by its short name (`sweep:unbalance_point`),
    any importable module or a path to a .py file."""
    module_name, _, attr = spec.rpartition(":")
    if not module_name or not attr:
        raise ValueError(f"--point-function / --points-function {spec!r}: expected MODULE:FUNCTION")
    if module_name.endswith(".py"):
        spec_ = importlib.util.spec_from_file_location(Path(module_name).stem, module_name)
        module = importlib.util.module_from_spec(spec_)
        spec_.loader.exec_module(module)
    else:
        in_package = f"{__package__}.{module_name}"
        short_name = "." not in module_name and importlib.util.find_spec(in_package) is not None
        module = importlib.import_module(in_package if short_name else module_name)
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ValueError(f"{spec!r}: module {module_name!r} has no {attr!r}") from None


def upload_package(client):
    """Sends this package to the workers of a remote scheduler (they need not have it installed),
    as a zip they put on their sys.path: the point functions are pickled by reference to it."""
    package = Path(__file__).resolve().parent
    with tempfile.TemporaryDirectory(prefix="sweep-upload-") as tmp:
        archive = Path(tmp) / f"{package.name}.zip"
        with zipfile.ZipFile(archive, "w") as zf:
            for source in sorted(package.glob("*.py")):
                zf.write(source, f"{package.name}/{source.name}")
        client.upload_file(str(archive))


def run_point(point_function, params, duration, fmu_dir):
    """What a worker runs: the point function, with this module's FMU_DIR set first."""
    global FMU_DIR
    FMU_DIR = Path(fmu_dir)
    return point_function(params, duration)


def run_points_in_process(point_function, points, duration):
    """The same points one after the other in this process: the reference for the cluster run."""
    rows = []
    for p in points:
        try:
            rows.append({**p, **point_function(p, duration), "status": "ok"})
        except Exception as e:
            rows.append({**p, "status": f"failed: {type(e).__name__}: {e}"})
    return rows


def run_sweep(point_function, points, duration, client, retries=2, progress=True, fmu_dir=None):
    """Submits every point to the Dask client (pure=False: a retried point runs again), gathers
    them as they complete; returns the rows in index order, failures included."""
    from distributed import as_completed
    from tqdm import tqdm

    futures = {}
    for p in points:
        f = client.submit(run_point, point_function, p, duration, str(fmu_dir or FMU_DIR), retries=retries,
                          pure=False, key=f"point-{p['index']}")
        futures[f] = p
    rows = []
    bar = tqdm(total=len(points), unit="point", disable=not progress, file=sys.stderr)
    for future in as_completed(futures):
        p = futures[future]
        # result() rather than the status: a point finished on a worker that dies before its result
        # is fetched goes back to "pending" while Dask recomputes it elsewhere, and result() waits
        # for that (the status test reported such a point as failed with no error).
        try:
            result = future.result()
        except Exception as error:  # the point's own error, after its retries
            rows.append({**p, "status": f"failed: {type(error).__name__}: {error}"})
            bar.write(f"point {p['index']} failed after {retries} retries: {error}")
        else:
            rows.append({**p, **result, "status": "ok"})
        future.release()
        bar.update(1)
    bar.close()
    return sorted(rows, key=lambda r: r["index"])


def write_csv(rows, path):
    columns = []
    for r in rows:
        columns += [c for c in r if c not in columns]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns)
        w.writeheader()
        for r in rows:
            # repr: shortest round-trip text, so the CSV holds the exact doubles.
            w.writerow({c: repr(v) if isinstance(v, float) else v for c, v in r.items()})


def plot(rows, path):
    """The unbalance study's plot; returns False (no plot) for results without its columns (a
    plug-in point function brings its own plotting)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r["status"] == "ok"]
    if not ok or not all(k in ok[0] for k in ("Omega", "peak_nde", "peak_s11")):
        return False
    # A scalar measure of the point's unbalance for the colour: the sum of the four disks' eps [um].
    total = [sum(r.get(f"{d}.eps", 0.0) for d in DISKS) * 1e6 for r in ok]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, label in [(axes[0], "peak_nde", "non-driven end"), (axes[1], "peak_s11", "sensor s11")]:
        sc = ax.scatter([r["Omega"] for r in ok], [r[key] * 1e6 for r in ok], c=total, s=10, cmap="viridis")
        ax.set_xlabel("Omega [rad/s]")
        ax.set_ylabel(f"peak orbit radius, {label} [um]")
        ax.grid(alpha=0.3)
    fig.colorbar(sc, ax=axes, label="sum of the disks' eps [um]")
    fig.suptitle(f"Unbalance sweep, rig PD closed loop: {len(ok)} points", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def make_client(scheduler, workers):
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    # Processes, one thread each: the FMUs' C code holds the GIL-free work, and a worker that dies
    # (an FMU abort) takes only its own point with it.
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=1000, help="Monte-Carlo points")
    ap.add_argument("--grid", type=int, nargs=2, metavar=("NSPEED", "NEPS"), help="a speed x unbalance grid instead")
    ap.add_argument("--duration", type=float, default=0.5, help="simulated seconds per point")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--omega-min", type=float, default=50.0)
    ap.add_argument("--omega-max", type=float, default=600.0)
    ap.add_argument("--eps-max", type=float, default=20e-6, help="largest eccentricity per disk [m]")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="local cluster worker processes")
    ap.add_argument("--retries", type=int, default=2)
    ap.add_argument("--point-function", default="sweep:unbalance_point")
    ap.add_argument("--points-function", help="MODULE:FUNCTION(args) -> list of parameter dicts")
    ap.add_argument("--out", default=str(ROOT / "target" / "sweep"))
    ap.add_argument("--fmu-dir", default=str(FMU_DIR), help="the FMUs, as the workers see them")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    if args.duration <= 0 or not math.isfinite(args.duration):
        ap.error(f"--duration {args.duration}: must be a positive number of seconds")

    point_function = load_callable(args.point_function)
    if args.points_function:
        points = load_callable(args.points_function)(args)
    else:
        points = grid_points(args) if args.grid else monte_carlo_points(args)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # Local workers import this package from .venv; remote workers get it sent along.
    client, cluster = make_client(args.scheduler, args.workers)
    if cluster is None:
        upload_package(client)
    # A plug-in given as a file: sent to the workers too (they import it by its name).
    for spec in (args.point_function, args.points_function or ""):
        if spec.rpartition(":")[0].endswith(".py"):
            client.upload_file(spec.rpartition(":")[0])
    try:
        start = time.perf_counter()
        rows = run_sweep(point_function, points, args.duration, client, args.retries, not args.no_progress,
                         args.fmu_dir)
        wall = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_csv(rows, out / "sweep.csv")
    plotted = plot(rows, out / "sweep.png")
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} points of {args.duration} s simulated in {wall:.1f} s wall clock "
          f"({len(rows) * args.duration / wall:.2f} simulated s per s); {len(failed)} failed; "
          f"wrote {out / 'sweep.csv'}" + (f" and {out / 'sweep.png'}" if plotted else " (no plot: not the unbalance study's results)"))
    for r in failed:
        print(f"  point {r['index']}: {r['status']}")
    return 1 if failed else 0

