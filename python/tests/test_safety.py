"""The module keeps the command line's promises about files and messages (docs/reliability.md):
outputs checked against inputs and each other before any is written, all or none; inputs read
with the library's size bounds; every message one printable line; the documented exception types."""
import copy
import os
import threading
import time

import pytest

import tandemtune as tt

TABLE = "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n3,140\n4,130\n5,120\n"


@pytest.fixture
def model_file(tmp_path, cli):
    (tmp_path / "t.csv").write_text(TABLE)
    assert cli("fit --table t.csv --rules 2 --out m2.json")[0] == 0
    return tmp_path / "m2.json"


def test_an_export_over_its_own_model_is_refused_and_the_model_kept(model_file, cli):
    before = model_file.read_bytes()
    code, _, err = cli("export --model m2.json --header m2.json")
    assert code == 2
    with pytest.raises(ValueError) as e:
        tt.export(str(model_file), header=str(model_file))
    assert e.value.args[0] == "header: %s is also the input model; choose another output" % model_file
    assert model_file.read_bytes() == before


def test_two_exports_on_one_path_are_refused_and_nothing_is_written(model_file, tmp_path):
    out = tmp_path / "both.txt"
    with pytest.raises(ValueError) as e:
        tt.export(str(model_file), header=str(out), fll=str(out))
    assert e.value.args[0] == "fll: %s is also the output header" % out
    assert not out.exists()


def test_a_failing_output_leaves_no_other_written(model_file, tmp_path):
    header = tmp_path / "s.hpp"
    with pytest.raises(ValueError, match="missing"):
        tt.export(str(model_file), header=str(header), fis=str(tmp_path / "missing" / "s.fis"))
    assert not header.exists()
    assert sorted(os.listdir(tmp_path)) == ["m2.json", "t.csv"]


def test_save_refuses_a_fifo_and_a_link_to_one(model_file, tmp_path):
    os.mkfifo(tmp_path / "fifo")
    os.symlink(tmp_path / "fifo", tmp_path / "link")
    m = tt.Model.load(model_file)
    for path in ("fifo", "link"):
        with pytest.raises(ValueError, match="not a regular file"):
            m.save(tmp_path / path)
        with pytest.raises(ValueError, match="not a regular file"):
            tt.Scenario().save(tmp_path / path)


def test_readers_stop_at_the_size_limit(tmp_path):
    # An endless pipe: refused at 1 MiB and one byte, not read to the end of memory.
    os.mkfifo(tmp_path / "endless")
    stop = threading.Event()

    def feed():
        with open(tmp_path / "endless", "wb") as f:
            chunk = b"#" * 65536
            try:
                while not stop.is_set():
                    f.write(chunk)
            except BrokenPipeError:
                pass

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    start = time.monotonic()
    with pytest.raises(ValueError, match="is larger than 1 MiB, the limit for a scenario"):
        tt.Scenario.load(tmp_path / "endless")
    stop.set()
    assert time.monotonic() - start < 5
    # A large regular file: refused from its size, before a byte is read.
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(150 << 20)
    with pytest.raises(ValueError, match="is larger than 1 MiB, the limit for a model file"):
        tt.Model.load(big)
    with pytest.raises(FileNotFoundError):
        tt.Model.load(tmp_path / "none.json")


def test_messages_are_one_printable_line():
    s = tt.Scenario()
    for key, shown in (("a\x1bb", "a\\x1bb"), ("a\nb", "a\\nb"), ("a\x00b", "a\\0b")):
        with pytest.raises(KeyError) as e:
            s[key] = 1
        assert e.value.args[0] == shown + ": unknown parameter"
    with pytest.raises(ValueError) as e:
        tt.Scenario.from_yaml("follower:\n  p_z: \"x\x1b\x00y\"\n")
    assert "\x1b" not in e.value.args[0] and "\x00" not in e.value.args[0]
    assert "\n" not in e.value.args[0]


def test_the_fit_prints_no_solver_log(tmp_path, capfd):
    (tmp_path / "t.csv").write_text(TABLE)
    tt.fit(tmp_path / "t.csv", rules=2, restarts=2)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_a_copied_scenario_is_its_own():
    s = tt.Scenario()
    for c in (copy.copy(s), copy.deepcopy(s), s.copy()):
        c["follower.p_z"] = 123
        assert s["follower.p_z"] == 200


def test_a_value_of_the_wrong_type_is_a_type_error_as_documented():
    s = tt.Scenario()
    with pytest.raises(TypeError, match="follower.p_z: expected a number, got str"):
        s["follower.p_z"] = "150"
    with pytest.raises(TypeError, match=r"simulation.integrator: expected a name \(one of"):
        s["simulation.integrator"] = 1
    with pytest.raises(TypeError, match="got a bool"):
        s["follower.p_z"] = True


def test_an_unknown_grid_key_is_a_key_error_with_the_cli_message(cli):
    code, _, err = cli("sweep --by nope=1:1:2")
    assert code == 2
    with pytest.raises(KeyError) as e:
        tt.sweep(by="nope=1:1:2")
    assert e.value.args[0] == err.removeprefix("tandemtune: error: --").rstrip("\n")
    with pytest.raises(KeyError, match="follower.p_q"):
        tt.sweep(gain=["follower.p_q=1:1:2"])
