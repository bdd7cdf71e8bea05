"""orebreak.read_run: a run directory's summary, PSD and per-lump tables as Python / NumPy objects, equal
to what the run returned. Regression only.
"""

import pathlib

import numpy as np
import pytest

import orebreak
from conftest import SHORT, SMALL_CASE, summary


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("read") / "run"
    return orebreak.run(orebreak.load_case(SMALL_CASE, SHORT), out=out, threads=2)


def test_read_run(run, tables):
    d = orebreak.read_run(run.dir)
    assert isinstance(d.fragments[("1.00", 0)], dict) == (tables == "no pandas")
    assert d.status["status"] == "complete"
    assert d.summary["scenario"] == "drop_weight"
    assert [s.label for s in d.psd.series] == ["1.00"]
    # psd.csv holds the percentages to 6 decimals.
    np.testing.assert_allclose(d.psd.series[0].retained_pct, run.tests[0].pooled.retained_pct,
                               rtol=0, atol=1e-5)
    np.testing.assert_allclose(d.psd.aperture, run.tests[0].pooled.aperture, rtol=1e-8)
    frags = d.fragments[("1.00", 0)]
    sizes = np.asarray(frags["size_m"])
    assert len(sizes) == len(run.tests[0].lumps[0].fragment_sizes)
    np.testing.assert_allclose(sizes, run.tests[0].lumps[0].fragment_sizes, rtol=1e-8)
    assert len(d.hammer[("1.00", 0)]["time_s"]) > 2
    table = d.psd_table
    assert list(table["sieve_mm"])[-1] == 0.0  # the pan
    assert "complete" in repr(d)


def test_read_run_missing(tmp_path):
    with pytest.raises(FileNotFoundError):
        orebreak.read_run(tmp_path / "nowhere")


def test_bond_damage_of_a_lumps_frames(tmp_path):
    """The frames of the short case's lump read back: every bond in one place of the damage profile, its
    broken ones those the summary counts (the last frame is the lump's end)."""
    case = orebreak.load_case(SMALL_CASE, {**SHORT, "drop_weight.frame_interval_s": 0.0001})
    r = orebreak.run(case, out=tmp_path / "run", threads=1)
    frames = sorted(p for p in (pathlib.Path(r.dir) / "E1.00" / "frames").glob("r0_*.vtu")
                    if not p.name.endswith("_hammer.vtu"))
    assert len(frames) >= 2
    first = orebreak.read_frame(frames[0])
    assert first.positions.shape == (len(first.point_data["radius"]), 3)
    d = orebreak.bond_damage(first, frames[-1], height_bands=4)
    lump = summary(r.dir)["tests"][0]["replicates"][0]
    assert d["total"] == lump["bonds_formed"] == len(first.bonds)
    assert d["total_broken"] == lump["bonds_broken"]["total"] > 0
    assert d["bonds"].shape == (4, 3)
    assert d["bonds"].sum() == d["total"] and d["broken"].sum() == d["total_broken"]
    f = d["broken_fraction"][~np.isnan(d["broken_fraction"])]
    assert np.all((f >= 0) & (f <= 1))
    assert d["height_mm"][0] == 0 and d["height_mm"][-1] > 10
    with pytest.raises(ValueError):
        orebreak.read_frame(frames[0].with_name(frames[0].stem + "_hammer.vtu"))
