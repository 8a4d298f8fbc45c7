"""The thesis rig's mass-loss experiment (thesis 3.4.2, SPEC 11) in libcosim, loaded from the rig's
SSP archive (target/ssp/rig_*.ssp, `rotorfmu system`, scripts/build-fmus): the rotor spins at a
held speed Omega, balanced, and at t_loss the non-driven-end disk (disk4, docs/RIG.md) loses
200 g cm, a step of its unbalance eccentricity eps = 2e-3 kg m / 12.95 kg = 154 um.

The main job (`scripts/run-rig` runs this module, through scripts/rig_scenarios.py, after building
the FMUs and SSPs):

    .venv/bin/python scripts/rig_scenarios.py [--system target/ssp/rig_pd.ssp] [--omega 125]
        [--duration 2] [--mass-loss-time 0.5] [--out target/run-rig] [--runner rotorfmu|libcosim]
        [--check-libcosim]

steps the SSP with the project's own master, target/release/rotorfmu simulate (about 20x real
time, whole process; run_mass_loss_native), which gives libcosim's numbers to the bit
(--check-libcosim runs libcosim as well and compares; tests/test_main_job.py), or with
--runner libcosim in libcosim stepped from Python (run_mass_loss, below 1x: one Python call and
observer read per 0.1 ms step; what the scenario scripts use, with their per-step inputs), and
writes mass_loss.csv (time, sensor, bearing and non-driven-end displacements rz/ry, the four
coil currents), displacement.png (over time) and orbits.png (ry against rz before and after the
mass loss) into the output folder, and prints the real-time factor, whether the non-driven end
touched its auxiliary bearing (node 15, inside the rig SSPs' rotor FMU) and the steady orbit
amplitudes. scripts/scenario_mass_loss.py runs the same code for PD and both H-infinity
controllers at 125 and 151 rad/s.
"""

import argparse
import csv
import io
import math
import re
import subprocess
import sys
import tempfile
import time
import tomllib
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotorfmu_scenarios import ROOT

SSP_DIR = ROOT / "target" / "ssp"
DEFAULT_SYSTEM = SSP_DIR / "rig_pd.ssp"
DEFAULT_OUT = ROOT / "target" / "run-rig"

MASS_LOSS_DISK = "disk4"  # the overhung disk at the non-driven end (node 14, docs/RIG.md)
# 200 g cm (thesis 3.4.2) = 0.2 kg x 0.01 m = 2e-3 kg m, so eps = 154 um on the 12.95 kg disk. The
# thesis's own pairs agree: 520 g cm "causes a mass eccentricity of 0.4 mm" (4.6), 650 g cm 0.5 mm.
MASS_LOSS_KG_M = 0.2 * 0.01
STATIONS = ["s5", "s11", "amb_de", "amb_nde", "nde"]  # sensors, magnets, non-driven end
ROTOR_OUTPUTS = [f"{station}.r{axis}" for station in STATIONS for axis in "zy"]
CURRENTS = [f"{bearing}.i_{axis}" for bearing in ("amb_de", "amb_nde") for axis in "zy"]
COLUMNS = ROTOR_OUTPUTS + CURRENTS
BEARING_INSTANCES = {"rotor", "amb_de", "amb_nde"}
BEARINGS = (("amb_de", "s5"), ("amb_nde", "s11"))  # each magnetic bearing and the sensor beside it


def _read_toml(path):
    with open(path, "rb") as fh:
        return tomllib.load(fh)


def disk_mass(disk=MASS_LOSS_DISK):
    """The disk's mass from the rig's description file, the one rig_rotor.fmu is built from."""
    for entry in _read_toml(ROOT / "configs" / "rig.toml")["model"]["disks"]:
        if entry["name"] == disk:
            return float(entry["mass"])
    raise ValueError(f"configs/rig.toml has no disk named {disk!r}")


# Beyond the magnets' nominal air gap the bearing model is meaningless: a run that gets there has
# diverged. The non-driven-end auxiliary bearing (node 15, 0.825 mm) is inside the rig SSPs' rotor
# FMU (rig_contact_rotor.fmu) and holds the non-driven end; the magnets and the driven end have
# none, and can still leave the air gap.
AIR_GAP = float(_read_toml(ROOT / "configs" / "thesis-amb.toml")["parameters"]["s0"])  # the bearing amb.fmu is built from
AUX_BEARING = "nde"  # the station of the rig's auxiliary bearing (configs/rig-contact.toml)
AUX_CLEARANCE = next(float(c["clearance"]) for c in _read_toml(ROOT / "configs" / "rig-contact.toml")["model"]["contacts"]
                     if c["station"] == AUX_BEARING)  # s_c [m]
CONTACT_FORCE = f"{AUX_BEARING}.Fr"  # its radial contact force, an output of rig_contact_rotor.fmu


@dataclass
class OpenedSystem:
    """A libcosim execution of the rig, however it was built (from an SSP or wired by hand)."""

    execution: object
    index: dict  # slave index by instance name
    refs: dict  # value reference by instance name, then variable name
    step_seconds: float
    controller: str  # the controller's instance name ("pd", "hinf", "lpv")
    name: str
    # Every "instance.Omega" input that carries the rotor speed (speed_inputs): the rotor's, and an
    # LPV controller's scheduling parameter. A system wired by hand has the rotor's only.
    speed_inputs: tuple = ("rotor.Omega",)

    def set_speed(self, manipulator, omega):
        """Overrides every speed input of the system with `omega` [rad/s] through the override
        manipulator `manipulator` (applied before the next step, kept): rotor and LPV controller
        see the same speed, whatever the SSD's start values were."""
        for name in self.speed_inputs:
            instance, variable = name.split(".", 1)
            assert manipulator.slave_real_values(slave_index=self.index[instance], variable_references=[self.refs[instance][variable]],
                                                 values=[float(omega)]), name

    @property
    def has_aux_bearing(self):
        """Whether the rotor FMU has the node-15 auxiliary bearing (rig_contact_rotor.fmu); the
        hand-wired loop of scripts/simulate_rig.py (rig_rotor.fmu) has none."""
        return CONTACT_FORCE in self.refs["rotor"]


SPEED_INPUT = "Omega"  # the rotor FMU's speed input, and the scheduling input of an LPV controller FMU


