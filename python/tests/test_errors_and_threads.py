"""Bad inputs raise with the command line's messages; long calls release the GIL, report progress
and stop on Ctrl-C."""
import os
import signal
import threading
import time

import pytest

import tandemtune as tt


def test_an_unknown_key_raises_key_error_with_the_cli_message(cli):
    _, _, err = cli("simulate --set foo.bar=1")
    assert err == "tandemtune: error: --set foo.bar: unknown parameter\n"
    s = tt.Scenario()
    with pytest.raises(KeyError) as e:
        s["foo.bar"]
    assert e.value.args[0] == "foo.bar: unknown parameter"
    with pytest.raises(KeyError, match="foo.bar: unknown parameter"):
        s["foo.bar"] = 1


@pytest.mark.parametrize("key,value,text", [
    ("follower.p_z", -1, "-1"), ("simulation.integrator", "xx", "xx"),
    ("monte_carlo.samples", 2.5, "2.5"),
])
def test_a_bad_value_raises_value_error_with_the_cli_message(cli, key, value, text):
    code, _, err = cli("simulate --set %s=%s" % (key, text))
    assert code == 2
    s = tt.Scenario()
    with pytest.raises(ValueError) as e:
        s[key] = value
    assert "tandemtune: error: --set " + e.value.args[0] + "\n" == err
    assert s == tt.Scenario()  # nothing changed


def test_the_keywords_are_named_as_the_flags_are(cli):
    cases = [
        ("sweep --masses 0:0:1", lambda: tt.sweep(masses="0:0:1"), "--masses", "masses"),
        ("sweep --pz 1,x", lambda: tt.sweep(pz="1,x"), "--pz", "pz"),
        ("sweep --threads 0", lambda: tt.sweep(threads=0), "--threads", "threads"),
        ("simulate --mass -1", lambda: tt.simulate(mass=-1), "--mass", "mass"),
        ("table --xtol 0", lambda: tt.table(xtol=0), "--xtol", "xtol"),
        ("sweep --samples -2", lambda: tt.sweep(samples=-2), "--samples", "samples"),
    ]
    for args, call, flag, keyword in cases:
        code, _, err = cli(args)
        assert code == 2, args
        with pytest.raises(ValueError) as e:
            call()
        expected = err.removeprefix("tandemtune: error: ").rstrip("\n")
        assert e.value.args[0] == expected.replace(flag, keyword, 1).replace(" '0'", " 0"), args


def test_nan_output_is_checked_and_written_as_the_cli_does_it(cli, tmp_path):
    (tmp_path / "t.csv").write_text(
        "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n3,140\n4,130\n5,120\n")
    assert cli("fit --table t.csv --rules 2 --out m.json")[0] == 0
    model = tt.Model.load(str(tmp_path / "m.json"))
    assert cli("export --model m.json --nan-output 150 --header h.hpp --fll s.fll")[0] == 0
    for given in (150, 150.0, {"follower.p_z": 150.0}):
        texts = tt.export(model, header=True, fll=True, nan_output=given)
        assert texts["header"] == (tmp_path / "h.hpp").read_text()
        assert texts["fll"] == (tmp_path / "s.fll").read_text()
    assert "  default: 150\n" in texts["fll"]
    for flag, value in (("250", 250.0), ("nan", float("nan")),
                        ("follower.d_z=1", {"follower.d_z": 1})):
        code, _, err = cli("export --model m.json --header x.hpp --nan-output " + flag)
        assert code == 2, flag
        with pytest.raises(ValueError) as e:
            tt.export(model, header=str(tmp_path / "y.hpp"), nan_output=value)
        expected = err.removeprefix("tandemtune: error: ").rstrip("\n")
        assert e.value.args[0] == expected.replace("--nan-output", "nan_output", 1), flag
    assert not (tmp_path / "x.hpp").exists() and not (tmp_path / "y.hpp").exists()
    with pytest.raises(TypeError):
        tt.export(model, header=True, nan_output="150")


def test_a_scenario_file_error_names_the_file_and_the_line(tmp_path):
    (tmp_path / "bad.yaml").write_text("follower:\n  p_z: -3\n")
    with pytest.raises(ValueError, match=r"bad.yaml: line 2: follower.p_z: must be in \(0, 1e9\] \(got -3\)"):
        tt.Scenario.load(tmp_path / "bad.yaml")
    with pytest.raises(FileNotFoundError):
        tt.Scenario.load(tmp_path / "missing.yaml")


def test_an_invalid_whole_scenario_is_refused_before_running():
    s = tt.Scenario()
    s["simulation.output_step"] = 7.0
    with pytest.raises(ValueError, match="^scenario: "):
        tt.simulate(s)


def _long_table():
    return tt.table(samples=400, seed=1, threads=2)  # a minute of work at least


def test_the_gil_is_released_while_a_sweep_runs():
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.002)

    thread = threading.Thread(target=ticker)
    thread.start()
    start = time.monotonic()
    try:
        tt.sweep(masses="0:0.1:5", samples=16, threads=1)
    finally:
        done.set()
        thread.join()
    wall = time.monotonic() - start
    assert wall > 0.5, "the sweep must last long enough to tell"
    during = [t for t in ticks if start < t < start + wall]
    # The ticker sleeps 2 ms a tick: it ticked through the whole sweep (a sweep that held the GIL
    # would let it tick only between two calls), at 25 ticks a second at least on a loaded machine.
    assert len(during) > 25 * wall, (len(during), wall)


def test_ctrl_c_stops_a_long_table_promptly():
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        _long_table()
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 0.5 + 2.0, elapsed
    # The module still works afterwards.
    assert tt.simulate().ok


def test_progress_is_reported_by_stage_and_ends_at_the_total():
    calls = []
    tt.table(masses="0:0.5:5", progress=lambda stage, done, total: calls.append((stage, done, total)))
    stages = [c[0] for c in calls]
    assert stages[0] == "sweep" and stages[-1] == "refine", calls
    assert calls[0][2] == 11 * 35 and calls[-1][2] == 11
    for stage in set(stages):
        mine = [c for c in calls if c[0] == stage]
        assert [c[1] for c in mine] == sorted(c[1] for c in mine)
        assert mine[-1][1] == mine[-1][2], mine


def test_an_exception_in_the_progress_callback_stops_the_job():
    def fail(stage, done, total):
        raise RuntimeError("stop here")

    start = time.monotonic()
    with pytest.raises(RuntimeError, match="stop here"):
        tt.table(samples=400, progress=fail)
    assert time.monotonic() - start < 5.0
