"""robosched from Python: simulate, sweep, validate, learn and generalize (docs/python.md).

Every function runs the same C++ code as the command line and returns what the command prints,
as Python values: numbers are read from the CLI's own output text, so they are identical.
Bad input raises ValueError with the CLI's message. The GIL is released while C++ runs.
"""

import csv
import io
import json
import os

from . import _core

__version__ = _core.__version__
__all__ = ["simulate", "sweep", "validate", "learn", "generalize", "RunResult", "Behavior"]

_PROCESS_INT = {"preemptions"}
_PROCESS_TEXT = {"process", "behavior"}


def _path(p):
    return os.fspath(p)


def _number(text):
    return None if text == "" else float(text)


class RunResult:
    """One simulation: the `run --format json` totals, `processes` (the `run --format csv`
    columns, seconds as float, an unfinished process's terminated_s/flow_s None) and `trace`
    (time_s, process, behavior, event, detail)."""

    def __init__(self, json_text, csv_text, trace_csv):
        self._summary = json.loads(json_text)
        self.scheduler = self._summary["scheduler"]
        self.outcome = self._summary["outcome"]
        self.total_s = float(self._summary["total_s"])
        self.switches = int(self._summary["context_switches"])
        self.mean_flow_s = float(self._summary["mean_flow_s"])
        self.mean_wait_s = float(self._summary["mean_wait_s"])
        self.report = list(self._summary["report"])
        self.processes = []
        for row in csv.DictReader(io.StringIO(csv_text)):
            self.processes.append({
                k: (v if k in _PROCESS_TEXT else int(v) if k in _PROCESS_INT else _number(v))
                for k, v in row.items()
            })
        self.trace = []
        for row in csv.DictReader(io.StringIO(trace_csv)):
            row["time_s"] = float(row["time_s"])
            self.trace.append(row)

    def to_pandas(self):
        """The processes as a pandas DataFrame (one row per process, the CSV's columns)."""
        import pandas
        return pandas.DataFrame(self.processes)

    def __repr__(self):
        return (f"RunResult(scheduler={self.scheduler!r}, outcome={self.outcome!r}, "
                f"total_s={self.total_s}, switches={self.switches})")


def simulate(scenario, scheduler=None, quantum_s=None, physics=False):
    """`robosched run SCENARIO [--scheduler S] [--quantum Q] [--physics]` -> RunResult."""
    return RunResult(*_core.simulate(_path(scenario), scheduler, quantum_s, bool(physics)))


def sweep(sweep_file, jobs=1, points=None, progress=None):
    """`robosched sweep SWEEP -o RESULTS.csv [--jobs J] [--points FROM:TO]` -> pandas DataFrame
    with the results CSV's columns, in point order. `points`: "FROM:TO" or (from, to).
    `progress(done, total)` is called as rows come in."""
    import pandas
    if points is not None and not isinstance(points, str):
        lo, hi = points
        points = f"{'' if lo is None else int(lo)}:{'' if hi is None else int(hi)}"
    text = _core.sweep(_path(sweep_file), int(jobs), points, progress)
    return pandas.read_csv(io.StringIO(text))


def _obstacle(o):
    if isinstance(o, str):
        return o
    return ",".join(repr(float(v)) for v in o)


def validate(scenario, scheduler=None, quantum_s=None, obstacles=()):
    """`robosched validate SCENARIO --report R.json` -> the report as a dict. `obstacles`:
    boxes (x, y, z, sx, sy, sz) in metres, or the CLI's "x,y,z,sx,sy,sz" strings."""
    text = _core.validate(_path(scenario), scheduler, quantum_s, [_obstacle(o) for o in obstacles])
    return json.loads(text)


class Behavior:
    """A behavior (from learn, or a behavior YAML file)."""

    def __init__(self, name, yaml_text, source="<learned>"):
        self.name = name
        self.yaml = yaml_text
        self._source = source

    @classmethod
    def load(cls, path):
        path = _path(path)
        if not os.path.isfile(path):
            raise ValueError(f"BEHAVIOR: File does not exist: {path}")
        with open(path, encoding="utf-8") as f:
            text = f.read()
        return cls(os.path.splitext(os.path.basename(path))[0], text, path)

    def save(self, path):
        """Writes the behavior YAML (what `robosched learn -o PATH` writes)."""
        with open(_path(path), "w", encoding="utf-8") as f:
            f.write(self.yaml)

    def __repr__(self):
        return f"Behavior(name={self.name!r})"


def learn(demo_csv, scene_yaml, name=None):
    """`robosched learn DEMO --scene SCENE -o OUT --name NAME` -> Behavior. The name defaults
    to the demonstration's folder (demos/pick_red/demo.csv -> pick_red)."""
    n, text = _core.learn(_path(demo_csv), _path(scene_yaml), name)
    return Behavior(n, text)


def _shift(item):
    if isinstance(item, str):
        return item
    ident, values = item
    return ident + "=" + ",".join(repr(float(v)) for v in values)


def generalize(behavior, scene_yaml, shifts=(), transform=None,
               blend_window_s=_core.DEFAULT_BLEND_WINDOW_S):
    """`robosched generalize BEHAVIOR --scene SCENE [--shift ID=dx,dy,dz,dyaw_deg]...` -> numpy
    array (N x 9: t, x, y, z, qw, qx, qy, qz, gripper; s, m). `behavior`: a Behavior or a YAML
    path; `shifts`: {id: (dx, dy, dz, dyaw_deg)}, (id, values) pairs or the CLI's strings;
    `transform`: (dx, dy, dz, yaw_deg) or "dx,dy,dz,yaw_deg"."""
    import numpy
    if not isinstance(behavior, Behavior):
        behavior = Behavior.load(behavior)
    if isinstance(shifts, dict):
        shifts = list(shifts.items())
    if transform is not None and not isinstance(transform, str):
        transform = ",".join(repr(float(v)) for v in transform)
    text = _core.generalize(behavior.yaml, behavior._source, _path(scene_yaml),
                            [_shift(s) for s in shifts], transform, float(blend_window_s))
    return numpy.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