def speed_inputs(ssp_path):
    """Every component input named Omega that is not connected, as "instance.Omega", the rotor's
    first: the rotor's speed, and any other FMU that takes the speed as an input of its own (an
    LPV controller's scheduling parameter, rig_lpv.ssp; the separate contact FMU of
    disk_contact.ssp). The rotor FMU outputs its angle phi, not its speed, so nothing can connect
    them, and whatever changes the speed must set each of them (docs/SYSTEMS.md, "Speed"). Read
    from each component's own modelDescription.xml inside the archive (the SSD lists only the
    connected ports and the start values)."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(ssp_path) as archive:
        ssd = ET.fromstring(archive.read("SystemStructure.ssd"))
        local = lambda element: element.tag.rsplit("}", 1)[-1]  # noqa: E731
        connected = {(c.get("endElement"), c.get("endConnector")) for c in ssd.iter() if local(c) == "Connection"}
        found = []
        for component in (c for c in ssd.iter() if local(c) == "Component"):
            name, source = component.get("name"), component.get("source")
            with zipfile.ZipFile(io.BytesIO(archive.read(source))) as fmu:
                description = ET.fromstring(fmu.read("modelDescription.xml"))
            if any(v.get("name") == SPEED_INPUT and v.get("causality") == "input" for v in description.iter("ScalarVariable")) \
                    and (name, SPEED_INPUT) not in connected:
                found.append(f"{name}.{SPEED_INPUT}")
    return sorted(found, key=lambda n: (not n.startswith("rotor."), n))


def speed_changes(ssp_path, omega):
    """[("instance.Omega", omega), ...] for every speed input (speed_inputs): the entries of
    run_in_libcosim's `changes` that set the speed of the whole system."""
    return [(name, float(omega)) for name in speed_inputs(ssp_path)]


def speed_change_args(ssp_path, time_s, omega):
    """`rotorfmu simulate` arguments that set every speed input (speed_inputs) to `omega` before
    the step that starts at `time_s`: one --change per input (the runner changes one variable at
    a time)."""
    return [arg for name in speed_inputs(ssp_path) for arg in ("--change", f"{time_s!r}:{name}={float(omega)!r}")]


def ssp_step_seconds(ssp_path):
    """The communication step from the SSD's OSP annotation, which libcosim itself uses."""
    with zipfile.ZipFile(ssp_path) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    match = re.search(r'baseStepSize="([^"]+)"', ssd)
    if not match:
        raise ValueError(f"{ssp_path}: no osp:FixedStepAlgorithm baseStepSize in SystemStructure.ssd")
    return float(match.group(1))


