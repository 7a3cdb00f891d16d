"""tandemtune from Python: the pipeline of the command line, with numpy arrays out.

    import tandemtune as tt
    s = tt.Scenario()                      # the embedded paper scenario
    s["follower.p_z"] = 150                # any key of the schema, by its dotted name
    r = tt.simulate(s, mass=2.0)           # r.status, r.metrics, r.t, r.signals["err_z_m"]
    t = tt.table(s, masses="0:0.25:5")     # the adaptation table; t.records["pz_opt_rpm_per_N"]
    model = tt.fit(t)                      # the Takagi-Sugeno schedule; model(masses) vectorised
    tt.export(model, header="pz_schedule.hpp")
    v = tt.validate(model, s)              # the schedule against P_Z = 200 and the optimum

The functions take the command line's options as keywords and give the same results: a result's
`csv` is byte for byte the file the command writes, and `records` is that file as a dict of numpy
arrays (one per column; `pandas.DataFrame(result.records)` makes a frame). The long ones release
the GIL while they run, call `progress(stage, done, total)` when given one, and stop on Ctrl-C
(KeyboardInterrupt). A bad input raises ValueError (KeyError for an unknown scenario key) with the
command line's message, naming the keyword instead of the flag. docs/python.md is the reference.
"""

import csv as _csv
import io as _io
import os as _os
import warnings as _warnings

from . import _tandemtune as _core

__version__ = _core.__version__
__all__ = [
    "Scenario", "Model", "SimulationResult", "SweepResult", "TableResult", "ValidationResult",
    "AnalysisResult", "CalibrationResult", "TandemtuneWarning", "simulate", "sweep", "table",
    "fit", "export", "validate", "analyze", "calibrate", "schema", "records",
]


class TandemtuneWarning(UserWarning):
    """What the command line prints as `tandemtune: warning: ...`."""


def _warn(lines):
    for line in lines:
        _warnings.warn(line, TandemtuneWarning, stacklevel=3)


def records(csv_text):
    """A CSV text as a dict of numpy arrays, one per column in order: float64 where every cell
    is a number (nan and inf included), str otherwise."""
    import numpy as np
    rows = list(_csv.reader(_io.StringIO(csv_text)))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(header):
        cells = [row[j] for row in body]
        try:
            out[name] = np.array([float(c) for c in cells], dtype=np.float64)
        except ValueError:
            out[name] = np.array(cells, dtype=str)
    return out


def _read(path, kind):
    """The file's bytes, read as the command line reads a file of this kind: at most its size
    limit (docs/reliability.md), refused before reading when larger; OSError when unreadable."""
    return _core._read(_os.fspath(path), kind)


def _write(path, text, label="path", inputs=()):
    """Writes `text` to `path` as the command line writes an output: a regular file or none yet,
    not one of `inputs` ((label, path) pairs), atomically."""
    _core._write_outputs([(label, _os.fspath(path), text)], list(inputs))


# --------------------------------------------------------------------------------------------
# The scenario.

def schema():
    """Every scenario key: {key: {unit, description, type, lower, upper, lower_open,
    upper_open, range, choices, default}}, in the order of the YAML file."""
    return _core._schema()


