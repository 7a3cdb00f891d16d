"""The module's results are the command line's: the same bytes for the same inputs."""
import os
import struct
import threading

import numpy as np
import pytest

import tandemtune as tt
from conftest import assert_table_is_its_csv, csv_columns, read


def test_the_default_scenario_is_the_cli_one(cli):
    code, out, _ = cli("scenario")
    assert code == 0
    assert tt.Scenario().to_yaml() == out


def test_a_scenario_reads_back_from_its_yaml(tmp_path):
    s = tt.Scenario()
    s["follower.p_z"] = 123.5
    s["simulation.coupling"] = "physical"
    s["monte_carlo.samples"] = 7
    back = tt.Scenario.from_yaml(s.to_yaml())
    assert back == s and back.hash() == s.hash()
    assert back["follower.p_z"] == 123.5 and back["simulation.coupling"] == "physical"
    assert back["monte_carlo.samples"] == 7 and isinstance(back["monte_carlo.samples"], int)
    s.save(tmp_path / "s.yaml")
    assert tt.Scenario.load(tmp_path / "s.yaml") == s
    assert s.differs(tt.Scenario()) == ["follower.p_z", "simulation.coupling", "monte_carlo.samples"]


def test_the_schema_is_the_scenarios():
    schema = tt.schema()
    assert list(schema) == tt.Scenario().keys()
    pz = schema["follower.p_z"]
    assert pz["unit"] == "rpm/N" and pz["default"] == tt.Scenario()["follower.p_z"]
    assert pz["lower"] == 0 and pz["lower_open"] and pz["range"] == "(0, 1e9]"
    assert "physical" in schema["simulation.coupling"]["choices"]


def test_a_logged_manoeuvre_flies_as_the_cli_flies_it(cli, tmp_path):
    # A climb of 1 m from 2 s to 6 s, logged at 10 Hz: the scenario names the CSV, the module
    # reads it as the CLI does.
    rows = ["t_s,x_m,y_m,z_m"] + ["%g,0,0,%r" % (k / 10, min(1.0, max(0.0, (k / 10 - 2) / 4)))
                                  for k in range(0, 121)]
    (tmp_path / "climb.csv").write_text("\n".join(rows) + "\n")
    keys = "--set manoeuvre.kind=logged --set manoeuvre.log=climb.csv --set simulation.horizon=12"
    code, out, err = cli("simulate %s --mass 2 --pz 150 --out run.csv" % keys)
    assert code == 0, err
    os.chdir(tmp_path)
    s = tt.Scenario().set(manoeuvre__kind="logged", manoeuvre__log="climb.csv",
                          simulation__horizon=12)
    assert s["manoeuvre.log"] == "climb.csv"
    r = tt.simulate(s, mass=2, pz=150)
    assert r.csv == read(tmp_path / "run.csv")
    assert abs(r.signals["leader_z_m"][-1] - 1.0) < 0.01
    again = tt.Scenario.from_yaml(s.to_yaml())  # the YAML names the file; it is read again
    assert tt.simulate(again, mass=2, pz=150).csv == r.csv
    # A window of it calibrated, as --window calibrates it: the same calibrated scenario.
    lines = read(tmp_path / "run.csv").splitlines()
    col = lines[0].split(",").index("err_z_m")
    (tmp_path / "log.csv").write_text("t_s,err_z_m\n" + "".join(
        "%s,%s\n" % (r.split(",")[0], r.split(",")[col]) for r in lines[1::10]))
    code, out, err = cli("calibrate %s --set payload.mass=2 --set follower.p_z=140 --window 1:11 "
                         "--target timeseries=log.csv --param follower.p_z=100:200 --starts 1 "
                         "--no-figures --out c" % keys)
    assert code == 0, err
    c = tt.calibrate(("timeseries", "log.csv"), "follower.p_z=100:200",
                     s.set(payload__mass=2, follower__p_z=140), starts=1, window=(1, 11))
    assert c.scenario.to_yaml() == read(tmp_path / "c" / "calibrated.yaml")
    assert abs(c.estimate["follower.p_z"] - 150) < 0.5
    with pytest.raises(ValueError, match="window: T0 must be >= 0 and below T1"):
        tt.calibrate(("timeseries", "log.csv"), "follower.p_z=100:200", s, window="5:2")
    with pytest.raises(ValueError, match="manoeuvre.log: nope.csv: cannot read"):
        tt.Scenario().set(manoeuvre__kind="logged", manoeuvre__log="nope.csv")
    with pytest.raises(TypeError, match="manoeuvre.log: expected a path, got int"):
        tt.Scenario().set(manoeuvre__log=3)


