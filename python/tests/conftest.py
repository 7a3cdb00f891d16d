"""Fixtures of the Python module's tests: the command-line tool beside the module, to compare."""
import os
import subprocess

import pytest


@pytest.fixture
def cli(tmp_path):
    """cli("sweep --masses 1 --out s.csv") runs the tool in tmp_path: (exit code, stdout, stderr)."""
    tool = os.environ["TANDEMTUNE_CLI"]

    def run(args):
        p = subprocess.run([tool] + args.split(), cwd=tmp_path, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()
