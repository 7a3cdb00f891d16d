"""tune_schedule: the studies library's TuneScheduleJob filled from keywords (its defaults, its
checks, its fields' names in the messages), its result's tables as numpy columns, and with out=
the folder `tandemtune tune-schedule` writes, byte for byte."""
import os

import pytest

import tandemtune as tt
from conftest import assert_table_is_its_csv, read

ARGS = "--forms poly:1,lut:3 --rules 3 --max-evals 10 --gains 60:15:210 --validate-masses 1.25,2.25"


def _files(folder):
    return {name: read(os.path.join(folder, name)) for name in sorted(os.listdir(folder))
            if name != "figures"}


def test_tune_schedule_writes_the_folder_the_cli_writes(cli, tmp_path):
    assert cli("table --masses 0.5:0.5:3 --pz 60:15:210 --out t.csv")[0] == 0
    code, out, err = cli("tune-schedule --table t.csv " + ARGS + " --no-figures --threads 2 "
                         "--out c")
    assert code == 0, err
    os.chdir(tmp_path)
    r = tt.tune_schedule("t.csv", forms="poly:1,lut:3", rules=3, max_evals=10, gains="60:15:210",
                         validate_masses=[1.25, 2.25], out="p", figures=False, threads=1)
    assert isinstance(r, tt.TuneScheduleResult) and r.dir == "p"
    cli_files, py_files = _files(tmp_path / "c"), _files(tmp_path / "p")
    assert sorted(cli_files) == sorted(py_files) == sorted(r.files)
    for name, text in cli_files.items():
        assert py_files[name] == text, name
        assert r.files[name] == text, name
    assert r.report == cli_files["report.md"]
    assert r.summary in out and all(line in out for line in r.stages)
    assert r.comparison.to_csv() == cli_files["comparison.csv"]
    assert r.validation.to_csv() == cli_files["validation.csv"]
    for table in (r.comparison, r.validation):
        assert_table_is_its_csv(table)
    assert r.comparison["parameters"].dtype.kind == "i"
    assert list(r.comparison["stage"]) == ["two-stage", "direct"] * 2
    assert r.recommended["form"] in ("poly:1", "lut:3") and r.warnings == []
    # Without a folder: the same results, nothing written; the grid as numbers means the same.
    q = tt.tune_schedule("t.csv", forms="poly:1,lut:3", rules=3, max_evals=10,
                         gains=list(range(60, 211, 15)), validate_masses="1.25,2.25", threads=2)
    assert q.dir == "" and q.files == r.files and q.figures == []


def test_a_bad_keyword_raises_the_jobs_message_naming_the_keyword(cli, tmp_path):
    assert cli("table --masses 0.5:0.5:3 --pz 60:15:210 --out t.csv")[0] == 0
    code, _, err = cli("tune-schedule --table t.csv --max-evals 0 --out o")
    assert code == 2 and err == "tandemtune: error: --max-evals: must be >= 1 (got 0)\n"
    os.chdir(tmp_path)
    for keywords, message in [
            ({"max_evals": 0}, "max_evals: must be >= 1 (got 0)"),
            ({"forms": "ts,ts"}, "forms: ts is given twice"),
            ({"validate_masses": []}, "validate_masses: empty list of values")]:
        with pytest.raises(ValueError) as e:
            tt.tune_schedule("t.csv", out="o", **keywords)
        assert e.value.args[0] == message
    assert not os.path.exists("o")  # nothing was written


def test_help_shows_the_jobs_defaults():
    doc = tt.tune_schedule.__doc__
    assert "forms: str = 'ts,analytic,poly:2,lut:3'" in doc
    assert "rules: int = 6" in doc and "max_evals: int = 400" in doc
    assert "comparison.csv" in tt.TuneScheduleResult.__doc__