def test_simulate_writes_what_simulate_out_writes(cli, tmp_path):
    code, out, _ = cli("simulate --mass 2 --pz 150 --out run.csv")
    assert code == 0
    r = tt.simulate(mass=2, pz=150)
    assert r.status == "ok" and r.ok
    assert r.csv == read(tmp_path / "run.csv")
    # The console's metrics, to its 9 decimals.
    assert "peak |Err_z|    %.9f m" % r.metrics["peak_abs"] in out
    assert "iae Err_z       %.9f m*s" % r.metrics["iae"] in out
    assert r.report.splitlines()[:8] == out.splitlines()[:8]
    # The arrays are the file's columns.
    assert r.to_csv() == r.csv
    cols = {k: np.array([float(c) for c in v]) for k, v in csv_columns(r.csv).items()}
    assert np.array_equal(r.t, cols["t_s"])
    assert list(r.signals) == list(cols)[1:]
    for name, values in r.signals.items():
        assert np.array_equal(values, cols[name]), name
    assert abs(np.max(np.abs(r.signals["err_z_m"])) - r.metrics["peak_abs"]) == 0.0
    assert r.signals["err_z"] is not None and np.array_equal(r.signals["err_z"], cols["err_z_m"])
    assert np.array_equal(r.signals["follower_vz"], cols["follower_vz_mps"])
    with pytest.raises(KeyError, match="err_q: no signal of this run"):
        r.signals["err_q"]


def test_simulate_runs_the_physical_coupling_and_monte_carlo(cli, tmp_path):
    s = tt.Scenario()
    s["simulation.coupling"] = "physical"
    s["follower.law"] = "far_end"  # the law that carries the beam (the force law tips it)
    code, _, _ = cli(
        "simulate --set simulation.coupling=physical --set follower.law=far_end --mass 3 --out run.csv"
    )
    assert code == 0
    r = tt.simulate(s, mass=3)
    assert r.ok and r.csv == read(tmp_path / "run.csv")
    mc = tt.simulate(samples=8, seed=3)
    code, out, _ = cli("simulate --samples 8 --seed 3")
    assert mc.monte_carlo["samples"] == 8
    assert "median %.9f" % mc.monte_carlo["median"] in out


def test_sweep_and_table_write_what_the_cli_writes(cli, tmp_path):
    code, _, err = cli("sweep --masses 1,2.5 --pz 100:25:200 --sweep follower.d_z=0,0.5 --out s.csv")
    assert code == 0, err
    s = tt.sweep(masses=[1, 2.5], pz="100:25:200", sweep=("follower.d_z", [0, 0.5]), threads=2)
    assert s.csv == read(tmp_path / "s.csv")
    assert tt.sweep(masses="1,2.5", pz="100:25:200", sweep="follower.d_z=0,0.5", threads=1).csv == s.csv
    assert s.summary["total"] == 20 and s.records["err_m"].shape == (20,)
    assert list(s.records["status"]) == ["ok"] * 20
    assert s.to_csv() == s.csv and s.table.to_csv() == s.csv
    assert_table_is_its_csv(s.table)
    assert s.table["follower.d_z_rpm_s_per_N"].tolist() == [0, 0.5] * 10

    code, _, err = cli("table --masses 0.5:0.5:2 --pz 60:10:210 --samples 4 --out t.csv "
                       "--sweep-out ts.csv")
    assert code == 0, err
    t = tt.table(masses="0.5:0.5:2", pz="60:10:210", samples=4)
    assert t.csv == read(tmp_path / "t.csv") and t.sweep_csv == read(tmp_path / "ts.csv")
    assert t.to_csv() == t.csv and t.sweep.to_csv() == t.sweep_csv
    assert np.all(t.records["err_opt_m"] <= t.records["err_grid_m"])
    assert t.table["evals"].dtype.kind == "i" and t.sweep["samples"].tolist() == [4] * 64
    assert_table_is_its_csv(t.table)
    assert_table_is_its_csv(t.sweep)


