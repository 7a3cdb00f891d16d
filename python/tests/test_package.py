"""The package as a user gets it: installed by `cmake --install`, documented, with its example."""
import inspect
import os
import re
import subprocess
import sys
import sysconfig

import tandemtune as tt

SOURCE = os.environ["TANDEMTUNE_SOURCE_DIR"]
BUILD = os.environ["TANDEMTUNE_BUILD_DIR"]


def test_cmake_install_puts_an_importable_package_under_the_prefix(tmp_path):
    p = subprocess.run(["cmake", "--install", BUILD, "--prefix", str(tmp_path), "--component",
                        "python"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    site = tmp_path / "lib" / ("python%d.%d" % sys.version_info[:2]) / "dist-packages"
    env = dict(os.environ, PYTHONPATH=str(site))
    p = subprocess.run([sys.executable, "-c", "import tandemtune as t; print(t.__file__); "
                        "print(t.simulate(t.Scenario()).metrics['peak_abs'])"],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    where, peak = p.stdout.split()
    assert where.startswith(str(site))
    assert float(peak) == tt.simulate().metrics["peak_abs"]


def test_the_reference_has_every_public_name_and_every_function_with_its_signature():
    with open(os.path.join(SOURCE, "docs", "python.md"), encoding="utf-8") as f:
        doc = f.read()
    headings = {line[5:].split("(")[0].rstrip("`"): line for line in doc.splitlines()
                if line.startswith("### `")}
    for name in tt.__all__:
        assert "`%s" % name in doc, name
        obj = getattr(tt, name)
        if inspect.isbuiltin(obj):  # a C++ function: its signature is its docstring's first line
            documented = headings[name].split("(", 1)[1].rsplit(")", 1)[0].split(", ")
            documented = [p.split("=")[0] for p in documented if p not in ("*", "")]
            signature = re.match(r"^\w+\((.*)\) -> ", obj.__doc__).group(1).split(", ")
            actual = [p.split(":")[0].strip() for p in signature if p not in ("*", "")]
            assert documented == actual, name


def test_the_example_draws_both_figures_in_under_40_lines(tmp_path):
    script = os.path.join(SOURCE, "examples", "python", "schedule_figure.py")
    with open(script, encoding="utf-8") as f:
        assert len(f.read().splitlines()) < 40
    p = subprocess.run([sys.executable, script, str(tmp_path / "figure.png")],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "figure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in p.stdout