def load_ssp(ssp_path):
    """Any SSP archive in libcosim (libcosim reads the SSD itself): (execution, slave index by
    instance name, value reference by instance and variable name)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    ssp_path = Path(ssp_path)
    if not ssp_path.is_file():
        raise FileNotFoundError(f"{ssp_path}: no such SSP archive (scripts/build-fmus writes target/ssp/)")
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp_path))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for n, i in index.items()}
    return execution, index, refs


def run_in_libcosim(ssp_path, steps, recorded, changes=None):
    """Steps an SSP archive `steps` times in libcosim at its SSD step and records the Real
    variables `recorded` ("instance.variable") after every step. `changes` maps a step number k
    to [("instance.variable", value), ...], set by the override manipulator before step k (which
    is what `rotorfmu simulate --change T:...` does at T = k * step) and kept. Returns (rows,
    libcosim's time at the end in ns); row k holds the values after step k + 1."""
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    execution, index, refs = load_ssp(ssp_path)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    changes = changes or {}

    def endpoint(name):
        instance, variable = name.split(".", 1)
        return index[instance], refs[instance][variable]

    recorded = [endpoint(name) for name in recorded]
    rows = []
    for k in range(steps):
        for name, value in changes.get(k, []):
            slave, reference = endpoint(name)
            assert manipulator.slave_real_values(slave_index=slave, variable_references=[reference], values=[float(value)])
        assert execution.step(step_count=1), f"libcosim step {k} failed"
        rows.append([observer.last_real_values(slave_index=slave, variable_references=[reference])[0] for slave, reference in recorded])
    return np.array(rows), execution.status().current_time


def rig_wiring_problems(ssp_path, controller):
    """The rig's physically required connections that the SSD lacks: each bearing reads the
    displacement of its own station and pushes the rotor there (z to z, y to y), the controller
    reads the sensor beside each bearing (s5: amb_de, s11: amb_nde) and drives that bearing's
    coils. `rotorfmu system` checks ports, units, causality and axis letters; a bearing wired to
    the other bearing's station, or a connection left out (its input then keeps its start value 0,
    only a warning), passes those checks and would run, wrongly. Returns a list of messages."""
    with zipfile.ZipFile(ssp_path) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    present = set()
    for connection in re.finditer(r"<ssd:Connection\b([^>]*)>", ssd):
        attributes = dict(re.findall(r'(\w+)="([^"]*)"', connection.group(1)))
        present.add((f"{attributes['startElement']}.{attributes['startConnector']}", f"{attributes['endElement']}.{attributes['endConnector']}"))
    required = []
    for bearing, sensor in BEARINGS:
        for axis in "zy":
            required += [(f"rotor.{bearing}.r{axis}", f"{bearing}.r{axis}"), (f"{bearing}.F{axis}", f"rotor.{bearing}.F{axis}"),
                         (f"rotor.{sensor}.r{axis}", f"{controller}.{sensor}.r{axis}"), (f"{controller}.{bearing}.i_{axis}", f"{bearing}.i_{axis}")]
    return [f"{ssp_path}: the rig needs the connection {a} -> {b}" for a, b in required if (a, b) not in present]


def open_ssp(ssp_path):
    """Loads the rig from its SSP archive in libcosim, after checking its wiring (rig_wiring_problems)."""
    ssp_path = Path(ssp_path)
    execution, index, refs = load_ssp(ssp_path)
    controllers = sorted(set(index) - BEARING_INSTANCES)
    if len(controllers) != 1 or not BEARING_INSTANCES <= set(index):
        raise ValueError(f"{ssp_path}: expected instances rotor, amb_de, amb_nde and one controller, found {sorted(index)}")
    problems = rig_wiring_problems(ssp_path, controllers[0])
    if problems:
        raise ValueError("\n".join(problems))
    return OpenedSystem(execution, index, refs, ssp_step_seconds(ssp_path), controllers[0], ssp_path.stem, tuple(speed_inputs(ssp_path)))


def ssd_parameter_set(ssp_path):
    """The SSD's start values (ParameterBindings) as an fmpy ParameterSet: fmpy's simulate_ssp
    applies only the parameter set it is given, not the SSD's own bindings."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(ssp_path))  # validates SystemStructure.ssd against the SSP 1.0 schema
    parameters = [Parameter(name=f"{c.name}.{p.name}", type=p.type, value=float(p.value))
                  for c in ssd.system.elements for b in c.parameterBindings for v in b.parameterValues for p in v.parameters]
    return ParameterSet(parameters=parameters)


@dataclass
class MassLossRun:
    system: str
    omega: float
    duration: float
    mass_loss_time: float
    eccentricity: float  # [m] the step of disk4.eps
    time: np.ndarray  # [s] the end of each communication step
    values: np.ndarray  # one row per step, COLUMNS
    wall_seconds: float
    status: str = "ok"  # or "unstable"
    reason: str = ""
    extra: dict = field(default_factory=dict)
    contact_force: object = None  # [N] the radial force at the auxiliary bearing per step; None without one
    runner: str = "libcosim"  # or "rotorfmu simulate" (run_mass_loss_native)

    def column(self, name):
        return self.values[:, COLUMNS.index(name)]

    def radius(self, station):
        return np.hypot(self.column(f"{station}.rz"), self.column(f"{station}.ry"))

    @property
    def real_time_factor(self):
        return (self.time[-1] if len(self.time) else 0.0) / self.wall_seconds

    def revolution(self):
        return 2 * math.pi / self.omega

    def window_before(self):
        """The last two revolutions before the mass loss (the orbit it started from)."""
        return (self.time > self.mass_loss_time - 2 * self.revolution()) & (self.time <= self.mass_loss_time)

    def window_after(self):
        """The last two revolutions of the run: the response after the transient has had the
        longest time to settle (a lightly damped loop may still ring there: see overshoot)."""
        return self.time > self.time[-1] - 2 * self.revolution()

    def steady_amplitude_before(self, station):
        window = self.window_before()
        return float(self.radius(station)[window].max()) if window.any() else float("nan")

    def steady_amplitude_after(self, station):
        return float(self.radius(station)[self.window_after()].max())

    def peak_after(self, station):
        return float(self.radius(station)[self.time > self.mass_loss_time].max())

    def growth(self, station):
        """How much the orbit still grew over the last two revolutions, against the two before
        them, less 1: near 0 once settled; a slowly diverging loop (or a lightly damped mode
        still building up) shows here before it leaves the air gap."""
        earlier = (self.time > self.time[-1] - 4 * self.revolution()) & ~self.window_after()
        return self.steady_amplitude_after(station) / float(self.radius(station)[earlier].max()) - 1.0

    def overshoot(self, station):
        """Peak orbit radius after the mass loss over the steady one, less 1 (thesis 3.4.2)."""
        return self.peak_after(station) / self.steady_amplitude_after(station) - 1.0


class ProgressBar:
    """A one-line progress bar on stderr (the runs take from seconds to minutes)."""

    def __init__(self, total, label, width=30, stream=sys.stderr):
        self.total, self.label, self.width, self.stream = total, label, width, stream
        self.shown = -1
        self.start = time.perf_counter()

    def update(self, done):
        percent = int(100 * done / self.total)
        if percent == self.shown:
            return
        self.shown = percent
        filled = self.width * done // self.total
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {percent:3d}% {elapsed:5.1f} s")
        self.stream.flush()

    def close(self):
        self.stream.write("\n")
        self.stream.flush()


def run_mass_loss(system=DEFAULT_SYSTEM, omega=125.0, duration=2.0, mass_loss_time=0.5, mass_loss=MASS_LOSS_KG_M,
                  progress=True, opened=None):
    """Runs the mass-loss experiment; `system` is an SSP path, or `opened` an OpenedSystem built
    otherwise (the hand-wired reference). Records every communication step. A run that leaves the
    air gap, goes non-finite or whose step fails stops there with status "unstable"."""
    from libcosimpy.CosimManipulator import CosimManipulator

    if opened is None:
        opened = open_ssp(system)
    if not 0.0 <= mass_loss_time < duration:
        raise ValueError(f"the mass loss at {mass_loss_time} s is not within the run of {duration} s")
    manipulator = CosimManipulator.create_override()
    opened.execution.add_manipulator(manipulator=manipulator)
    rotor, refs = opened.index["rotor"], opened.refs["rotor"]
    eccentricity = mass_loss / disk_mass(MASS_LOSS_DISK)

    def override(variable, value):
        assert manipulator.slave_real_values(slave_index=rotor, variable_references=[refs[variable]], values=[value])

    dt = opened.step_seconds
    steps = int(round(duration / dt))
    loss_step = int(round(mass_loss_time / dt))
    # Held for the whole run (the override manipulator keeps it); the auxiliary bearing inside the
    # rotor FMU slips with this same input, and an LPV controller is scheduled on its own Omega,
    # set with it (docs/SYSTEMS.md, "Speed").
    opened.set_speed(manipulator, omega)

    def before_step(k):
        if k == loss_step:
            override(f"{MASS_LOSS_DISK}.eps", eccentricity)

    label = f"{opened.name} {omega:g} rad/s" if progress else None
    times, values, status, reason, wall, contact = record_steps(opened, steps, before_step, label)
    return MassLossRun(opened.name, omega, duration, mass_loss_time, eccentricity, times, values, wall, status, reason,
                       contact_force=contact)


def ssp_component_variables(ssp_path):
    """{instance name: the variable names of its FMU} of an SSP archive, read from each
    component's own modelDescription.xml inside it (as speed_inputs), without loading anything."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(ssp_path) as archive:
        ssd = ET.fromstring(archive.read("SystemStructure.ssd"))
        local = lambda element: element.tag.rsplit("}", 1)[-1]  # noqa: E731
        found = {}
        for component in (c for c in ssd.iter() if local(c) == "Component"):
            with zipfile.ZipFile(io.BytesIO(archive.read(component.get("source")))) as fmu:
                description = ET.fromstring(fmu.read("modelDescription.xml"))
            found[component.get("name")] = {v.get("name") for v in description.iter("ScalarVariable")}
    return found


def _rows_written(path, state):
    """Lines appended to the file at `path` since the last call (state: [offset, lines])."""
    try:
        with open(path, "rb") as fh:
            fh.seek(state[0])
            chunk = fh.read()
    except FileNotFoundError:
        return state[1]
    state[0] += len(chunk)
    state[1] += chunk.count(b"\n")
    return state[1]


def run_mass_loss_native(system=DEFAULT_SYSTEM, omega=125.0, duration=2.0, mass_loss_time=0.5, mass_loss=MASS_LOSS_KG_M,
                         progress=True, rotorfmu=ROOT / "target" / "release" / "rotorfmu"):
    """run_mass_loss on the same SSP archive, stepped and recorded by the project's own master,
    `rotorfmu simulate` (docs/SYSTEMS.md), instead of libcosim driven one step at a time from
    Python. The same FMUs, the same 0.1 ms step, the same Jacobi exchange, the same communication
    points and step sizes, and the changes before the same steps (every speed input before the
    first, disk4's eccentricity before the step that starts at the loss: --change, as the
    override manipulator in libcosim), so the same numbers to the last bit (tests/test_simulate.py
    for the force pulse, tests/test_main_job.py for this experiment, both against libcosim). The
    run has the same stops: it is cut after the first step that leaves the air gap or gives a
    non-finite value, status "unstable"; if the runner itself fails (an FMU refused a step), the
    experiment is run again in libcosim (run_mass_loss), whose report names the step. The
    real-time factor is that of the whole runner process (unpacking, loading and the rotor FMU's
    modal reduction included); the runner's own figure, from initialization on, is in
    run.extra["stepping_real_time_factor"]."""
    ssp = Path(system)
    variables = ssp_component_variables(ssp)
    controllers = sorted(set(variables) - BEARING_INSTANCES)
    if len(controllers) != 1 or not BEARING_INSTANCES <= set(variables):
        raise ValueError(f"{ssp}: expected instances rotor, amb_de, amb_nde and one controller, found {sorted(variables)}")
    problems = rig_wiring_problems(ssp, controllers[0])
    if problems:
        raise ValueError("\n".join(problems))
    if not 0.0 <= mass_loss_time < duration:
        raise ValueError(f"the mass loss at {mass_loss_time} s is not within the run of {duration} s")
    if not Path(rotorfmu).is_file():
        print(f"{rotorfmu}: not built (scripts/build-fmus); running in libcosim", file=sys.stderr)
        return run_mass_loss(ssp, omega, duration, mass_loss_time, mass_loss, progress)
    controller = controllers[0]
    dt = ssp_step_seconds(ssp)
    steps = int(round(duration / dt))
    loss_step = int(round(mass_loss_time / dt))
    eccentricity = mass_loss / disk_mass(MASS_LOSS_DISK)
    has_aux_bearing = CONTACT_FORCE in variables["rotor"]
    record = [f"rotor.{o}" for o in ROTOR_OUTPUTS] + [f"{controller}.{c}" for c in CURRENTS] + \
        ([f"rotor.{CONTACT_FORCE}"] if has_aux_bearing else [])
    label = f"{ssp.stem} {omega:g} rad/s" if progress else None
    with tempfile.TemporaryDirectory(prefix="rig-scenarios-") as tmp:
        out = Path(tmp) / "run.csv"
        command = [str(rotorfmu), "simulate", str(ssp), "--stop", repr(steps * dt), "--out", str(out), "--record", ",".join(record),
                   *speed_change_args(ssp, 0.0, omega), "--change", f"{loss_step * dt!r}:rotor.{MASS_LOSS_DISK}.eps={eccentricity!r}"]
        bar = ProgressBar(steps, label) if label else None
        start = time.perf_counter()
        with subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) as proc:
            if bar:
                state = [0, 0]
                while proc.poll() is None:
                    bar.update(min(max(_rows_written(out, state) - 2, 0), steps))  # header and row 0 first
                    time.sleep(0.02)
            stderr = proc.communicate()[1]
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            if bar:
                bar.close()
            print(f"rotorfmu simulate failed ({stderr.strip()}); running in libcosim", file=sys.stderr)
            return run_mass_loss(ssp, omega, duration, mass_loss_time, mass_loss, progress)
        table = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    if bar:
        bar.update(steps)
        bar.close()
    assert table.shape == (steps + 1, 1 + len(record)), (table.shape, steps)
    table = table[1:, 1:]  # row 0 is after initialization; libcosim's first row is after step 1
    values, contact = table[:, : len(COLUMNS)], (table[:, len(COLUMNS)] if has_aux_bearing else None)
    # The stops of record_steps, after the fact: the first row that is not finite or leaves the air gap.
    status, reason, done = "ok", "", steps
    displacements = np.abs(values[:, : len(ROTOR_OUTPUTS)])
    bad = ~np.all(np.isfinite(values), axis=1) | (np.nan_to_num(displacements, nan=np.inf).max(axis=1) > AIR_GAP)
    if bad.any():
        k = int(np.argmax(bad))
        done, status = k + 1, "unstable"
        if not np.all(np.isfinite(values[k])):
            reason = f"non-finite value at t = {(k + 1) * dt:.4f} s"
        else:
            worst = ROTOR_OUTPUTS[int(displacements[k].argmax())]
            reason = f"{worst} beyond the {AIR_GAP * 1e3:g} mm air gap at t = {(k + 1) * dt:.4f} s"
    match = re.search(r"\(([0-9.]+)x real time\)", stderr)
    extra = {"stepping_real_time_factor": float(match.group(1)) if match else float("nan")}
    return MassLossRun(ssp.stem, omega, duration, mass_loss_time, eccentricity, dt * np.arange(1, done + 1), values[:done], wall,
                       status, reason, extra=extra, contact_force=None if contact is None else contact[:done], runner="rotorfmu simulate")