def test_fit_export_validate_and_analyze_write_what_the_cli_writes(cli, tmp_path):
    assert cli("table --masses 0.25:0.25:5 --out t.csv")[0] == 0
    assert cli("fit --table t.csv --out model.json")[0] == 0
    # The provenance names the table as given: the CLI was given "t.csv".
    assert tt.fit(str(tmp_path / "t.csv")).to_json() != read(tmp_path / "model.json")
    os.chdir(tmp_path)
    model = tt.fit("t.csv")
    assert model.to_json() == read(tmp_path / "model.json")
    assert tt.Model.load("model.json") == model

    assert cli("export --model model.json --header h.hpp --fis s.fis --fll s.fll")[0] == 0
    texts = tt.export(model, header="h2.hpp", fis=True, fll=True)
    assert texts["header"] == read(tmp_path / "h.hpp") == read(tmp_path / "h2.hpp")
    assert texts["fis"] == read(tmp_path / "s.fis") and texts["fll"] == read(tmp_path / "s.fll")
    # The follower's law as flight code, from the same ExportJob the command fills.
    assert cli("export --model model.json --controller c.hpp --rate 100")[0] == 0
    assert tt.export(model, controller=True, rate_hz=100)["controller"] == read(tmp_path / "c.hpp")

    code, out, err = cli("validate --model model.json --masses 0.5:0.5:5 --out v.csv")
    assert code == 0, err
    v = tt.validate("model.json", masses="0.5:0.5:5")
    assert v.csv == read(tmp_path / "v.csv") == v.to_csv()
    assert_table_is_its_csv(v.table)
    assert list(v.table["acceptance"]) == ["pass"] * 10 and v.passed
    assert v.verdict in out
    # The acceptance verdict: the summary file's object, as a dict.
    import json

    assert v.acceptance == json.loads(read(tmp_path / "v.csv.summary.json"))["acceptance"]
    assert v.acceptance["passed"] is True and v.acceptance["judged_values"] == 10
    strict = tt.validate("model.json", scenario=tt.Scenario().set(acceptance__max_error=0.005),
                         masses="0.5:0.5:5")
    assert strict.acceptance["passed"] is False
    assert strict.acceptance["failures"][0]["reasons"].startswith("peak |Err_z| ")

    assert cli("analyze --masses 1,3 --pz 50:50:200 --out a.csv")[0] == 0
    a = tt.analyze(masses=[1, 3], pz=[50, 100, 150, 200])
    assert a.csv == read(tmp_path / "a.csv") and a.points == 8
    assert a.to_csv() == a.csv
    assert_table_is_its_csv(a.table)
    assert a.table["states"].dtype.kind == "i"
    assert cli("analyze --masses 1,3 --pz 100,150 --margins follower_z --out m.csv")[0] == 0
    m = tt.analyze(masses=[1, 3], pz=[100, 150], margins="follower_z")
    assert m.csv == read(tmp_path / "m.csv")
    assert list(m.table["loop"]) == ["follower_z"] * 4 and (m.table["pm_deg"] > 0).all()


def test_the_model_evaluates_arrays_as_it_evaluates_numbers(cli, tmp_path):
    t = tt.table(masses="0.5:0.25:5")
    model = tt.fit(t)
    x = np.linspace(-1.0, 7.0, 97).reshape(97, 1)
    y = model(x)
    assert y.shape == x.shape
    assert [model(float(v)) for v in x.ravel()] == list(y.ravel())
    lo, hi = model.domain
    assert model(-1.0) == model(lo) and model(7.0) == model(hi)  # clamped to the domain
    assert isinstance(model(2.0), float)
    assert model.fit_reports[0]["rules"] == 6 and model.fit_reports[0]["rmse"] < 2.0


