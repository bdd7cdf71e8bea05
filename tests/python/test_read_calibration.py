"""orebreak.read_calibration: a calibration directory's history and summary as Python / NumPy objects,
equal to what the command line wrote. Regression and the history format's decoding (docs/calibration.md,
"Outputs"); exact comparisons (the values are the file's own numbers).
"""

import math
import os
import subprocess

import numpy as np
import pytest

import orebreak
from conftest import SOURCE_DIR, summary

UCS_CASE = SOURCE_DIR / "examples" / "rock_tests" / "ucs.toml"
SMALL_CYLINDER = ["specimen.diameter_mm=10", "specimen.height_mm=20", "specimen.counts.d1=400",
                  "specimen.counts.d2=160", "specimen.counts.d3=0"]


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    """A two-point rock-only sweep of the bond strength scale against a UCS (seconds)."""
    d = tmp_path_factory.mktemp("calib")
    sets = ", ".join(f'"{s}"' for s in SMALL_CYLINDER)
    (d / "calib.toml").write_text(
        f'mode = "sweep"\n[[rock_targets]]\ncase = "{UCS_CASE}"\nset = [{sets}]\nquantity = "ucs_mpa"\n'
        'measured = 70.0\n[[parameters]]\nkey = "bonds.strength_scale"\nmin = 2000.0\nmax = 4000.0\n'
        "[[sweep.points]]\nvalues = [2500.0]\n[[sweep.points]]\nvalues = [3500.0]\n")
    out = d / "out"
    exe = os.environ.get("OREBREAK_BINARY", "orebreak")
    p = subprocess.run([exe, "calibrate", str(d / "calib.toml"), "--out", str(out), "--threads", "1"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr + p.stdout
    return out


def test_read_calibration(calibration, tables):
    c = orebreak.read_calibration(calibration)
    s = summary(calibration)
    assert c.summary == s
    assert c.parameters == ["bonds.strength_scale"]
    assert c.energies_kwh_t == []  # rock targets only: no PSD scores
    h = c.history
    assert isinstance(h, dict) == (tables == "no pandas")
    assert len(c) == len(h["evaluation"]) >= 2
    assert list(h["bonds.strength_scale"][:2]) == [2500.0, 3500.0]
    assert list(h["stage"][:2]) == ["sweep", "sweep"]
    assert np.all(np.isfinite(np.asarray(h["rock1_ucs_pa"][:2], dtype=float)))
    best = c.best_observed()
    rows = zip(h["objective"], h["status"], h["stage"])
    objectives = [o for o, status, stage in rows if status == "ok" and stage != "final"]
    assert best["objective"] == min(objectives)
    assert best["objective"] == s["best"]["objective"]
    assert best["bonds.strength_scale"] == s["best"]["parameters"]["bonds.strength_scale"]
    assert "ended" in repr(c)


def test_summary_of_an_earlier_run_is_not_current(calibration, tmp_path):
    """A resumed calibration's history grows past its earlier summary.json: the summary is withheld."""
    d = tmp_path / "resumed"
    d.mkdir()
    text = (calibration / "history.csv").read_text()
    last = text.rstrip("\n").split("\n")[-1]
    n = int(last.split(",")[0])
    (d / "history.csv").write_text(text + last.replace(f"{n},", f"{n + 1},", 1) + "\n")
    (d / "summary.json").write_text((calibration / "summary.json").read_text())
    c = orebreak.read_calibration(d)
    assert len(c) == summary(calibration)["evaluations"] + 1
    assert c.summary is None
    assert "running or stopped" in repr(c)


def test_history_fields_are_decoded(tmp_path):
    """Percent-encoded text, empty numbers (NaN), a failed row that best_observed skips, no summary yet."""
    (tmp_path / "history.csv").write_text(
        "# orebreak calibrate: every evaluation of x.toml (...)\n"
        "evaluation,stage,candidate,a,score_E0.10,score_E1.00,objective,t10_E0.10,wall_time_s,status,"
        "overrides\n"
        "1,optimise,,0.5,3.0,4.0,7.0,,1.5,ok,a=0.5;b=[1%2C 2]\n"
        "2,optimise,,0.7,,,1.0,,2.0,numerical failure: 100%25 overlap%0Aat step 7,a=0.7;c=x\ry%252C\r\n"
        "3,optimise,,0.9,2.0,4.5,6.5,12.5,1.0,ok,a=0.9\n")
    c = orebreak.read_calibration(tmp_path)
    assert c.summary is None
    assert c.parameters == ["a"]
    assert c.energies_kwh_t == [0.10, 1.00]
    h = c.history
    assert h["overrides"][0] == "a=0.5;b=[1, 2]"
    assert h["status"][1] == "numerical failure: 100% overlap\nat step 7"
    assert h["overrides"][1] == "a=0.7;c=x\ry%2C"  # a '\r' inside a field stays; its end is trimmed
    assert math.isnan(h["score_E0.10"][1]) and math.isnan(h["t10_E0.10"][0])
    assert h["t10_E0.10"][2] == 12.5
    best = c.best_observed()
    assert best["evaluation"] == 3 and best["objective"] == 6.5
    assert "running or stopped" in repr(c)


def test_read_calibration_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        orebreak.read_calibration(tmp_path / "missing")
    empty = orebreak.read_calibration(tmp_path)
    assert empty.history is None and empty.best_observed() is None and len(empty) == 0
    (tmp_path / "history.csv").write_text("# comment\nevaluation,stage,candidate,a,objective,status\n")
    header_only = orebreak.read_calibration(tmp_path)
    assert len(header_only) == 0 and header_only.parameters == ["a"]
    assert len(header_only.history["objective"]) == 0 and header_only.best_observed() is None
    bad = [
        ("evaluation,stage,candidate,objective\n,optimise,,1.0\n",
         "column evaluation: every row needs a whole number"),
        ("evaluation,stage,candidate,objective\n1,optimise,,x\n", "objective: 'x' is not a number"),
        ("a,b\n1,2\n", "not a calibration history"),
        ("evaluation,stage,candidate,objective\n1,optimise\n", "row 1 has 2 fields"),
    ]
    for text, message in bad:
        (tmp_path / "history.csv").write_text(text)
        with pytest.raises(ValueError, match=message):
            orebreak.read_calibration(tmp_path)