class Scenario:
    """A scenario: every parameter of the model and the numerics, by its dotted key.

    Scenario() is the embedded paper scenario; Scenario.load(path) and Scenario.from_yaml(text)
    read YAML on top of it (any subset of the keys). s[key] reads a value (float, int, or the
    choice's name), s[key] = value sets one, checked against the schema: an unknown key raises
    KeyError, a bad value ValueError, each with the command line's message."""

    def __init__(self):
        self._s = _core._Scenario()
        self.source = "(the embedded scenario)"

    @classmethod
    def _wrap(cls, core, source):
        s = cls.__new__(cls)
        s._s, s.source = core, source
        return s

    @classmethod
    def from_yaml(cls, text):
        """The scenario of a YAML text (a mapping of any subset of the keys)."""
        return cls._wrap(_core._Scenario.from_yaml(text), "(yaml text)")

    @classmethod
    def load(cls, path):
        """The scenario of a YAML file; ValueError names the file and the line."""
        path = _os.fspath(path)
        return cls._wrap(_core._Scenario.from_yaml(_read(path, "scenario"), path), path)

    def to_yaml(self):
        """Every key with its value and unit, as `tandemtune scenario` writes it."""
        return self._s.to_yaml()

    def save(self, path):
        """Writes to_yaml() to `path` atomically."""
        _write(path, self.to_yaml())

    def __getitem__(self, key):
        return self._s.get(key)

    def __setitem__(self, key, value):
        self._s.set(key, value)

    def __contains__(self, key):
        return key in self.keys()

    def keys(self):
        return _core._Scenario.keys()

    def __iter__(self):
        return iter(self.keys())

    def items(self):
        return [(k, self[k]) for k in self.keys()]

    def copy(self):
        return Scenario._wrap(self._s.copy(), self.source)

    def __copy__(self):  # copy.copy: a scenario of its own, never one sharing the original's values
        return self.copy()

    def __deepcopy__(self, memo):
        return self.copy()

    def set(self, **values):
        """A copy with keys set, the dots of a key written as double underscores:
        s.set(follower__p_z=150, payload__mass=2)."""
        out = self.copy()
        for k, v in values.items():
            out[k.replace("__", ".")] = v
        return out

    def validate(self):
        """Raises ValueError when the scenario as a whole is invalid (the runs check it too)."""
        self._s.validate()

    def hash(self):
        """The scenario's identity: the same values, the same hash (a model's provenance)."""
        return self._s.hash()

    def differs(self, other):
        """The keys whose values differ from `other`'s, in schema order."""
        return self._s.differing_keys(other._s)

    def __eq__(self, other):
        return isinstance(other, Scenario) and not self.differs(other)

    def __repr__(self):
        changed = self.differs(Scenario())
        return "Scenario(%s)" % ", ".join("%s=%r" % (k, self[k]) for k in changed)


def _scenario(scenario, overrides):
    s = Scenario() if scenario is None else scenario
    if not isinstance(s, Scenario):
        raise TypeError("scenario: expected a tandemtune.Scenario, got %s" % type(s).__name__)
    s = s.copy()
    for name, key, value in overrides:
        if value is not None:
            s._s.set(key, value, name)
    return s


def _mc(samples, seed, objective=None):
    return [("samples", "monte_carlo.samples", samples), ("seed", "monte_carlo.seed", seed),
            ("objective", "tuning.objective", objective)]


# --------------------------------------------------------------------------------------------
# One run.

class _Signals(dict):
    """The columns by their full names ("err_z_m"), and by the names without their unit ("err_z")."""

    def __missing__(self, name):
        for key in self:
            if key.rsplit("_", 1)[0] == name:
                return self[key]
        raise KeyError("%s: no signal of this run (the signals: %s)" % (name, ", ".join(self)))


class SimulationResult:
    """One closed-loop run: status ("ok", "diverged", ...), reason, metrics (peak_abs, max, min,
    rms, iae, final of Err_z [m, m*s]), t [s] and signals (name -> numpy array, the columns of
    `simulate --out`; signals["err_z"] is signals["err_z_m"]), csv (that file's bytes), report (simulate's console summary) and, with
    Monte Carlo, monte_carlo (the samples' summary)."""

    def __init__(self, d):
        self._series = d.pop("series")
        self.__dict__.update(d)
        self.ok = self.status == "ok"

    @property
    def t(self):
        return self._series.t()

    @property
    def signals(self):
        values = self._series.values()
        return _Signals((name, values[:, j]) for j, name in enumerate(self._series.names))

    @property
    def csv(self):
        return self._series.csv

    def __repr__(self):
        return "SimulationResult(status=%r, peak_abs=%.9g m)" % (self.status,
                                                                  self.metrics["peak_abs"])