def test_calibrate_reads_a_ulog_as_the_cli_does(cli, tmp_path):
    # A ULog written by the format: a topic with the follower's NED z, at the log's own times.
    assert cli("simulate --mass 2.5 --pz 150 --out full.csv")[0] == 0
    rows = [line.split(",") for line in read(tmp_path / "full.csv").splitlines()]
    z = rows[0].index("follower_z_m")

    def message(kind, body):
        return struct.pack("<H", len(body)) + kind + body

    log = bytes([0x55, 0x4C, 0x6F, 0x67, 0x01, 0x12, 0x35, 0x01]) + struct.pack("<Q", 0)
    log += message(b"F", b"vehicle_local_position:uint64_t timestamp;double z;")
    log += message(b"A", bytes([0]) + struct.pack("<H", 1) + b"vehicle_local_position")
    for r in rows[1::10]:
        log += message(b"D", struct.pack("<HQd", 1, round(float(r[0]) * 1e6), -float(r[z])))
    (tmp_path / "flight.ulg").write_bytes(log)
    (tmp_path / "map.csv").write_text("signal,topic,instance,field,scale,offset\n"
                                      "follower_z_m,vehicle_local_position,0,z,-1,0\n")
    code, out, err = cli("calibrate --set follower.p_z=140 --set payload.mass=2.5 "
                         "--target timeseries=flight.ulg --ulog-map map.csv "
                         "--param follower.p_z=100:200 --starts 1 --no-figures --out o")
    assert code == 0, err
    os.chdir(tmp_path)
    s = tt.Scenario().set(follower__p_z=140, payload__mass=2.5)
    r = tt.calibrate(("timeseries", "flight.ulg"), "follower.p_z=100:200", s, starts=1,
                     ulog_map="map.csv")
    assert r.scenario.to_yaml() == read(tmp_path / "o" / "calibrated.yaml")
    assert abs(r.estimate["follower.p_z"] - 150) < 1.5
    # A given noise sigma, as --noise gives it: the same bytes as the command's, the sigma kept.
    code, out, err = cli("calibrate --set follower.p_z=140 --set payload.mass=2.5 "
                         "--target timeseries=flight.ulg --ulog-map map.csv --noise "
                         "follower_z_m=0.002 --param follower.p_z=100:200 --starts 1 "
                         "--no-figures --out n")
    assert code == 0, err
    n = tt.calibrate(("timeseries", "flight.ulg"), "follower.p_z=100:200", s, starts=1,
                     ulog_map="map.csv", noise={"follower_z_m": 0.002})
    assert n.signals[0]["sigma"] == 0.002 and not n.signals[0]["estimated"]
    assert n.signals[0]["unit"] == "m" and r.signals[0]["estimated"]
    assert n.autocorrelation.to_csv() == read(tmp_path / "n" / "autocorrelation.csv")
    section = lambda report: report.split("## The noise model")[1].split("\nEvery point")[0]
    assert section(n.report) == section(read(tmp_path / "n" / "report.md"))


def test_calibrate_writes_what_the_cli_writes(cli, tmp_path):
    truth = "--set vehicle.thrust_constant=1.498e-7"
    assert cli("sweep %s --masses 5 --pz 60:30:210 --out s.csv" % truth)[0] == 0
    code, out, err = cli("calibrate --set vehicle.thrust_constant=1.2e-7 --target sweep=s.csv "
                         "--param vehicle.thrust_constant=0.8e-7:2.5e-7:log --starts 1 "
                         "--no-figures --out o")
    assert code == 0, err
    s = tt.Scenario().set(vehicle__thrust_constant=1.2e-7)
    os.chdir(tmp_path)
    r = tt.calibrate(("sweep", "s.csv"), "vehicle.thrust_constant=0.8e-7:2.5e-7:log", s, starts=1)
    assert r.residuals_csv == read(tmp_path / "o" / "residuals.csv") == r.residuals.to_csv()
    assert r.profile_csv == read(tmp_path / "o" / "profile.csv") == r.profile.to_csv()
    assert_table_is_its_csv(r.residuals)
    assert_table_is_its_csv(r.profile)
    assert r.scenario.to_yaml() == read(tmp_path / "o" / "calibrated.yaml")
    assert r.report == read(tmp_path / "o" / "report.md")
    assert abs(r.estimate["vehicle.thrust_constant"] - 1.498e-7) < 0.01 * 1.498e-7
    assert r.residuals["residual"].shape[0] == 6