def write_csv(run, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["time"] + COLUMNS)
        for t, row in zip(run.time, run.values):
            writer.writerow([f"{t:.6f}"] + [f"{v:.9e}" for v in row])
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    return plt


def plot_displacement(run, path):
    """Displacement over time at the two sensors and the non-driven end, both axes."""
    plt = _pyplot()
    stations = [("s5", "sensor s5 (driven end)"), ("s11", "sensor s11 (non-driven end)"), ("nde", "non-driven end (node 15)")]
    fig, axes = plt.subplots(len(stations), 1, figsize=(8, 7), sharex=True)
    for ax, (station, title) in zip(axes, stations):
        for axis in "zy":
            ax.plot(run.time, run.column(f"{station}.r{axis}") * 1e6, lw=0.6, label=f"r{axis}")
        ax.axvline(run.mass_loss_time, color="k", ls="--", lw=0.8)
        ax.set_ylabel("[um]")
        ax.set_title(title, fontsize=9)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{run.system}: mass loss {run.eccentricity * disk_mass() * 1e5:.0f} g cm on {MASS_LOSS_DISK} at "
                 f"{run.mass_loss_time:g} s, Omega = {run.omega:g} rad/s" + ("" if run.status == "ok" else f" ({run.status})"), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def plot_orbits(run, path):
    """Orbits (ry against rz) over the last two revolutions before the mass loss and of the run."""
    plt = _pyplot()
    stations = [("s5", "sensor s5"), ("s11", "sensor s11"), ("nde", "non-driven end")]
    fig, axes = plt.subplots(1, len(stations), figsize=(11, 4))
    for ax, (station, title) in zip(axes, stations):
        # The markers keep the orbit before the loss visible when it is a point (a balanced rotor).
        for window, label, marker in [(run.window_before(), "before", "o"), (run.window_after(), "after (end of run)", "")]:
            ax.plot(run.column(f"{station}.rz")[window] * 1e6, run.column(f"{station}.ry")[window] * 1e6, lw=0.8,
                    marker=marker, ms=3, markevery=50, label=label)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("rz [um]")
        ax.set_ylabel("ry [um]")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle(f"{run.system}, Omega = {run.omega:g} rad/s: orbits before and after the mass loss", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def summary(run, stations=("s5", "s11", "nde")):
    lines = [f"{run.system}, Omega = {run.omega:g} rad/s: {run.time[-1] if len(run.time) else 0:.3f} s simulated in "
             f"{run.wall_seconds:.2f} s wall clock, real-time factor {run.real_time_factor:.2f} (recording every step" +
             ("" if run.runner == "libcosim" else f"; {run.runner}, the whole process, "
              f"{run.extra.get('stepping_real_time_factor', float('nan')):.1f}x from initialization on") + ")"]
    if run.contact_force is not None:
        lines.append(f"  {contact_summary(run.time, run.contact_force)}")
    if run.status != "ok":
        lines.append(f"  UNSTABLE: {run.reason}")
        return "\n".join(lines)
    for station in stations:
        lines.append(f"  {station:>4}: steady orbit radius before {run.steady_amplitude_before(station) * 1e6:8.3f} um, "
                     f"after {run.steady_amplitude_after(station) * 1e6:8.3f} um, peak after {run.peak_after(station) * 1e6:8.3f} um "
                     f"(overshoot {run.overshoot(station) * 100:+.0f} %, still growing {run.growth(station) * 100:+.1f} % per two revolutions)")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--system", default=str(DEFAULT_SYSTEM), help="SSP archive of the rig (default: %(default)s)")
    ap.add_argument("--omega", type=float, default=125.0, help="rotor speed, held [rad/s] (default: %(default)s)")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated time [s] (default: %(default)s)")
    ap.add_argument("--mass-loss-time", type=float, default=0.5, help="time of the mass loss [s] (default: %(default)s)")
    ap.add_argument("--mass-loss", type=float, default=MASS_LOSS_KG_M, help="unbalance lost [kg m] (default: 200 g cm)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (default: %(default)s)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    ap.add_argument("--runner", choices=("rotorfmu", "libcosim"), default="rotorfmu",
                    help="master that steps the SSP: target/release/rotorfmu simulate (default), or libcosim stepped from "
                         "Python (about 20 times slower); the two agree to the bit (tests/test_main_job.py)")
    ap.add_argument("--check-libcosim", action="store_true",
                    help="run the experiment in libcosim as well and compare every recorded signal (fails beyond 1e-12 of its peak)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    experiment = (args.system, args.omega, args.duration, args.mass_loss_time, args.mass_loss)
    run = (run_mass_loss_native if args.runner == "rotorfmu" else run_mass_loss)(*experiment, progress=not args.no_progress)
    check = compare_runs(run, run_mass_loss(*experiment, progress=not args.no_progress)) if args.check_libcosim else None
    write_csv(run, out / "mass_loss.csv")
    plot_displacement(run, out / "displacement.png")
    if run.status == "ok":
        plot_orbits(run, out / "orbits.png")
    print(f"output folder: {out}")
    print(summary(run))
    if check is not None:
        print(f"  libcosim cross-check: {check[1]}")
        if not check[0]:
            return 1
    return 0 if run.status == "ok" else 1


def compare_runs(run, reference, relative_bound=1e-12):
    """(agree, one line): whether two runs of the same experiment (rotorfmu simulate and libcosim)
    have the same steps and status and every recorded signal within `relative_bound` of the
    reference's peak (rounding only: both masters hand the FMUs the same doubles, and agree to
    the bit where compared, tests/test_simulate.py)."""
    if run.values.shape != reference.values.shape or run.status != reference.status:
        return False, (f"differ: {run.runner} {run.status} after {len(run.time)} steps, {reference.runner} {reference.status} "
                       f"after {len(reference.time)} steps")
    worst, name = 0.0, COLUMNS[0]
    for column, signal in enumerate(COLUMNS):
        scale = np.abs(reference.values[:, column]).max()
        difference = np.abs(run.values[:, column] - reference.values[:, column]).max()
        relative = difference / scale if scale > 0 else difference
        if relative >= worst:
            worst, name = relative, signal
    if run.contact_force is not None or reference.contact_force is not None:
        if run.contact_force is None or reference.contact_force is None or not np.array_equal(run.contact_force > 0, reference.contact_force > 0):
            return False, "the contact force differs"
    agree = worst <= relative_bound
    return agree, (f"{'agrees' if agree else 'DIFFERS'} over {len(run.time)} steps: largest difference {worst:.3g} of the "
                   f"signal's peak ({name}){'' if worst else ', identical'}")

# --- Shared by the mass-loss, impulse, run-up and LTI-LPV scenarios (run_mass_loss, scenario_impulse, scenario_runup, scenario_lti_lpv) ---

def record_steps(opened, steps, before_step=None, label=None, observer=None, extra_rotor_outputs=()):
    """Steps an opened system `steps` times, recording COLUMNS after every step, then the rotor
    outputs `extra_rotor_outputs` (columns appended after COLUMNS); before_step(k)
    is called before step k (to change inputs through a manipulator). Stops when a displacement
    leaves the air gap, a value is not finite or a step fails. Returns (times, values, status,
    reason, wall seconds, contact force): the last the radial force at the node-15 auxiliary bearing
    after every step [N], or None if the rotor FMU has none (opened.has_aux_bearing)."""
    from libcosimpy.CosimObserver import CosimObserver

    ex, index, refs = opened.execution, opened.index, opened.refs
    if observer is None:
        observer = CosimObserver.create_last_value()
        ex.add_observer(observer=observer)
    rotor, controller = index["rotor"], index[opened.controller]
    rotor_refs = [refs["rotor"][o] for o in ROTOR_OUTPUTS]
    controller_refs = [refs[opened.controller][c] for c in CURRENTS]
    extra_refs = [refs["rotor"][o] for o in extra_rotor_outputs]
    dt = opened.step_seconds
    values = np.full((steps, len(COLUMNS) + len(extra_refs)), np.nan)
    contact_ref = [refs["rotor"][CONTACT_FORCE]] if opened.has_aux_bearing else None
    contact = np.full(steps, np.nan) if contact_ref else None
    status, reason, done = "ok", "", 0
    bar = ProgressBar(steps, label) if label else None
    start = time.perf_counter()
    for k in range(steps):
        if before_step is not None:
            before_step(k)
        try:
            stepped = ex.step(step_count=1)
        except Exception as error:  # libcosim turns an FMU's fmi2Error into an exception or False
            stepped, reason = False, f"step at t = {k * dt:.4f} s failed: {error}"
        if not stepped:
            status, reason = "unstable", reason or f"step at t = {k * dt:.4f} s failed (fmi error)"
            break
        values[k, : len(COLUMNS)] = observer.last_real_values(slave_index=rotor, variable_references=rotor_refs) + \
            observer.last_real_values(slave_index=controller, variable_references=controller_refs)
        if extra_refs:
            values[k, len(COLUMNS):] = observer.last_real_values(slave_index=rotor, variable_references=extra_refs)
        if contact_ref:
            contact[k] = observer.last_real_values(slave_index=rotor, variable_references=contact_ref)[0]
        done = k + 1
        if not np.all(np.isfinite(values[k])):
            status, reason = "unstable", f"non-finite value at t = {(k + 1) * dt:.4f} s"
            break
        displacements = values[k, : len(ROTOR_OUTPUTS)]
        if np.abs(displacements).max() > AIR_GAP:
            worst = ROTOR_OUTPUTS[int(np.abs(displacements).argmax())]
            status, reason = "unstable", f"{worst} beyond the {AIR_GAP * 1e3:g} mm air gap at t = {(k + 1) * dt:.4f} s"
            break
        if bar:
            bar.update(k + 1)
    wall = time.perf_counter() - start
    if bar:
        bar.close()
    return dt * np.arange(1, done + 1), values[:done], status, reason, wall, None if contact is None else contact[:done]


def contact_columns(times, contact_force):
    """A result table's columns on the node-15 auxiliary bearing: steps ending in contact, the
    first such time [s], the peak radial force [N] (empty where there is no bearing or no contact)."""
    if contact_force is None:
        return {"nde_contact_steps": "", "nde_first_contact_s": "", "nde_peak_contact_N": ""}
    touching = np.nonzero(contact_force > 0)[0]
    return {"nde_contact_steps": len(touching),
            "nde_first_contact_s": f"{times[touching[0]]:.4f}" if len(touching) else "",
            "nde_peak_contact_N": f"{contact_force[touching].max():.1f}" if len(touching) else ""}


def contact_summary(times, contact_force):
    """One line on the auxiliary bearing: how many steps ended in contact, the first, the peak force."""
    if contact_force is None:
        return "no auxiliary bearing in this rotor FMU"
    touching = np.nonzero(contact_force > 0)[0]
    if len(touching) == 0:
        return f"{AUX_BEARING} auxiliary bearing: no contact"
    return (f"{AUX_BEARING} auxiliary bearing: in contact at the end of {len(touching)} steps, the first at "
            f"t = {times[touching[0]]:.4f} s; peak radial force {contact_force[touching].max():.0f} N")


# The linear reference of the PD loop: the free rotor's receptances (`rotorfmu frf` on
# configs/rig.toml, the description rig_rotor.fmu is built from) closed by hand, per frequency,
# with the linearised bearing (2.10) F = LP(s) (k_s r + k_i i) and its low-pass (2.13), the PD
# law of the controller description as the controller FMU realises it, and the co-simulation's
# delays:
# - The controller samples at 8192 Hz and realises i = -(k_p + k_d s / (tau s + 1)) r with the
#   derivative filter by backward Euler (docs/CONTROLLER.md), its output held between samples.
#   Its frequency response is C(z) (1 - z^-1) / (s T_s), z = e^{s T_s}, with the derivative's
#   discrete equivalent (1 - (1 - a) / (1 - a z^-1)) / tau, a = tau / (tau + T_s), whose
#   low-frequency gain is exactly k_d: the loop has the designed d_MB = 3500 N s/m. (Until
#   2026-12-15 the filter was discretised by zero-order hold, a = e^{-T_s/tau}, which with
#   tau = 80 us < T_s = 122 us made the derivative gain (T_s/tau) / (1 - a) = 1.95 k_d: this
#   reference, measured against the FMU alone to 0.05 %, found it.)
# - Every input is held over a 0.1 ms communication step (a zero-order hold: h/2 of delay on
#   average): the bearing's own stiffness path rotor -> AMB -> rotor costs two holds, h; the
#   control path rotor -> controller -> AMB -> rotor three, 1.5 h.
# At Omega = 0 the planes decouple; at speed the system is isotropic, so a forward-whirling
# complex amplitude w = r_z + j r_y sees the scalar forward receptance H_zz + j H_yz (docs/RIG.md,
# "Reading Table 5.4"), and the +-45 deg sensor and bearing axes drop out (equal gains on both
# axes commute with the rotation).
RIG_ROTOR_DESCRIPTION = ROOT / "configs" / "rig.toml"
PD_DESCRIPTION = ROOT / "configs" / "rig-pd-controller.toml"
ROTORFMU = ROOT / "target" / "release" / "rotorfmu"


def receptances(sources, targets, speed, freqs_hz, rotor=RIG_ROTOR_DESCRIPTION):
    """{(target, source): forward receptance H_zz + j H_yz [m/N] at each frequency}, from
    `rotorfmu frf` (receptance_blocks)."""
    return {key: zz + 1j * yz for key, (zz, yz) in receptance_blocks(sources, targets, speed, freqs_hz, rotor).items()}


def pd_gains(description=PD_DESCRIPTION):
    """(k_p, k_d, tau, sample rate) of the PD law, equal for both bearings in the rig's description."""
    model = _read_toml(description)["model"]
    gains = {(law["k_p"], law["k_d"], law["tau"]) for law in model["pd"]}
    if len(gains) != 1:
        raise ValueError(f"{description}: the two PD laws differ; the linear reference assumes one")
    return gains.pop() + (float(model["sample_rate"]),)


def bearing_constants():
    """(k_i, k_s, omega_cut) of amb.fmu's bearing with i_g = 0 as in the rig's SSPs, (2.6), (2.11)."""
    p = _read_toml(ROOT / "configs" / "thesis-amb.toml")["parameters"]
    k_m = 4e-7 * math.pi * p["A_Fe"] * p["n_c"] ** 2 * math.cos(p["alpha_M"]) / 4  # (2.6)
    return 4 * k_m * p["i0"] / p["s0"] ** 2, 4 * k_m * p["i0"] ** 2 / p["s0"] ** 3, p["omega_cut"]  # (2.11), i_g = 0


def pd_loop_response(freqs_hz, speed, source, targets, step=1e-4, sampled=True):
    """Complex response w = r_z + j r_y per newton of a forward-rotating force at `source`
    (a z force alone at Omega = 0), at each target station, of the linear PD loop above:
    {target: array over freqs_hz}. sampled=False: the continuous PD and no co-simulation delays
    (the thesis's PD-equivalent bearing, but with the bearing's low-pass)."""
    k_p, k_d, tau, sample_rate = pd_gains()
    k_i, k_s, omega_cut = bearing_constants()
    magnets = [b for b, _ in BEARINGS]
    sensors = [s for _, s in BEARINGS]
    stations = sorted(set(targets) | set(magnets) | set(sensors))
    sources = sorted(set(magnets) | {source})
    H = receptances(sources, stations, speed, freqs_hz)
    s = 2j * math.pi * np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    low_pass = omega_cut / (s + omega_cut)
    if sampled:
        period = 1.0 / sample_rate
        z_inv = np.exp(-s * period)
        a = tau / (tau + period)
        derivative = (1 - (1 - a) / (1 - a * z_inv)) / tau
        hold = np.where(s == 0, 1.0, (1 - z_inv) / np.where(s == 0, 1.0, s * period))
        controller = (k_p + k_d * derivative) * hold * np.exp(-s * step / 2)
        bearing_delay = np.exp(-s * step)
    else:
        controller, bearing_delay = k_p + k_d * s / (tau * s + 1), 1.0
    g_stiffness = low_pass * bearing_delay * k_s  # force per metre at the magnet, (2.10)
    g_control = low_pass * bearing_delay * k_i * controller
    # F = g_s (Hb F + hb) - g_c (Hs F + hs): the bearing forces per newton at the source, one
    # 2 x 2 solve per frequency (Hb: magnets <- magnet forces, Hs: sensors <- magnet forces).
    Hb = np.stack([np.stack([H[(b, c)] for c in magnets], -1) for b in magnets], -2)
    Hs = np.stack([np.stack([H[(q, c)] for c in magnets], -1) for q in sensors], -2)
    hb = np.stack([H[(b, source)] for b in magnets], -1)
    hs = np.stack([H[(q, source)] for q in sensors], -1)
    system = np.eye(2) - g_stiffness[:, None, None] * Hb + g_control[:, None, None] * Hs
    forces = np.linalg.solve(system, (g_stiffness[:, None] * hb - g_control[:, None] * hs)[..., None])[..., 0]
    return {t: sum(H[(t, c)] * forces[:, i] for i, c in enumerate(magnets)) + H[(t, source)] for t in targets}



# --- The linear synchronous response of the rig under any sampled LTI controller law ---
# The same loop as pd_loop_response, with the controller a 4 x 4 transfer matrix instead of one
# scalar per axis: the H-infinity and LPV designs couple the axes and the bearings, so the loop
# is closed on the real (z, y) coordinates of both magnets. The free rotor is axisymmetric, so
# its receptance from a y force is that from a z force turned by 90 deg: the block (target <-
# source) is [[H_zz, -H_yz], [H_yz, H_zz]]. The controller reads each sensor in its measurement
# axes, u = R(a_s) (r_z, r_y), and drives bearing-axis currents, which the bearing turns back,
# F = LP(s) (k_s r + k_i R(a_b)^T i) (docs/CONTROLLER.md "Signals", docs/AMB.md; R(a) =
# [[cos a, sin a], [-sin a, cos a]]). The sampled law x_{k+1} = Phi x_k + Gamma u_k,
# i_k = C x_k + D u_k has the frequency response K(z) = C (z I - Phi)^-1 Gamma + D,
# z = e^{s T_s}, held between samples and over the co-simulation steps as in pd_loop_response.
CONTROLLER_INSTANCES = ("pd", "hinf", "lpv")


@dataclass
class SampledLaw:
    """A controller's difference equation at one speed (what the controller FMU runs there)."""

    phi: np.ndarray
    gamma: np.ndarray
    c: np.ndarray
    d: np.ndarray
    period: float  # [s] the sample period T_s
    sensor_angles: tuple  # axis_angle of each sensor [rad], in input order
    sensors: tuple  # sensor station names, in input order
    actuators: tuple  # actuator (bearing) names, in output order

    def frequency_response(self, freqs_hz):
        """K(e^{j w T_s}) at each frequency: array (n, outputs, inputs)."""
        z = np.exp(2j * math.pi * np.atleast_1d(np.asarray(freqs_hz, dtype=float)) * self.period)
        eye = np.eye(self.phi.shape[0])
        return np.stack([self.c @ np.linalg.solve(zk * eye - self.phi, self.gamma) + self.d for zk in z])


def controller_description_in_ssp(ssp_path):
    """The controller description packed in the SSP's controller FMU (resources/description.toml),
    the very file the FMU runs: (instance name, parsed toml)."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(ssp_path) as archive:
        ssd = ET.fromstring(archive.read("SystemStructure.ssd"))
        for component in (c for c in ssd.iter() if c.tag.rsplit("}", 1)[-1] == "Component"):
            if component.get("name") in CONTROLLER_INSTANCES:
                with zipfile.ZipFile(io.BytesIO(archive.read(component.get("source")))) as fmu:
                    return component.get("name"), tomllib.loads(fmu.read("resources/description.toml").decode())
    raise ValueError(f"{ssp_path}: no controller component named one of {CONTROLLER_INSTANCES}")


def _zoh(a, b, period):
    """Zero-order-hold discretisation (Phi, Gamma) = (e^{A T}, int_0^T e^{A t} dt B), from the
    exponential of the augmented matrix [[A, B], [0, 0]] T."""
    from scipy.linalg import expm

    n, m = a.shape[0], b.shape[1]
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n], augmented[:n, n:] = a, b
    exponential = expm(augmented * period)
    return exponential[:n, :n], exponential[:n, n:]


def _lti_matrices(where, table, inputs, outputs):
    a, b, c, d = (np.array(table[k], dtype=float) for k in "ABCD")
    n = a.shape[0]
    if a.shape != (n, n) or b.shape != (n, inputs) or c.shape != (outputs, n) or d.shape != (outputs, inputs):
        raise ValueError(f"{where}: A, B, C, D of shapes {a.shape}, {b.shape}, {c.shape}, {d.shape}; expected "
                         f"({n}, {n}), ({n}, {inputs}), ({outputs}, {n}), ({outputs}, {inputs})")
    return a, b, c, d


def sampled_law(description, omega, where="controller description"):
    """The sampled law of a controller description (parsed toml) at the speed `omega` [rad/s], as
    rotorsim::controller::Controller::sampled_law_at forms it: [[model.pd]] by backward Euler (the
    derivative filter's state x_{k-1}: Phi = a, Gamma = 1 - a, C = k_d a / tau, D = -(k_p + k_d a /
    tau), a = tau / (tau + T_s), per axis; docs/CONTROLLER.md), [model.state_space] (continuous) by
    zero-order hold, [model.lpv] as the convex combination (3.41) of the zero-order-hold discretised
    vertices at `omega`, weight (omega - Omega_i) / (Omega_{i+1} - Omega_i) on the upper
    neighbour, clamped outside the vertex speeds."""
    model = description["model"]
    if "sample_rate" not in model:
        raise ValueError(f"{where}: no model.sample_rate; the linear reference is for sampled laws")
    period = 1.0 / float(model["sample_rate"])
    sensors = tuple(s["name"] for s in model["sensors"])
    angles = tuple(float(s.get("axis_angle", -math.pi / 4)) for s in model["sensors"])
    actuators = tuple(a["name"] for a in model["actuators"])
    inputs, outputs = 2 * len(sensors), 2 * len(actuators)
    if any(model.get(k) for k in ("recovery",)) or any(a.get("output", "current") != "current" for a in model["actuators"]):
        raise ValueError(f"{where}: contact recovery or force outputs are not part of the linear reference")
    if "pd" in model:
        order = outputs
        phi, gamma, c, d = np.zeros((order, order)), np.zeros((order, inputs)), np.zeros((outputs, order)), np.zeros((outputs, inputs))
        for law in model["pd"]:
            if float(law.get("k_i", 0.0)) != 0.0:
                raise ValueError(f"{where}: a PD law with an integrator (k_i = {law['k_i']}) is not part of the linear reference")
            actuator, sensor = actuators.index(law["actuator"]), sensors.index(law["sensor"])
            a = law["tau"] / (law["tau"] + period)
            for axis in range(2):
                x, r = 2 * actuator + axis, 2 * sensor + axis
                phi[x, x], gamma[x, r] = a, 1 - a
                c[x, x], d[x, r] = law["k_d"] * a / law["tau"], -(law["k_p"] + law["k_d"] * a / law["tau"])
        return SampledLaw(phi, gamma, c, d, period, angles, sensors, actuators)
    if "state_space" in model:
        table = model["state_space"]
        a, b, c, d = _lti_matrices(f"{where}: model.state_space", table, inputs, outputs)
        if table.get("domain", "continuous") == "discrete":
            return SampledLaw(a, b, c, d, period, angles, sensors, actuators)
        phi, gamma = _zoh(a, b, period)
        return SampledLaw(phi, gamma, c, d, period, angles, sensors, actuators)
    if "lpv" in model:
        speeds = [float(v) for v in model["lpv"]["speeds"]]
        vertices = model["lpv"]["vertices"]
        if len(speeds) != len(vertices) or speeds != sorted(speeds):
            raise ValueError(f"{where}: model.lpv.speeds {speeds} must rise and name each of the {len(vertices)} vertices")
        i = max(0, min(int(np.searchsorted(speeds, omega, side="right")) - 1, len(speeds) - 2))
        weight = min(1.0, max(0.0, (omega - speeds[i]) / (speeds[i + 1] - speeds[i]))) if len(speeds) > 1 else 0.0
        laws = []
        for k in (i, min(i + 1, len(speeds) - 1)):
            a, b, c, d = _lti_matrices(f"{where}: model.lpv.vertices[{k}]", vertices[k], inputs, outputs)
            phi, gamma = _zoh(a, b, period)
            laws.append((phi, gamma, c, d))
        mixed = [(1 - weight) * p + weight * q for p, q in zip(*laws)]
        return SampledLaw(*mixed, period, angles, sensors, actuators)
    raise ValueError(f"{where}: no controller law (model.pd, model.state_space or model.lpv)")


def receptance_blocks(sources, targets, speed, freqs_hz, rotor=RIG_ROTOR_DESCRIPTION):
    """{(target, source): (H_zz, H_yz)} [m/N] at each frequency from `rotorfmu frf`: the z and y
    response to a z force (receptances() combines them into the forward receptance); one call of
    `rotorfmu frf` per pair, two at a time."""
    import subprocess
    import tempfile

    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    # frf takes an even grid START:STOP:N; the scenarios ask for even grids or single points.
    if len(freqs_hz) > 1 and not np.allclose(np.diff(freqs_hz), freqs_hz[1] - freqs_hz[0], rtol=1e-9, atol=0):
        raise ValueError("receptances: the frequencies must form an even grid")
    grid = f"{float(freqs_hz[0])!r}:{float(freqs_hz[-1])!r}:{len(freqs_hz)}"
    result = {}
    with tempfile.TemporaryDirectory() as folder:
        jobs = [((target, source), Path(folder) / f"{source}-{target}.csv") for source in sources for target in targets]
        for i in range(0, len(jobs), 2):
            running = []
            for key, path in jobs[i:i + 2]:
                command = [str(ROTORFMU), "frf", str(rotor), "--from", key[1], "--to", key[0], "--speed", repr(float(speed)),
                           "--freqs", grid, "--csv", str(path)]
                running.append((key, path, subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)))
            for key, path, process in running:
                _, error = process.communicate()
                if process.returncode != 0:
                    raise RuntimeError(f"rotorfmu frf {key[1]} -> {key[0]} failed: {error.strip()}")
                data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
                result[key] = (data[:, 1] + 1j * data[:, 2], data[:, 3] + 1j * data[:, 4])
    return result


def _axis_rotation(angles):
    """Block-diagonal R(a) per station: station (z, y) -> measurement or bearing axes."""
    out = np.zeros((2 * len(angles), 2 * len(angles)))
    for k, a in enumerate(angles):
        out[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]]
    return out


def law_loop_response(freqs_hz, speed, source, targets, law, step=1e-4, bearing_angle=None):
    """Phasors (p_z, p_y) [m/N] at each target station of the linear loop closed with the sampled
    controller law `law` (SampledLaw), for a forward-rotating unit force at `source`,
    f_z = cos(w t), f_y = sin(w t) (the phasor (1, -j)), at each frequency: {target: (p_z, p_y)},
    the displacement r_z = Re(p_z e^{j w t}). For a law that is isotropic (PD), p_y = -j p_z and
    p_z is pd_loop_response's forward receptance."""
    k_i, k_s, omega_cut = bearing_constants()
    if bearing_angle is None:
        bearing_angle = float(_read_toml(ROOT / "configs" / "thesis-amb.toml")["parameters"]["axis_angle"])
    magnets = list(law.actuators)
    sensors = list(law.sensors)
    if sorted(magnets) != sorted(b for b, _ in BEARINGS):
        raise ValueError(f"law_loop_response: the law drives {magnets}; the rig's bearings are {[b for b, _ in BEARINGS]}")
    stations = sorted(set(targets) | set(magnets) | set(sensors))
    H = receptance_blocks(sorted(set(magnets) | {source}), stations, speed, freqs_hz)
    freqs_hz = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    s = 2j * math.pi * freqs_hz
    n = len(freqs_hz)

    def block(target, origin):  # (n, 2, 2): (z, y) at target <- (z, y) force at origin
        zz, yz = H[(target, origin)]
        return np.stack([np.stack([zz, -yz], -1), np.stack([yz, zz], -1)], -2)

    def blocks(rows, columns):
        return np.concatenate([np.concatenate([block(r, c) for c in columns], -1) for r in rows], -2)

    unit_force = np.array([1.0, -1j])
    Hb, Hs = blocks(magnets, magnets), blocks(sensors, magnets)
    hb, hs = blocks(magnets, [source]) @ unit_force, blocks(sensors, [source]) @ unit_force
    period = law.period
    z_inv = np.exp(-s * period)
    hold = np.where(s == 0, 1.0, (1 - z_inv) / np.where(s == 0, 1.0, s * period))
    low_pass = omega_cut / (s + omega_cut)
    bearing_delay = np.exp(-s * step)
    sensor_rotation, bearing_rotation = _axis_rotation(law.sensor_angles), _axis_rotation([bearing_angle] * len(magnets))
    K = law.frequency_response(freqs_hz) * (hold * np.exp(-s * step / 2))[:, None, None]
    control = (low_pass * bearing_delay * k_i)[:, None, None] * (bearing_rotation.T @ K @ sensor_rotation)
    g_stiffness = (low_pass * bearing_delay * k_s)[:, None, None]
    system = np.eye(2 * len(magnets)) - g_stiffness * Hb - control @ Hs
    forces = np.linalg.solve(system, (g_stiffness[..., 0] * hb + (control @ hs[..., None])[..., 0])[..., None])[..., 0]
    out = {}
    for t in targets:
        p = (blocks([t], magnets) @ forces[..., None])[..., 0] + blocks([t], [source]) @ unit_force
        out[t] = (p[:, 0], p[:, 1])
    return out


def mean_orbit_radius(p_z, p_y, samples=360):
    """Mean over a revolution of the radius of the orbit r = Re((p_z, p_y) e^{j w t}) (an ellipse;
    a circle of radius |p_z| when p_y = -j p_z)."""
    phase = np.exp(2j * math.pi * np.arange(samples) / samples)
    p_z, p_y = np.atleast_1d(p_z), np.atleast_1d(p_y)
    return np.hypot((p_z[:, None] * phase).real, (p_y[:, None] * phase).real).mean(axis=1)