def simulate(scenario=None, *, mass=None, pz=None, integrator=None, samples=None, seed=None,
             objective=None, progress=None):
    """One closed-loop run of `scenario` (default: the embedded one), as `tandemtune simulate`:
    mass [kg], pz [rpm/N] and integrator override the scenario's; samples and seed ask for Monte
    Carlo samples besides the nominal run (docs/robust.md). Returns a SimulationResult."""
    s = _scenario(scenario, [("mass", "payload.mass", mass), ("pz", "follower.p_z", pz),
                             ("integrator", "simulation.integrator", integrator)]
                  + _mc(samples, seed, objective))
    return SimulationResult(_core._simulate(s._s, progress))


# --------------------------------------------------------------------------------------------
# The grid jobs.

def _values(name, v):
    if v is None or isinstance(v, str):
        return v
    try:
        return ",".join(repr(float(x)) for x in v)
    except TypeError:
        raise TypeError("%s: expected a range text 'a:step:b', 'a,b,c' or a sequence of numbers"
                        % name) from None


def _keyed(name, v):
    """'key=values' from a text or a (key, values) pair."""
    if v is None or isinstance(v, str):
        return v
    key, values = v
    return "%s=%s" % (key, _values(name, values))


def _grid(by, masses, pz, gain, sweep):
    gains = [] if gain is None else [gain] if isinstance(gain, (str, tuple)) else list(gain)
    sweeps = [] if sweep is None else [sweep] if isinstance(sweep, (str, tuple)) else list(sweep)
    return _core._GridArgs(_keyed("by", by), _values("masses", masses), _values("pz", pz),
                           [_keyed("gain", g) for g in gains], [_keyed("sweep", w) for w in sweeps])


class _CsvResult:
    def __init__(self, d):
        _warn(d.pop("warnings"))
        self.__dict__.update(d)

    @property
    def records(self):
        """csv as a dict of numpy arrays, one per column."""
        return records(self.csv)

    def save(self, path):
        """Writes csv to `path` atomically."""
        _write(path, self.csv)

    def __repr__(self):
        return "%s(%d rows)" % (type(self).__name__, max(0, self.csv.count("\n") - 1))


class SweepResult(_CsvResult):
    """`tandemtune sweep`'s results: csv (the --out file's bytes), records, summary (threads,
    counts, times)."""


class TableResult(_CsvResult):
    """`tandemtune table`'s results: csv and records (the table), sweep_csv and sweep_records
    (the sweep of the same runs, as --sweep-out), summary."""

    @property
    def sweep_records(self):
        return records(self.sweep_csv)


class ValidationResult(_CsvResult):
    """`tandemtune validate`'s results: csv, records, verdict (its console lines), summary, and
    acceptance: the verdict against the scenario's acceptance limits (docs/model.md §12) as a
    dict, passed (bool), the counts, the limits, what was judged and each failure; the same as
    the summary file's "acceptance"."""

    def __init__(self, d):
        import json as _json

        d["acceptance"] = _json.loads(d["acceptance"])
        super().__init__(d)


class AnalysisResult(_CsvResult):
    """`tandemtune analyze`'s results: csv, records, points, stable (how many), untrusted (how
    many linearisations cannot be judged), worst_real (the right-most real part of the trusted
    ones [1/s]), states, wall_s."""


def sweep(scenario=None, *, masses=None, pz=None, by=None, gain=None, sweep=None, samples=None,
          seed=None, objective=None, threads=None, progress=None):
    """The closed loop at every grid point, as `tandemtune sweep`.

    masses / pz: the values of payload.mass [kg] and follower.p_z [rpm/N] ("a:step:b", "a,b,c" or
    a sequence of numbers; default 0:0.25:5 and 40:5:210); by / gain: another scheduling variable
    or gain as "key=values" or (key, values); sweep: further parameters, one or a list of those.
    samples, seed, objective: Monte Carlo (docs/robust.md). threads: default all cores."""
    s = _scenario(scenario, _mc(samples, seed, objective))
    return SweepResult(_core._sweep(s._s, _grid(by, masses, pz, gain, sweep), threads, progress))


