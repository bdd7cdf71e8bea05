"""orebreak.run: the same results as `orebreak run` bit for bit, the arrays of the final state, and the
Ctrl-C / checkpoint contract.

Reference: the orebreak executable on the same case and overrides (summary.json's final_state_hash: an
FNV-1a hash of every final position, velocity and angular velocity bit). Regression only otherwise.
"""

import json
import os
import signal

import numpy as np
import pytest

import orebreak
from conftest import SHORT, SMALL_CASE, SOURCE_DIR, set_args, summary


def hashes(s):
    return [r["final_state_hash"] for t in s["tests"] for r in t["replicates"]]


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "py"
    return orebreak.run(orebreak.load_case(SMALL_CASE, SHORT), out=out, threads=1)


def test_drop_weight_equals_cli(short_run, cli, tmp_path):
    code, out, _ = cli("run", SMALL_CASE, "--out", tmp_path / "cli", "--threads", "2", *set_args(SHORT))
    assert code == 0, out
    py, ref = summary(short_run.dir), summary(tmp_path / "cli")
    assert hashes(py) == hashes(ref)
    assert [l.state_hash for t in short_run.tests for l in t.lumps] == hashes(ref)
    assert py["tests"][0]["psd"] == ref["tests"][0]["psd"]
    # The report is the command line's, but for the directory and the wall times.
    assert short_run.report.splitlines()[0] == out.splitlines()[0]
    assert short_run.exit_code == 0 and json.load(open(short_run.dir / "status.json"))["status"] == "complete"


def test_final_state_arrays(short_run):
    test = short_run.tests[0]
    lump = test.lumps[0]
    s = lump.state
    n = len(s)
    assert n == 360
    assert s.positions.shape == (n, 3) and s.positions.dtype == np.float64
    assert s.velocities.shape == (n, 3) and s.angular_velocities.shape == (n, 3)
    assert s.orientations.shape == (n, 4)
    np.testing.assert_allclose(np.linalg.norm(s.orientations, axis=1), 1.0, rtol=1e-9)
    # SI units: radii 0.5 / 1 / 1.5 mm by type d1 / d2 / d3; the lump within 10 cm of the origin.
    radius_of_type = np.array([0.5e-3, 1.0e-3, 1.5e-3])
    np.testing.assert_allclose(s.radii, radius_of_type[s.types], rtol=1e-12)
    assert np.abs(s.positions).max() < 0.1
    assert np.array_equal(np.sort(s.ids), np.arange(n))
    # Views, not copies, and read-only.
    assert np.shares_memory(s.positions, s.positions) and s.positions.base is not None
    assert not s.positions.flags.writeable and not s.radii.flags.writeable
    # Bonds: rows of the particle arrays, their intact flags.
    b = s.bonds
    assert b.shape == (lump.bonds_formed, 2) and b.dtype == np.int64
    assert b.min() >= 0 and b.max() < n
    np.testing.assert_array_equal(s.ids[b], s.bond_ids)
    assert s.bond_intact.dtype == np.bool_
    assert int((~s.bond_intact).sum()) == lump.bonds_broken > 0
    # Fragments: one id per particle, the library's fragments of the same state.
    f = s.fragment
    assert f.shape == (n,)
    again = orebreak.fragments(s)
    np.testing.assert_array_equal(again.fragment_of[s.ids], f)
    counted = summary(short_run.dir)["tests"][0]["replicates"][0]["fragments"]
    assert len(again) == len(lump.fragment_sizes) == counted
    # Bonded particles share a fragment.
    intact = b[s.bond_intact]
    assert np.array_equal(f[intact[:, 0]], f[intact[:, 1]])
    # The pooled PSD re-sieved from the fragments.
    psd = orebreak.sieve(lump.fragment_sizes, again.masses, short_run.tests[0].pooled.aperture)
    np.testing.assert_array_equal(psd.retained_pct, test.pooled.retained_pct)
    assert test.t_family.t10 == orebreak.t_family(psd, 0.016).t10


def test_hammer_series(short_run):
    h = short_run.tests[0].lumps[0].hammer
    assert len(h["time"]) == len(h["force"]) > 2
    assert np.all(np.diff(h["time"]) > 0)


def test_ctrl_c_leaves_a_resumable_run(tmp_path, cli, short_run):
    """A SIGINT during the run (sent by the progress callable) stops it at a checkpoint as in the CLI."""
    calls = []

    def progress(test, lump):
        calls.append((test, lump.steps))
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    case = orebreak.load_case(SMALL_CASE, {**SHORT, "drop_weight.max_time_s": 0.0004})
    out = tmp_path / "interrupted"
    with pytest.raises(orebreak.Interrupted) as e:
        orebreak.run(case, out=out, threads=1, progress=progress)
    assert e.value.exit_code == 130
    assert "orebreak run --resume " + str(out) in str(e.value)
    assert isinstance(e.value, KeyboardInterrupt)
    assert json.load(open(out / "status.json"))["status"] == "interrupted"
    assert (out / "checkpoint.bin").exists()
    # Python's own SIGINT handling is back.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    # The command line resumes it to the uninterrupted result.
    code, _, err = cli("run", "--resume", out, "--threads", "1")
    assert code == 0, err
    ref = tmp_path / "ref"
    assert cli("run", SMALL_CASE, "--out", ref, "--threads", "1",
               *set_args({**SHORT, "drop_weight.max_time_s": 0.0004}))[0] == 0
    assert hashes(summary(out)) == hashes(summary(ref))


