"""tandemtune from Python: the pipeline of the command line, with numpy arrays out.

    import tandemtune as tt
    s = tt.Scenario()                      # the embedded paper scenario
    s["follower.p_z"] = 150                # any key of the schema, by its dotted name
    r = tt.simulate(s, mass=2.0)           # r.status, r.metrics, r.t, r.signals["err_z_m"]
    t = tt.table(s, masses=[0.5, 1, 2])    # the adaptation table; t.table["pz_opt_rpm_per_N"]
    model = tt.fit(t)                      # the Takagi-Sugeno schedule; model(masses) vectorised
    tt.export(model, header="pz_schedule.hpp")
    v = tt.validate(model, s)              # the schedule against P_Z = 200 and the optimum
    c = tt.tune_schedule(t, forms="poly:1,lut:3")  # forms compared: c.comparison, c.recommended
    tt.run(s, out="out/paper")             # the whole pipeline into one folder, with its figures

Every function and class is the C++ module's (help() shows each one's keywords, their defaults,
which are the library's, and what it returns). A result's table has its columns as numpy arrays
and to_csv(), byte for byte the file the command writes. The long calls release the GIL while
they run, call `progress(stage, done, total)` when given one, and stop on Ctrl-C
(KeyboardInterrupt). A bad input raises ValueError (KeyError for an unknown scenario key,
TypeError for a value of the wrong type) with the command line's message, naming the keyword
instead of the flag. docs/python.md is the reference.
"""

import os as _os
import subprocess as _subprocess
import sys as _sys

from . import _tandemtune as _core
from ._tandemtune import (AnalysisResult, CalibrationResult, Model, PlotResult, RunResult,
                          Scenario, Signals, SimulationResult, StudyCase, StudyResult, SweepResult,
                          Table, TableResult, TandemtuneWarning, TuneScheduleResult,
                          ValidationResult, analyze, calibrate, export, fit, plot, run, schema,
                          simulate, study, sweep, table, tune_schedule, validate)

__version__ = _core.__version__
__all__ = [
    "Scenario", "Model", "Table", "Signals", "SimulationResult", "SweepResult", "TableResult",
    "ValidationResult", "AnalysisResult", "CalibrationResult", "RunResult", "StudyResult",
    "StudyCase", "PlotResult", "TuneScheduleResult", "TandemtuneWarning", "simulate", "sweep",
    "table", "fit", "export", "validate", "analyze", "calibrate", "tune_schedule", "run", "plot",
    "study", "schema",
]


def _script(name):
    """A plotting script: $TANDEMTUNE_PLOT_SCRIPT (plot.py only), else the installed one
    (<prefix>/share/tandemtune/, beside this package's <prefix>/lib/...), else the source tree's
    scripts/, as the command line finds them."""
    env = _os.environ.get("TANDEMTUNE_PLOT_SCRIPT")
    if env and name == "plot.py":
        return env
    here = _os.path.dirname(_os.path.abspath(__file__))
    prefix = here
    for _ in range(4):  # <prefix>/lib/pythonX.Y/dist-packages/tandemtune
        prefix = _os.path.dirname(prefix)
    installed = _os.path.join(prefix, "share", "tandemtune", name)
    if _os.path.exists(installed):
        return installed
    return _os.path.join(_core._source_dir, "scripts", name)


def _draw(name, folder):
    """Runs the plotting script `name` on `folder` with this interpreter, as the command line runs
    it (no shell): (the figures/... it drew, matplotlib's version). ValueError when it refuses an
    input (exit code 2), RuntimeError when it fails otherwise; called by the module's jobs."""
    path = _script(name)
    if not _os.path.exists(path):
        raise RuntimeError("plot script %s not found" % path)
    p = _subprocess.run([_sys.executable, path, folder], stdout=_subprocess.PIPE,
                        stderr=_subprocess.STDOUT, text=True, errors="replace")
    lines = p.stdout.splitlines()
    if p.returncode == 2:
        at = p.stdout.find("error: ")
        raise ValueError((p.stdout if at < 0 else p.stdout[at + 7:]).split("\n")[0])
    if p.returncode != 0:
        how = ("exit code %d" % p.returncode) if p.returncode > 0 else "killed by a signal"
        last = lines[-1].strip() if lines else ""
        raise RuntimeError("the plot script failed (%s, %s): %s" % (name, how, last[:300]))
    figures = [line for line in lines if line.startswith("figures/")]
    matplotlib = next((line[11:] for line in lines if line.startswith("matplotlib ")), "")
    return figures, matplotlib
