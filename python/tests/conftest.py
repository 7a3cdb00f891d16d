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


def csv_columns(text):
    """A CSV text's columns as lists of their cells' texts, read by Python's csv module: what the
    module's numpy columns must agree with."""
    import csv
    import io

    rows = list(csv.reader(io.StringIO(text)))
    return {name: [row[j] for row in rows[1:]] for j, name in enumerate(rows[0])}


def assert_table_is_its_csv(table):
    """Every numpy column of `table` holds what its to_csv() text's cells say."""
    import math

    import numpy as np

    cells = csv_columns(table.to_csv())
    assert table.columns == list(cells)
    assert len(table) == len(next(iter(cells.values()), []))
    for name, texts in cells.items():
        column = table[name]
        assert column.shape == (len(texts),), name
        if column.dtype.kind == "U":
            assert list(column) == texts, name
        elif column.dtype.kind == "i":
            assert list(column) == [int(t) for t in texts], name
        else:
            assert column.dtype == np.float64, name
            for value, text in zip(column, texts):
                if text in ("", "nan"):
                    assert math.isnan(value), (name, text)
                else:
                    assert value == float(text), (name, text)
