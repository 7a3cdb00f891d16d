"""Keywords fill the libraries' option structs (their defaults, their checks, their fields' names
in the messages); results are documented classes with numpy columns; run, plot and study write
the command line's folders."""
import os
import pydoc

import numpy as np
import pytest

import tandemtune as tt
from conftest import assert_table_is_its_csv, csv_columns, read

RESULTS = [tt.Table, tt.Signals, tt.SimulationResult, tt.SweepResult, tt.TableResult,
           tt.ValidationResult, tt.AnalysisResult, tt.CalibrationResult, tt.RunResult,
           tt.StudyResult, tt.StudyCase, tt.PlotResult, tt.TuneScheduleResult, tt.Scenario,
           tt.Model]
FUNCTIONS = [tt.simulate, tt.sweep, tt.table, tt.fit, tt.export, tt.validate, tt.analyze,
             tt.calibrate, tt.tune_schedule, tt.run, tt.plot, tt.study, tt.schema]


@pytest.mark.parametrize("obj", RESULTS + FUNCTIONS, ids=lambda o: o.__name__)
def test_help_shows_real_documentation(obj):
    text = pydoc.render_doc(obj, renderer=pydoc.plaintext)
    assert obj.__doc__ and len(obj.__doc__.strip()) > 40, obj.__name__
    assert obj.__doc__.strip().splitlines()[0] in text


def test_the_defaults_are_the_structs_and_shown_by_help():
    # RefineOptions, TsFitOptions, CalibrationOptions, RunFolderOptions: their defaults.
    assert "xtol: float = 0.001" in tt.table.__doc__ and "max_evals: int = 200" in tt.table.__doc__
    assert "rules: int = 6" in tt.fit.__doc__ and "restarts: int = 20" in tt.fit.__doc__
    assert "smoothing: float = 1e-06" in tt.fit.__doc__ and "loo: str = 'auto'" in tt.fit.__doc__
    assert "starts: int = 4" in tt.calibrate.__doc__
    assert "fixed: float = 200.0" in tt.run.__doc__ and "tolerance: float = 0.0001" in tt.study.__doc__
    for table in ("sweep.csv", "table.csv"):
        assert table in tt.plot.__doc__


def test_lists_of_numbers_are_the_values_themselves():
    by_text = tt.sweep(masses="0.5,1.5", pz="100:50:200", threads=1)
    by_list = tt.sweep(masses=[0.5, 1.5], pz=np.array([100.0, 150.0, 200.0]), threads=1)
    assert by_list.to_csv() == by_text.to_csv()
    assert_table_is_its_csv(by_list.table)
    assert by_list.table["mass_kg"].tolist() == [0.5] * 3 + [1.5] * 3
    assert by_list.table["pz_rpm_per_N"].tolist() == [100, 150, 200] * 2
    # A keyed axis as (key, list) and as the command line's text.
    a = tt.sweep(masses=[1], pz=[150], sweep=("follower.d_z", [0, 0.5]), threads=1)
    b = tt.sweep(masses="1", pz="150", sweep="follower.d_z=0,0.5", threads=1)
    assert a.to_csv() == b.to_csv()


