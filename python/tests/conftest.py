"""Shared helpers of the Python tests (run by .ci/run after `cargo test
--release`, which builds the command line these tests compare against)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli() -> str:
    """The command-line binary: $RADSENSE_BIN, or the release build."""
    path = os.environ.get("RADSENSE_BIN", str(ROOT / "target" / "release" / "radsense"))
    if not os.path.exists(path):
        pytest.fail(f"no radsense binary at {path}: build it with `cargo build --release` or set RADSENSE_BIN")
    return path


def run_cli(*args, cwd=ROOT):
    return subprocess.run([cli(), *map(str, args)], cwd=cwd, capture_output=True, text=True)


def without_timing(text: str) -> str:
    """A measurement vector without its `time_s` and `rays` lines."""
    return "\n".join(
        l for l in text.splitlines() if not l.lstrip().startswith(('"time_s"', '"rays"'))
    )


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    """Paths in the tests are relative to the repository root, as the
    command line's examples."""
    monkeypatch.chdir(ROOT)
