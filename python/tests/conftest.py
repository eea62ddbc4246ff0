"""Shared fixtures of the Python binding's tests: the CLI binary and the source tree (set by
ctest, python/CMakeLists.txt), and readers of the CLI's files."""

import csv
import json
import os
import pathlib
import re
import subprocess
import threading

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("EXMO_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("EXMO_CLI", str(SOURCE_DIR / "build" / "exmo"))
EXAMPLES = SOURCE_DIR / "examples"


def project_version():
    """CMakeLists.txt's project(exmo VERSION ...), the one source of the version."""
    text = (SOURCE_DIR / "CMakeLists.txt").read_text()
    return re.search(r"project\(exmo VERSION ([0-9.]+)", text).group(1)


def run_cli(*args, check=True):
    """Runs build/exmo; returns the completed process (text)."""
    result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"exmo {' '.join(map(str, args))} failed: {result.stderr}")
    return result


def cli_json(*args):
    return json.loads(run_cli(*args, "--json").stdout)


def read_csv(path):
    """A CSV file as its header and a dict of float arrays, column by column."""
    with open(path, newline="") as file:
        rows = list(csv.reader(file))
    header = rows[0]
    values = np.array([[float(v) for v in row] for row in rows[1:]])
    return header, {name: values[:, i] for i, name in enumerate(header)}


def assert_columns_match(ours, theirs, header, decimals):
    """Our full-precision columns against a CSV's, at the CSV's precision: `decimals` maps a
    column to its decimal places (9 when not given)."""
    assert list(ours) == header
    for name in header:
        places = decimals.get(name, 9)
        a, b = np.asarray(ours[name], dtype=float), theirs[name]
        assert a.shape == b.shape, name
        np.testing.assert_allclose(a, b, rtol=0, atol=0.51 * 10.0 ** -places, err_msg=name)


@pytest.fixture
def cli():
    return run_cli


def counted_while(call):
    """Runs call() while another Python thread counts; returns call's result and how many
    thousands that thread counted meanwhile: more than none only if call released the GIL."""
    counts = []
    stop = threading.Event()

    def count():
        n = 0
        while not stop.is_set():
            n += 1
            if n % 1000 == 0:
                counts.append(n)

    thread = threading.Thread(target=count)
    thread.start()
    try:
        before = len(counts)
        result = call()
        during = len(counts) - before
    finally:
        stop.set()
        thread.join()
    return result, during