def test_stop_and_resume_from_python(tmp_path, short_run):
    out = tmp_path / "stopped"
    case = orebreak.load_case(SMALL_CASE, SHORT)
    with pytest.raises(orebreak.Interrupted) as e:
        orebreak.run(case, out=out, threads=1, stop_after_steps=500)
    assert e.value.exit_code == 75
    r = orebreak.resume(out, threads=2)
    assert hashes(summary(out)) == hashes(summary(short_run.dir))
    assert r.tests[0].lumps[0].state_hash == short_run.tests[0].lumps[0].state_hash


def test_progress_exception_propagates(tmp_path):
    def progress(test, lump):
        raise ValueError("stop here")

    case = orebreak.load_case(SMALL_CASE, {**SHORT, "drop_weight.max_time_s": 0.0004})
    with pytest.raises(ValueError, match="stop here"):
        orebreak.run(case, out=tmp_path / "raised", threads=1, progress=progress)
    assert json.load(open(tmp_path / "raised" / "status.json"))["status"] == "failed"


def test_refuses_a_previous_run(short_run, cli):
    with pytest.raises(orebreak.InputError) as e:
        orebreak.run(orebreak.load_case(SMALL_CASE, SHORT), out=short_run.dir, threads=1)
    code, _, err = cli("run", SMALL_CASE, "--out", short_run.dir, *set_args(SHORT))
    assert code == e.value.exit_code == 2
    assert err.strip() == "error: " + str(e.value)


def test_lumps_side_by_side_call_progress_from_their_threads(tmp_path):
    """Two lumps on two threads: progress is called from the lumps' threads (with the GIL taken), and the
    result does not depend on the thread count."""
    calls = []
    overrides = {**SHORT, "drop_weight.replicates": 2, "drop_weight.lumps_at_once": 2}
    case = orebreak.load_case(SMALL_CASE, overrides)
    two = orebreak.run(case, out=tmp_path / "two", threads=2, progress=lambda t, l: calls.append(l.replicate))
    one = orebreak.run(case, out=tmp_path / "one", threads=1)
    assert sorted(set(calls)) == [0, 1]
    assert hashes(summary(two.dir)) == hashes(summary(one.dir))
    assert len(two.tests[0].lumps) == 2


def test_impact_equals_cli(tmp_path, cli):
    case_file = SOURCE_DIR / "examples" / "chung_ooi" / "test1_glass.toml"
    r = orebreak.run(case_file, out=tmp_path / "py", threads=1)
    assert cli("run", case_file, "--out", tmp_path / "cli", "--threads", "1")[0] == 0
    py, ref = summary(r.dir), summary(tmp_path / "cli")
    for s in (py, ref):
        s.pop("wall_time_s")
    assert py == ref
    assert r.impact.max_normal_force == ref["max_normal_force_n"]  # N, the same double


def test_wall_press_equals_cli(tmp_path, cli):
    case_file = SOURCE_DIR / "bench" / "peer_case" / "bonded.toml"
    steps = {"wall_press.steps": 50}
    r = orebreak.run(orebreak.load_case(case_file, steps), out=tmp_path / "py", threads=1)
    assert cli("run", case_file, "--out", tmp_path / "cli", "--threads", "1", *set_args(steps))[0] == 0
    assert summary(r.dir)["state_hash"] == summary(tmp_path / "cli")["state_hash"]
    assert r.report.startswith("RESULT orebreak parallel-bond+hertz-mindlin 1 ")


def test_specimen_arrays(short_run):
    """build_specimen packs lump 0's specimen (the same seed; the run then lays it in its pose)."""
    sp = orebreak.build_specimen(orebreak.load_case(SMALL_CASE, SHORT), threads=1)
    s, lump = sp.state, short_run.tests[0].lumps[0].state
    assert len(s) == sum(sp.counts) == 360
    np.testing.assert_array_equal(s.radii[np.argsort(s.ids)], lump.radii[np.argsort(lump.ids)])
    np.testing.assert_array_equal(s.bond_ids, lump.bond_ids)
    assert s.bond_intact.all()
    assert len(orebreak.fragments(s)) == s.fragment.max() + 1 >= 1  # loose particles count as fragments
    assert sp.particle_density > 2700.0  # kg/m^3: solid spheres at the fill fraction give the ore density


def test_specimen_file_equals_cli(tmp_path, cli):
    """A specimen file built from Python is the one `orebreak specimen` writes (its CSV files read back)."""
    spec = SOURCE_DIR / "examples" / "specimen" / "paper_prism.toml"
    small = {"specimen.size_mm": [12.0, 12.0, 12.0], "specimen.counts": "{ d1 = 60, d2 = 30, d3 = 20 }"}
    sp = orebreak.build_specimen(spec, small, threads=1)
    code, out, err = cli("specimen", spec, "--out", tmp_path / "cli", "--threads", "1", *set_args(small))
    assert code == 0, err
    cols = orebreak.run_directory._orebreak._read_csv(tmp_path / "cli" / "particles.csv")
    s = sp.state
    order = np.argsort(s.ids)
    np.testing.assert_array_equal(s.positions[order, 0], cols["x_m"])
    np.testing.assert_array_equal(s.radii[order], cols["radius_m"])
    bonds = orebreak.run_directory._orebreak._read_csv(tmp_path / "cli" / "bonds.csv")
    assert len(s.bonds) == len(bonds["id_a"])
