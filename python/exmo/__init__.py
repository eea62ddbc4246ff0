"""exmo: programming the work motions of a hydraulic backhoe excavator (docs/python.md).

A thin binding of exmo's C++ library (L. Plonecki's method): machines and their kinematics over
numpy arrays, programs planned into set-point tables, and plans simulated under the paper's PI
position control.

    import exmo
    machine = exmo.load_machine("exact")
    pose = machine.fk(cylinders=[1.2, 1.2, 1.2])        # tip (2.207879, 0.127090) m
    plan = exmo.plan("examples/ptp1-fig1.yaml")         # or a dict with the file's keys
    plan.table["boom"], plan.summary["duration"]
    run = exmo.simulate("examples/ptp1-fig1.yaml", faults=[{"kind": "estop", "at": "3 s"}])
    profile = exmo.site_profile("examples/site/design.xml", "Subgrade", easting="5123.4 m",
                                northing="8765.2 m", elevation="102.5 m", heading="63 deg")

Every error the input causes is an exmo.Error (a ValueError) naming the key at fault; a file that
cannot be opened raises the OSError Python's open() does (FileNotFoundError, IsADirectoryError).
"""

from __future__ import annotations

# Private names, so that dir(exmo) shows exmo's API and nothing it happens to use.
import functools as _functools
import json as _json
import os as _os
import typing as _t

del annotations  # the __future__ feature's name; the import has done its work

__all__ = [
    "Error",
    "Machine",
    "Plan",
    "Simulation",
    "load_machine",
    "plan",
    "preset_names",
    "simulate",
    "site_profile",
]


class Error(ValueError):
    """An error the input caused: the message is the line `exmo` prints.

    Attributes:
        kind: "syntax", "key", "value", "unsupported" (the input cannot be read as given),
            "unreachable" or "limit" (it was read, and no motion within the limits does it).
        key: the key path at fault ("points[1]", "tip[3]", "simulation.seed"), or None.
        file: the file (or origin, "program") it came from, or None.
        line: the 1-based line in `file`, or None when not known.
        value, limit: the value at fault and the limit it broke (SI), or None.
    """

    def __init__(self, message: str, kind: str = "value", key: _t.Optional[str] = None,
                 file: _t.Optional[str] = None, line: _t.Optional[int] = None,
                 value: _t.Optional[float] = None, limit: _t.Optional[float] = None) -> None:
        super().__init__(message)
        self.kind = kind
        self.key = key
        self.file = file
        self.line = line
        self.value = value
        self.limit = limit

    @property
    def infeasible(self) -> bool:
        """Whether the input was read and cannot be done within the limits."""
        return self.kind in ("unreachable", "limit")


from . import _exmo  # noqa: E402  (Error must exist first: the module raises it)

_exmo._set_error_type(Error)

__version__: str = _exmo.__version__  # CMakeLists.txt's project(exmo VERSION ...)

Machine = _exmo.Machine


def preset_names() -> list:
    """The names of the bundled machine presets, sorted."""
    return _exmo.preset_names()


def load_machine(name_or_path: _t.Union[str, _os.PathLike]) -> Machine:
    """Loads a preset by name ("exact") or a machine file (a path, or a name ending in .yaml).

    Raises exmo.Error for an unknown preset or a bad file, FileNotFoundError for a missing one.
    """
    return _exmo.Machine(name_or_path)


def _source(program: _t.Any) -> _t.Any:
    """A program as the C++ side reads it: a path, or a dict as JSON text (machine paths
    relative to the working directory)."""
    if isinstance(program, (str, _os.PathLike)):
        return _exmo._Source(_os.fspath(program), False)
    if isinstance(program, _t.Mapping):
        try:
            text = _json.dumps(program, allow_nan=False, default=_json_default)
        except (TypeError, ValueError) as error:
            raise Error(f"program: cannot be written as JSON: {error}", kind="syntax",
                        key=None, file="program") from None
        return _exmo._Source(text, True, _os.getcwd())
    raise Error("program: expected a dict with a program file's keys or a path",
                kind="syntax", file="program")


def _json_default(value: _t.Any) -> _t.Any:
    # numpy scalars and arrays, as their Python values
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a number, string, list or dict")


class Plan:
    """A planned program: its validated set-point table and summary (what `exmo plan` writes).

    Attributes:
        table: a dict of numpy arrays, exactly setpoints.csv's columns in its order.
        summary: a dict, as summary.json.
    """

    def __init__(self, core: _t.Any) -> None:
        self._core = core

    @_functools.cached_property
    def table(self) -> dict:
        return self._core.table

    @_functools.cached_property
    def summary(self) -> dict:
        return _json.loads(self._core.summary_json)

    @property
    def columns(self) -> list:
        """setpoints.csv's column names, in order."""
        return list(self.table)

    def to_dataframe(self) -> _t.Any:
        """The table as a pandas DataFrame (needs pandas)."""
        import pandas  # only when asked for

        return pandas.DataFrame(self.table)

    def write(self, directory: _t.Union[str, _os.PathLike],
              format: _t.Optional[str] = None) -> None:
        """Writes what `exmo plan --out DIR [--format ros|json]` writes: setpoints.csv,
        summary.json, report.html and, with format "ros" or "json", trajectory.yaml or
        trajectory.json."""
        self._core.write(_os.fspath(directory), format)

    def __repr__(self) -> str:
        s = self.summary
        return (f"<exmo.Plan {s['method']} on {s['machine']}: {s['duration']:.3f} s, "
                f"{s['samples']} set points>")


