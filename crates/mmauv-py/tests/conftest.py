"""Shared helpers: the mmauv command line to compare with, bitwise array comparison."""

import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """The `mmauv` binary: $MMAUV_BIN (CI sets it: then it must exist), else the release build
    of this clone; the tests that compare with the CLI are skipped when neither is there."""
    given = os.environ.get("MMAUV_BIN")
    if given:
        path = pathlib.Path(given)
        assert path.is_file(), f"MMAUV_BIN={given} is not a file"
        return path
    path = REPO / "target" / "release" / "mmauv"
    if not path.is_file():
        pytest.skip("no mmauv binary: build it with `cargo build --release` or set MMAUV_BIN")
    return path


def run_cli(cli, *args, check=True):
    """Runs the CLI; returns the completed process (stdout and stderr as text)."""
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode not in (0, 1):
        raise AssertionError(f"mmauv {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def read_csv_columns(path):
    """The columns of a CSV file as float64 arrays (empty fields NaN), and the header."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(header):
        cols[name] = np.array([float(r[j]) if r[j] != "" else np.nan for r in body])
    return header, cols


def assert_bitwise(a, b, what=""):
    """Equal bit for bit: the same NaNs, and every other value the same float64 bits."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} and {b.shape}"
    na, nb = np.isnan(a), np.isnan(b)
    assert (na == nb).all(), f"{what}: NaN at different rows (first {np.argmax(na != nb)})"
    ba, bb = a.view(np.uint64)[~na], b.view(np.uint64)[~nb]
    if not (ba == bb).all():
        k = int(np.argmax(ba != bb))
        raise AssertionError(f"{what}: first difference at row {k}: {a[~na][k]!r} != {b[~nb][k]!r}")