def table(scenario=None, *, masses=None, pz=None, by=None, gain=None, samples=None, seed=None,
          objective=None, xtol=None, ftol=None, max_evals=None, threads=None, progress=None):
    """The adaptation table, as `tandemtune table`: the best gain per value of the scheduling
    variable, grid then NLopt-refined (xtol [the gain's unit], ftol [m], max_evals; None: the
    command line's defaults, 1e-3, 0 and 200). gain may be
    a list for a table of several gains refined jointly; the rest as sweep()."""
    s = _scenario(scenario, _mc(samples, seed, objective))
    return TableResult(_core._table(s._s, _grid(by, masses, pz, gain, None), xtol, ftol,
                                    max_evals, threads, progress))


def analyze(scenario=None, *, masses=None, pz=None, by=None, gain=None, sweep=None,
            tolerance=1e-4, threads=None, progress=None):
    """The closed loop linearised at hover at every grid point, as `tandemtune analyze`:
    its eigenvalues' summary (tolerance [1/s]: |lambda| below it counts as neutral)."""
    s = _scenario(scenario, [])
    return AnalysisResult(_core._analyze(s._s, _grid(by, masses, pz, gain, sweep), tolerance,
                                         threads, progress))


# --------------------------------------------------------------------------------------------
# The schedule.

class Model:
    """A fitted schedule (`tandemtune fit`'s model.json): model(x) is the gain at the scheduling
    variable x (a number or any numpy array, vectorised; x is clamped to the domain). A model of
    several gains gives one more axis, the gains in `gains` order."""

    def __init__(self, core, source="(python)"):
        self._m, self.source = core, source

    @classmethod
    def from_json(cls, text):
        return cls(_core._Schedule.from_json(text), "(json text)")

    @classmethod
    def load(cls, path):
        path = _os.fspath(path)
        return cls(_core._Schedule.from_json(_read(path, "model"), path), path)

    def to_json(self):
        """The model file's bytes, as `tandemtune fit` writes them."""
        return self._m.to_json()

    def save(self, path):
        _write(path, self.to_json())

    def __call__(self, x):
        import numpy as np
        a = np.asarray(x, dtype=np.float64)
        y = self._m.evaluate(a)
        return float(y) if a.ndim == 0 and y.ndim == 0 else y

    @property
    def input(self):
        """(key, unit) of the scheduling variable."""
        return self._m.input()

    @property
    def gains(self):
        return self._m.gains()

    @property
    def units(self):
        return self._m.units()

    @property
    def domain(self):
        return self._m.domain()

    @property
    def fit_reports(self):
        """Per gain: form, points, rmse, max_abs_error, loo_rmse [the gain's unit], ..."""
        return self._m.fit_reports()

    def report(self, table_name="(table)"):
        """`tandemtune fit`'s console summary."""
        return self._m.report(table_name)

    def __eq__(self, other):
        return isinstance(other, Model) and self._m == other._m

    def __repr__(self):
        r = self.fit_reports[0]
        return "Model(%s on %s, %s, rmse %.4g)" % (",".join(self.gains), self.input[0], r["form"],
                                                   r["rmse"])


def _table_text(table):
    if isinstance(table, TableResult):
        return table.csv, "(table)"
    if isinstance(table, str) and "\n" in table:
        return table, "(csv text)"
    path = _os.fspath(table)
    return _read(path, "table"), path


def fit(table, *, form="ts", rules=None, membership="partition", restarts=None, smoothing=None,
        loo="auto", scenario=None, keep_at_bound=False, progress=None):
    """The gain schedule of an adaptation table, as `tandemtune fit`. table: a TableResult, a
    path, or the CSV's text. form: ts, analytic (needs scenario), poly:N or lut:N; the rest as
    fit's flags (None: their defaults, 6 rules, 20 restarts, smoothing 1e-6). Returns a Model."""
    text, name = _table_text(table)
    s = None if scenario is None else _scenario(scenario, [])
    d = _core._fit(text, name, form, rules, membership, restarts, smoothing, loo,
                   None if s is None else s._s, "" if s is None else s.source, keep_at_bound,
                   progress)
    _warn(d["warnings"])
    return Model(d["set"])


def _model(model):
    if isinstance(model, Model):
        return model
    return Model.load(model)