@pytest.mark.parametrize("call,error,text", [
    (lambda: tt.sweep(masses=[-1]), ValueError, "masses: "),
    (lambda: tt.sweep(pz=[100, 100]), ValueError, "pz: value 100 is given twice"),
    (lambda: tt.sweep(masses=[]), ValueError, "masses: empty list of values"),
    (lambda: tt.sweep(masses=["a"]), TypeError, "masses: expected"),
    (lambda: tt.sweep(masses=[True]), TypeError, "masses: expected"),
    (lambda: tt.sweep(sweep=("follower.d_z", [-1])), ValueError, "sweep follower.d_z: "),
    (lambda: tt.sweep(gain=("follower.p_q", [1])), KeyError, "gain follower.p_q: unknown"),
    (lambda: tt.table(max_evals=0), ValueError, "max_evals: must be >= 1 (got 0)"),
    (lambda: tt.table(ftol=-1), ValueError, "ftol: must be >= 0 (got -1)"),
    (lambda: tt.fit("x\ny\n", rules=1), ValueError, None),
    (lambda: tt.calibrate(("sweep", "none.csv"), "follower.p_z=1:2", starts=0), ValueError,
     "starts: "),
    (lambda: tt.calibrate(("sweep", "none.csv", 0), "follower.p_z=1:2"), ValueError,
     "targets sweep: the weight "),
    (lambda: tt.calibrate(("swep", "none.csv"), "follower.p_z=1:2"), ValueError,
     "targets: the kind must be sweep, table or timeseries (got 'swep')"),
    (lambda: tt.calibrate([], "follower.p_z=1:2"), ValueError, "targets: give at least one"),
    (lambda: tt.calibrate(("timeseries", "flight.ulg"), "follower.p_z=1:2"), ValueError,
     "targets timeseries: flight.ulg is a ULog log and needs ulog_map"),
    (lambda: tt.run(out="o", fixed=-1), ValueError, "fixed: "),
    (lambda: tt.run(out="o", validate_masses=[-1]), ValueError, "validate_masses: "),
    (lambda: tt.run(out="o", gain=("follower.p_z", [1, 2])), ValueError,
     "gain follower.p_z: give it with pz"),
    (lambda: tt.run(out="o", rules=1), ValueError, "rules: must be from 2 to 12 (got 1)"),
    (lambda: tt.study(out="o", laws=["nope"]), ValueError, "laws: "),
    (lambda: tt.study(out="o", laws=["far_end"], grips=["nope"]), ValueError, "grips: "),
    (lambda: tt.plot("no such folder"), ValueError, "dir: "),
])
def test_a_bad_keyword_value_raises_naming_the_keyword(call, error, text, tmp_path):
    os.chdir(tmp_path)
    with pytest.raises(error) as e:
        call()
    if text is not None:
        assert e.value.args[0].startswith(text), e.value.args[0]
    assert "--" not in e.value.args[0]
    assert not os.path.exists("o")  # nothing was written


def test_fit_checks_its_options_in_the_library(tmp_path):
    table = tt.table(masses="0.5:0.5:5", pz="60:10:210", threads=2)
    with pytest.raises(ValueError, match=r"^rules: 6 rules need at least 12 points"):
        tt.fit(table)
    with pytest.raises(ValueError, match=r"^smoothing: must be >= 0 \(got -1\)"):
        tt.fit(table, rules=2, smoothing=-1)
    with pytest.raises(ValueError, match=r"^restarts: must be from 0 to 100"):
        tt.fit(table, rules=2, restarts=-1)
    assert tt.fit(table, rules=2).fit_reports[0]["rules"] == 2


def test_warnings_are_tandemtune_warnings():
    with pytest.warns(tt.TandemtuneWarning, match="masses: the range 0:0.3:1 ends at 0.9"):
        tt.sweep(masses="0:0.3:1", pz=[150], threads=1)


RUN = "--masses 0.5:0.5:3 --pz 100:20:200 --rules 2 --validate-masses 1:1:3"
STUDY_RECIPES = (b"tandemtune run --laws force,far_end,position --grips pin,rigid",
                 b"/usr/bin/python3 -c 'import tandemtune as tt; tt.study(out=\"study\", "
                 b"laws=[\"force\", \"far_end\", \"position\"], grips=[\"pin\", \"rigid\"])'")


def assert_same_report(cli_text, py_text):
    """report.md and study.md are the CLI's but for each front end's own words: the study's
    command in the text, the fields' names (the CLI's `--set`, Python's `Scenario.set`), and the
    section "Reproduce"."""
    cut = b"## Reproduce"
    cli_text = cli_text.replace(*STUDY_RECIPES).replace(b"`--set`", b"`Scenario.set`")
    assert py_text.split(cut)[0] == cli_text.split(cut)[0]


def _run_files(folder):
    out = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            rel = os.path.relpath(path, folder)
            if rel.startswith("figures") or rel.endswith(".summary.json"):
                continue  # pictures, and the timings
            with open(path, "rb") as f:
                out[rel] = f.read()
            if rel.endswith(".checkpoint"):  # its records in the order the threads finished
                out[rel] = sorted(out[rel].splitlines())
    return out


