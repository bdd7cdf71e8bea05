"""Shared fixtures of the Python module's tests (ctest label `python`, tests/CMakeLists.txt).

ctest sets OREBREAK_BINARY (the orebreak executable, for comparisons with the command line),
OREBREAK_SOURCE_DIR, OREBREAK_SHARED_DIR and PYTHONPATH (the package in the build tree).
"""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("OREBREAK_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED_DIR = pathlib.Path(os.environ.get("OREBREAK_SHARED_DIR", SOURCE_DIR.parent / "shared"))
SMALL_CASE = SOURCE_DIR / "examples" / "drop_weight" / "small_dwt.toml"

#: The small example cut to about two thousand steps: one energy, one lump of a 0.3 ms impact with the hammer
#: starting in touch (bonds break within it), the lumps one at a time, a checkpoint every 400 steps.
SHORT = {
    "drop_weight.lumps_at_once": 1,
    "drop_weight.max_time_s": 0.0003,
    "drop_weight.replicates": 1,
    "drop_weight.start_gap_mm": 0,
    "drop_weight.tests": "[{ecs_kwh_t = 1.00, hammer_mass_kg = 49.91}]",
    "checkpoint.every_steps": 400,
}


def set_args(overrides):
    """The command line's --set arguments for the same overrides orebreak.load_case takes."""
    import orebreak

    args = []
    for item in orebreak._override_list(overrides):
        args += ["--set", item]
    return args


@pytest.fixture
def cli(tmp_path):
    """Runs the orebreak executable; returns (exit code, stdout, stderr)."""

    def run(*args):
        exe = os.environ.get("OREBREAK_BINARY", "orebreak")
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=tmp_path)
        return p.returncode, p.stdout, p.stderr

    return run


def summary(dir):
    with open(pathlib.Path(dir) / "summary.json", encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(params=["pandas", "no pandas"])
def tables(request, monkeypatch):
    """read_run and read_calibration with pandas DataFrames (when pandas is installed) and with plain dicts
    of arrays."""
    import orebreak

    if request.param == "pandas":
        pytest.importorskip("pandas")
    else:
        monkeypatch.setattr(orebreak.run_directory, "_pandas", None)
    return request.param