class Simulation:
    """A program planned and run closed loop as `exmo simulate` runs it.

    Attributes:
        plan: the Plan that was simulated.
        tracking: a dict of numpy arrays, exactly tracking.csv's columns in its order
            (flow_shared as booleans).
        metrics: a dict, as metrics.json.
        events: a list of dicts {time, kind, detail}, as metrics.json's events.
    """

    def __init__(self, core: _t.Any) -> None:
        self._core = core
        self.plan = Plan(core.plan)

    @_functools.cached_property
    def tracking(self) -> dict:
        return self._core.tracking

    @_functools.cached_property
    def metrics(self) -> dict:
        return _json.loads(self._core.metrics_json)

    @_functools.cached_property
    def events(self) -> list:
        return self._core.events

    def to_dataframe(self) -> _t.Any:
        """The tracking table as a pandas DataFrame (needs pandas)."""
        import pandas

        return pandas.DataFrame(self.tracking)

    def write(self, directory: _t.Union[str, _os.PathLike]) -> None:
        """Writes what `exmo simulate --out DIR` writes: the plan's files with Fig. 6 in the
        report, tracking.csv and metrics.json."""
        self._core.write(_os.fspath(directory))

    def __repr__(self) -> str:
        return f"<exmo.Simulation of {self.plan!r}, {len(self.events)} events>"


def plan(program: _t.Union[_t.Mapping, str, _os.PathLike],
         current: _t.Optional[_t.Sequence[_t.Union[float, str]]] = None) -> Plan:
    """Plans a program by its method, as `exmo plan` does.

    program: a dict with a program file's keys (docs/formats.md; machine paths relative to the
    working directory) or the path of a program file (YAML or JSON). current: the fixture's
    present position b, a, k in the program's space, for PTP2's `start: current` (numbers in SI,
    or strings with units). The GIL is released while planning. Raises exmo.Error (placed by
    its key path in a dict, by its line in a file), or an OSError for a file that cannot be
    opened.
    """
    return Plan(_exmo._plan(_source(program), current))


def _fault_text(fault: _t.Any, i: int) -> str:
    if isinstance(fault, str):
        return fault
    if isinstance(fault, _t.Mapping):
        try:
            return _json.dumps(fault, default=_json_default)
        except (TypeError, ValueError) as error:
            raise Error(f"faults[{i}]: {error}", key=f"faults[{i}]") from None
    raise Error(f"faults[{i}]: expected a dict such as {{'kind': 'estop', 'at': '3 s'}}",
                key=f"faults[{i}]")


def simulate(program: _t.Union[_t.Mapping, str, _os.PathLike], faults: _t.Iterable[_t.Any] = (),
             current: _t.Optional[_t.Sequence[_t.Union[float, str]]] = None,
             **options: _t.Any) -> Simulation:
    """Plans a program and runs it through the simulated drives under PI control, as
    `exmo simulate` does.

    faults: dicts (or their YAML text) as the program's `faults` entries, added to the
    program's own, e.g. {"kind": "valve_stuck", "drive": "bucket", "at": "3 s"}.
    options, over the program's `simulation` section: feedforward (bool, default True; False is
    the paper's PI alone), time_scaling (bool, default True), settle_time (s or "2 s"), seed
    (positive int), gravity (bool), cutting_resistance (N/m or "5 kN/m").
    The GIL is released while planning and simulating. Raises exmo.Error.
    """
    texts = [_fault_text(fault, i) for i, fault in enumerate(faults)]
    return Simulation(_exmo._simulate(_source(program), current, texts, options))


def site_profile(design: _t.Union[str, _os.PathLike], surface: str, *,
                 easting: _t.Union[float, str], northing: _t.Union[float, str],
                 elevation: _t.Union[float, str], heading: _t.Union[float, str],
                 existing: _t.Optional[str] = None,
                 from_x: _t.Optional[_t.Union[float, str]] = None,
                 to_x: _t.Optional[_t.Union[float, str]] = None,
                 step: _t.Union[float, str] = "0.1 m") -> dict:
    """The LandXML surface `surface` of `design` cut by the arm plane, as `exmo site profile`
    prints it (docs/site.md).

    easting, northing, elevation: the boom foot on the site grid; heading: the azimuth of the
    arm plane's +x, clockwise from north (numbers in SI, or strings with units: "5123.4 m",
    "16800 usft", "63 deg"). existing: the existing ground's surface in the same file. Stations
    run from from_x to to_x (default: where the plane enters and leaves the design) every step,
    and to_x itself. Returns a dict of numpy arrays "x", "design" and "existing", m in the
    machine frame, NaN where there is no surface. Raises exmo.Error, or an OSError for a file
    that cannot be opened.
    """
    return _exmo._site_profile(_os.fspath(design), surface, easting, northing, elevation,
                               heading, existing, from_x, to_x, step)