def export(model, *, header=None, fis=None, fll=None, name=None, single_precision=False,
           nan_output=None):
    """The schedule as a self-contained C++ header, a MATLAB/Octave .fis and a fuzzylite .fll, as
    `tandemtune export`. Each of header, fis, fll is a path to write (atomically) or True for the
    text only. nan_output (`--nan-output`): what a NaN input returns, a number for a model of one
    gain or {gain key: number}, each inside the table's gain range (default: the output at the
    domain's lower end). Returns {"header": text, ...} for those asked for."""
    m = _model(model)
    asked = [(k, v) for k, v in (("header", header), ("fis", fis), ("fll", fll))
             if v is not None and v is not False]
    if not asked:
        raise ValueError("export: give at least one of header, fis, fll")
    texts = _core._export(m._m, [k for k, _ in asked], name, single_precision, nan_output)
    # As the command line: every output checked against the model read and against each other
    # before any is written, then all of them or none.
    outputs = [(kind, _os.fspath(target), texts[kind]) for kind, target in asked if target is not True]
    if outputs:
        inputs = [("model", m.source)] if _os.path.exists(m.source) else []
        _core._write_outputs(outputs, inputs)
    return texts


def validate(model, scenario=None, *, masses=None, by=None, pz=None, gain=None, fixed=None,
             samples=None, seed=None, objective=None, xtol=None, ftol=None, max_evals=None,
             threads=None, progress=None):
    """The schedule in closed loop against a fixed gain (fixed; default P_Z = 200 rpm/N) and the
    per-value optimum, as `tandemtune validate` (default values: 50 steps over the model's
    domain; pz or gain: the grid the optimum is searched over). model: a Model or a path to a
    model file."""
    m = _model(model)
    s = _scenario(scenario, _mc(samples, seed, objective))
    return ValidationResult(_core._validate(m._m, m.source, s._s,
                                            _grid(by, masses, pz, gain, None), fixed, xtol,
                                            ftol, max_evals, threads, progress))


# --------------------------------------------------------------------------------------------
# Calibration.

class CalibrationResult:
    """`tandemtune calibrate`'s results: scenario (the calibrated Scenario), estimate and
    standard_error ({key: value}), correlation, singular_values, identifiability, cost,
    initial_cost, per_target_rms, residuals_csv / residuals, profile_csv / profile, report
    (report.md without figures), evaluations, iterations, termination."""

    def __init__(self, d):
        _warn(d.pop("warnings"))
        d["scenario"] = Scenario._wrap(d["scenario"], "(calibrated)")
        self.__dict__.update(d)

    @property
    def residuals(self):
        return records(self.residuals_csv)

    @property
    def profile(self):
        return records(self.profile_csv)


def _target(t):
    """("kind", path[, weight]) or the command line's "kind=FILE[@WEIGHT]"."""
    if isinstance(t, str):
        kind, _, rest = t.partition("=")
        path, at, weight = rest.rpartition("@")
        path, weight = (path, float(weight)) if at else (rest, 1.0)
        t = (kind, path, weight)
    kind, path, weight = (tuple(t) + (1.0,))[:3]
    path = _os.fspath(path)
    return _core._TargetArg(kind, path, _read(path, "target"), float(weight))


def calibrate(targets, params, scenario=None, *, starts=4, max_iterations=50, step=1e-3,
              gains="40:5:210", samples=None, seed=None, threads=None, progress=None):
    """The scenario's unknown parameters fitted to measured data, as `tandemtune calibrate`.
    targets: ("sweep" | "table" | "timeseries", path[, weight]) or "kind=FILE[@WEIGHT]", one or a
    list; params: "KEY=LO:HI" or "KEY=LO:HI:log", one or a list. Returns a CalibrationResult."""
    targets = [targets] if isinstance(targets, (str, tuple)) else list(targets)
    params = [params] if isinstance(params, str) else list(params)
    s = _scenario(scenario, _mc(samples, seed))
    return CalibrationResult(_core._calibrate(s._s, [_target(t) for t in targets], params,
                                              starts, max_iterations, step,
                                              _values("gains", gains), threads, progress))
