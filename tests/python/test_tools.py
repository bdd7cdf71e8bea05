"""tools/reuse_design_points.py: a GP_EI calibration started from another one's design points replays
them, and they are what it computes itself (a lump does not depend on the other energies of its run).
"""

import os
import subprocess
import sys

from conftest import SOURCE_DIR

SMALL_CASE = SOURCE_DIR / "examples" / "drop_weight" / "small_dwt.toml"
TOOL = SOURCE_DIR / "tools" / "reuse_design_points.py"


def calibration(fit, holdout=(), extra="", strength_max=2.0, algorithm="GP_EI"):
    held = f"holdout_energies_kwh_t = {list(holdout)}\n" if holdout else ""
    return (f'base_case = "{SMALL_CASE}"\n'
            'set = ["drop_weight.max_time_s=0.0008", "drop_weight.start_gap_mm=0"]\n'
            f"fit_energies_kwh_t = {list(fit)}\n{held}{extra}"
            'objective = "passing_score"\n'
            "[[parameters]]\nkey = \"bonds.strength_scale\"\nmin = 0.5\n"
            f"max = {strength_max}\nlog = true\n"
            f'[optimise]\nalgorithm = "{algorithm}"\nmax_evaluations = 3\ninitial_points = 3\n'
            "ei_tolerance = 0\n")


def orebreak(*args, cwd):
    binary = os.environ.get("OREBREAK_BINARY", "orebreak")
    p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def reuse(*args, cwd):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd)


def rows(path):
    lines = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    return [dict(zip(header, ln.split(","))) for ln in lines[1:]]


def test_reused_design_points_replay_and_equal_the_computed_ones(tmp_path):
    (tmp_path / "source.toml").write_text(calibration([0.10, 0.25, 1.00]))
    (tmp_path / "target.toml").write_text(calibration([1.00, 0.10], holdout=[0.25],
                                                      extra="weights = [2.0, 0.5]\n"))
    orebreak("calibrate", "source.toml", "--out", "source", "--threads", "2", cwd=tmp_path)
    p = reuse("source.toml", "source", "target.toml", "target", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "3 design point(s)" in p.stdout

    seeded = rows(tmp_path / "target" / "history.csv")
    assert [r["evaluation"] for r in seeded] == ["1", "2", "3"]
    for r in seeded:
        fitted = 0.0 + 2.0 * float(r["passing_E1.00"]) + 0.5 * float(r["passing_E0.10"])
        assert float(r["objective"]) == fitted
        assert r["passing_E0.25"] == "" and r["score_E0.25"] == ""  # the target's hold-out: not fitted
    # The points' lumps differ, so equal rows below are not equal by accident.
    assert len({(r["largest_mm_E1.00"], r["largest_mm_E0.10"]) for r in seeded}) == 3

    log = orebreak("calibrate", "target.toml", "--out", "target", "--threads", "2", cwd=tmp_path)
    for e in (1, 2, 3):
        assert f"[optimise] evaluation {e} replayed" in log, log
    orebreak("calibrate", "target.toml", "--out", "fresh", "--threads", "2", cwd=tmp_path)
    replayed = rows(tmp_path / "target" / "history.csv")
    computed = rows(tmp_path / "fresh" / "history.csv")
    assert len(replayed) == len(computed)
    for a, b in zip(replayed, computed):
        # Bit for bit, all but the wall time (the replayed rows keep the source's, which ran two energies).
        assert {k: v for k, v in a.items() if k != "wall_time_s"} == \
            {k: v for k, v in b.items() if k != "wall_time_s"}


def test_reuse_refuses_a_different_design_or_an_existing_history(tmp_path):
    (tmp_path / "source.toml").write_text(calibration([0.10, 1.00]))
    (tmp_path / "wider.toml").write_text(calibration([1.00], strength_max=4.0))
    (tmp_path / "nm.toml").write_text(calibration([1.00], algorithm="NELDER_MEAD"))
    (tmp_path / "other_energy.toml").write_text(calibration([0.25]))
    (tmp_path / "ok.toml").write_text(calibration([1.00]))
    (tmp_path / "ok").mkdir()
    (tmp_path / "ok" / "history.csv").write_text("# kept\n")
    (tmp_path / "fresh.toml").write_text(calibration([1.00]))
    # The source's design cut short: two of its three points.
    orebreak("calibrate", "source.toml", "--out", "source", "--threads", "2", "--max-evaluations", "2",
             cwd=tmp_path)
    cases = {"wider.toml": "`parameters` differs", "nm.toml": "not \"GP_EI\"",
             "other_energy.toml": "fit energy 0.25", "ok.toml": "exists already",
             "fresh.toml": "2 of the 3 design points are finished"}
    for target, message in cases.items():
        p = reuse("source.toml", "source", target, target.removesuffix(".toml"), cwd=tmp_path)
        assert p.returncode == 2 and p.stderr.startswith("reuse_design_points: "), p.stderr
        assert message in p.stderr, p.stderr
    assert (tmp_path / "ok" / "history.csv").read_text() == "# kept\n"
    assert not (tmp_path / "fresh" / "history.csv").exists()