def test_run_writes_the_folder_the_cli_writes(cli, tmp_path):
    code, _, err = cli("run --out c " + RUN)
    assert code == 0, err
    os.chdir(tmp_path)
    r = tt.run(out="p", masses="0.5:0.5:3", pz=[100, 120, 140, 160, 180, 200], rules=2,
               validate_masses=[1, 2, 3])
    assert isinstance(r, tt.RunResult) and r.dir == "p" and r.passed
    cli_files, py_files = _run_files(tmp_path / "c"), _run_files(tmp_path / "p")
    assert sorted(cli_files) == sorted(py_files)
    for name in cli_files:
        if name == "report.md":
            assert_same_report(cli_files[name], py_files[name])
            assert b"tt.run(tt.Scenario.load(\"scenario.yaml\"), out=\"reproduced\"" in py_files[name]
        else:
            assert py_files[name] == cli_files[name], name
    assert r.table.to_csv() == read(tmp_path / "c" / "table.csv")
    assert r.sweep.to_csv() == read(tmp_path / "c" / "sweep.csv")
    assert r.validation.to_csv() == read(tmp_path / "c" / "validate.csv")
    for t in (r.table, r.sweep, r.validation):
        assert_table_is_its_csv(t)
    assert r.model.to_json() == read(tmp_path / "c" / "model.json")
    assert r.stages and r.stages[0].startswith("[1/6]")
    assert sorted(r.figures) == sorted(f for f in os.listdir(tmp_path / "c" / "figures")
                                       if f.endswith(".png")) or r.figures
    # The folder checked before anything is written: a file in the way.
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="^out: .*file exists and is not a folder"):
        tt.run(out=str(tmp_path / "file"))


def test_plot_writes_the_figure_data_the_cli_writes(cli, tmp_path):
    assert cli("table --masses 0.5:0.5:3 --pz 100:20:200 --out table.csv --sweep-out sweep.csv")[0] == 0
    assert cli("fit --table table.csv --rules 2 --out model.json")[0] == 0
    os.makedirs(tmp_path / "c")
    os.makedirs(tmp_path / "p")
    for d in ("c", "p"):
        for f in ("table.csv", "sweep.csv"):
            (tmp_path / d / f).write_bytes((tmp_path / f).read_bytes())
    code, _, err = cli("plot --dir c --model model.json")
    assert code == 0, err
    os.chdir(tmp_path)
    p = tt.plot("p", model="model.json")
    assert isinstance(p, tt.PlotResult) and p.data
    for name in p.data:
        assert read(tmp_path / "p" / name) == read(tmp_path / "c" / name), name
    assert p.figures and all(f.startswith("figures/") for f in p.figures)
    with pytest.raises(ValueError, match="^scenario and fixed go with model"):
        tt.plot("p", fixed=150)


def test_plot_raises_valueerror_when_the_script_refuses_its_input(cli, tmp_path, monkeypatch):
    os.makedirs(tmp_path / "p")
    assert cli("table --masses 0.5:0.5:3 --pz 100:20:200 --out p/table.csv "
               "--sweep-out p/sweep.csv")[0] == 0
    assert cli("fit --table p/table.csv --rules 2 --out model.json")[0] == 0
    assert cli("plot --dir p --model model.json")[0] == 0
    # Every file there, but one the script refuses: the CLI exits 2, Python raises ValueError with
    # the same line.
    (tmp_path / "p" / "sweep.csv").write_text("mass_kg,x\n1,2\n")
    code, _, err = cli("plot --dir p")
    assert code == 2 and err == "tandemtune: error: p/sweep.csv: line 1: missing column " \
                                "'pz_rpm_per_N'\n"
    os.chdir(tmp_path)
    with pytest.raises(ValueError) as e:
        tt.plot("p")
    assert e.value.args[0] == err[len("tandemtune: error: "):-1]
    # A script that fails otherwise is a RuntimeError.
    script = tmp_path / "failing.py"
    script.write_text("raise SystemExit(3)\n")
    monkeypatch.setenv("TANDEMTUNE_PLOT_SCRIPT", str(script))
    with pytest.raises(RuntimeError, match=r"^the plot script failed \(plot.py, exit code 3"):
        tt.plot("p")


def test_study_writes_the_cli_study(cli, tmp_path):
    args = "--masses 1:1:4 --pz 100:50:200 --rules 2 --validate-masses 2,3"
    code, _, err = cli("run --out c --laws far_end --grips pin " + args)
    assert code == 0, err
    os.chdir(tmp_path)
    s = tt.study(out="p", laws=["far_end"], grips=["pin"], masses=[1, 2, 3, 4], pz="100:50:200",
                 rules=2, validate_masses=[2, 3])
    assert isinstance(s, tt.StudyResult)
    assert [c.name for c in s.cases] == ["paper_force", "far_end_pin"]  # the article's law first
    case = s.cases[1]
    assert case.law == "far_end" and case.grip == "pin"
    assert case.verdict and case.grid_runs == 12
    cli_files, py_files = _run_files(tmp_path / "c"), _run_files(tmp_path / "p")
    assert sorted(cli_files) == sorted(py_files)
    for name in cli_files:
        if name.endswith(".md"):
            assert_same_report(cli_files[name], py_files[name])
        else:
            assert py_files[name] == cli_files[name], name
