"""Run the project's systems in process from Python, at native speed.

    import rotorfmu
    sim = rotorfmu.System("target/ssp/rig_pd.ssp")         # or a system FMU, rig_pd_system.fmu
    sim.set("amb_de.i_g", 0.0)                              # start values of later runs
    result = sim.run(0.5, changes=[(0.1, "rotor.nde.Fz", 100.0)], record=["rotor.nde.rz"])
    result["time"], result["rotor.nde.rz"]                  # numpy arrays, row 0 after initialization

The SSP's FMUs are not loaded: the system's parts are the project's own models (their
description files are read from the FMUs in the archive), stepped in process by the system
FMU's runner (crate fmu-system), so the FMUs must be the project's. A `System` keeps its parts
between runs; each `run` starts them afresh. Results equal `rotorfmu simulate` of the same SSP
with the same `--set` and `--change` bit for bit. Errors of the models are raised as
`RuntimeError` with their message; unknown variables as `KeyError`.
"""

import zipfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from . import _native

__all__ = ["System", "system_description"]

_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}


def _toml_string(text):
    """A TOML basic string (the description texts contain quotes and newlines)."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r").replace("\t", "\\t")
    return f'"{escaped}"'


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def system_description(ssp_path):
    """The system FMU description (`fmu = "system"`) of an SSP archive written by
    `rotorfmu system`, what `rotorfmu system X.toml --fmu` writes into a system FMU: each
    component's own description (resources/description.toml of its FMU), the SSD's start
    values, connections and step. Also returns the default recorded outputs (every connected
    output, as `rotorfmu simulate`) and the default stop time."""
    ssp_path = Path(ssp_path)
    if not ssp_path.is_file():
        raise FileNotFoundError(f"{ssp_path}: no such SSP archive")
    try:
        archive = zipfile.ZipFile(ssp_path)
    except zipfile.BadZipFile as e:
        raise ValueError(f"{ssp_path}: not an SSP archive: {e}") from None
    with archive:
        try:
            ssd = ElementTree.fromstring(archive.read("SystemStructure.ssd"))
        except KeyError:
            raise ValueError(f"{ssp_path}: no SystemStructure.ssd") from None
        algorithm = ssd.find(".//osp:FixedStepAlgorithm", _NS)
        if algorithm is None:
            raise ValueError(f"{ssp_path}: no osp:FixedStepAlgorithm baseStepSize (the step)")
        step = float(algorithm.get("baseStepSize"))
        experiment = ssd.find("ssd:DefaultExperiment", _NS)
        stop = float(experiment.get("stopTime", step)) if experiment is not None else step
        components = []
        for component in ssd.iterfind("ssd:System/ssd:Elements/ssd:Component", _NS):
            name, source = component.get("name"), component.get("source")
            try:
                with zipfile.ZipFile(archive.open(source)) as fmu:
                    description = fmu.read("resources/description.toml").decode()
            except KeyError:
                raise ValueError(f"{ssp_path}: component '{name}' ({source}) is not one of the project's FMUs (no resources/description.toml)") from None
            starts = []
            for parameter in component.iterfind(".//ssv:ParameterSet/ssv:Parameters/ssv:Parameter", _NS):
                element = next(iter(parameter))
                kind, raw = element.tag.split("}")[1], element.get("value")
                value = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true"}[kind](raw)
                starts.append((parameter.get("name"), value))
            components.append((name, description, starts))
        connections = [
            (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
            for c in ssd.iterfind("ssd:System/ssd:Connections/ssd:Connection", _NS)
        ]
    lines = ['fmu = "system"', f"model_name = {_toml_string(ssp_path.stem)}", "[model]", f"step = {step!r}", f"stop = {stop!r}"]
    lines.append("connections = [" + ", ".join(_toml_string(f"{a}.{o} -> {b}.{i}") for a, o, b, i in connections) + "]")
    for name, description, starts in components:
        lines += ["[[model.components]]", f"name = {_toml_string(name)}", f"description = {_toml_string(description)}"]
        if starts:
            lines.append("[model.components.start]")
            lines += [f"{_toml_string(k)} = {_toml_value(v)}" for k, v in starts]
    recorded = []
    for a, o, _, _ in connections:
        if f"{a}.{o}" not in recorded:
            recorded.append(f"{a}.{o}")
    return "\n".join(lines) + "\n", recorded, stop


class System:
    """A system, loaded once and run many times (see the module doc)."""

    def __init__(self, path):
        path = Path(path)
        if path.suffix == ".fmu":
            if not path.is_file():
                raise FileNotFoundError(f"{path}: no such FMU")
            with zipfile.ZipFile(path) as fmu:
                text = fmu.read("resources/description.toml").decode()
            self._recorded = None
            self.stop = None
        else:
            text, self._recorded, self.stop = system_description(path)
        self._native = _native.System(text)
        self.step = self._native.step
        self._variables = {name: (causality, kind, start) for name, causality, kind, start in self._native.variables()}
        if self._recorded is None:
            self._recorded = [n for n, (c, _, _) in self._variables.items() if c == "output"]
            self.stop = 1.0
        self._starts = {}

    def variables(self):
        """{name: (causality, type, start)} of every variable: the components' parameters and
        unconnected inputs and their outputs, as "component.variable"."""
        return dict(self._variables)

    def _known(self, name):
        if name not in self._variables:
            raise KeyError(f"'{name}' is not a variable of this system (System.variables() lists them)")
        return name

    def set(self, name, value):
        """A start value for the following runs (a parameter or an input)."""
        causality = self._variables[self._known(name)][0]
        if causality not in ("parameter", "input"):
            raise ValueError(f"'{name}' is a {causality}; only parameters and inputs are set")
        self._starts[name] = float(value)

    def reset(self):
        """Forgets the values given by `set`: the next run starts from the SSP's start values."""
        self._starts = {}

    def _steps(self, duration):
        steps = round(duration / self.step)
        if steps < 0 or abs(steps * self.step - duration) > 1e-9 * max(1.0, abs(duration)):
            raise ValueError(f"duration {duration} s is not a whole number of the system's step {self.step} s")
        return steps

    def _changes(self, changes, offset):
        """(time, name, value) -> (step index, name, value): the first step that starts at or after
        the time (to a thousandth of a step), as `rotorfmu simulate --change`."""
        out = []
        for t, name, value in changes or []:
            self._known(name)
            index = max(0, int(np.ceil((t - offset) / self.step - 1e-3)))
            out.append((index, name, float(value)))
        return out

    def _table(self, raw, record):
        table = np.frombuffer(raw, dtype="<f8").reshape(-1, len(record) + 1)
        result = {"time": table[:, 0].copy()}
        for column, name in enumerate(record, start=1):
            result[name] = table[:, column].copy()
        return result

    def run(self, stop=None, changes=None, record=None):
        """Runs from time 0 to `stop` (default: the SSP's stop time) with the start values given
        by `set`, and `changes` [(time, "component.variable", value)] set before the step that
        starts at that time. Returns {"time": ..., name: ...} of numpy arrays for `record`
        (default: every connected output); row 0 is after initialization."""
        stop = self.stop if stop is None else stop
        record = list(self._recorded if record is None else record)
        for name in record:
            self._known(name)
        raw = self._native.run(self._steps(stop), list(self._starts.items()), self._changes(changes, 0.0), record)
        return self._table(raw, record)

    def resume(self, duration, changes=None, record=None):
        """Goes on from the current state (after `run` or `set_state`) for `duration`; rows after
        each step (no row for the state it starts from)."""
        record = list(self._recorded if record is None else record)
        for name in record:
            self._known(name)
        raw = self._native.resume(self._steps(duration), self._changes(changes, self._native.time), record)
        return self._table(raw, record)

    @property
    def time(self):
        return self._native.time

    def get_state(self):
        """The state of every part, for `set_state` (branching runs)."""
        return self._native.get_state()

    def set_state(self, state):
        self._native.set_state(state)
