"""The analysis functions from Python against the published figures the C++ tests also use.

References: the seed paper's Table 6 scored against its Table 2 gives 1.96 / 3.31 / 1.66 percentage points
(to the two decimals printed); t10 of Table 2 is 5.13 / 11.71 / 40.41 % (tests/unit/test_breakage_fit.cpp);
d = (1, 2, 3) mm is a valid basic size set for the sieves 6.7 .. 37.5 mm at 1 mm (the paper's section 4.1).
"""

import numpy as np
import pytest

import orebreak
from conftest import SHARED_DIR

TABLE2 = SHARED_DIR / "data" / "dwt_gold_ore_table2.csv"
TABLE6 = SHARED_DIR / "data" / "paper_simulated_psd_table6.csv"


def test_paper_scores():
    scores = orebreak.score_psd(orebreak.read_psd_csv(TABLE2), orebreak.read_psd_csv(TABLE6))
    assert [s.label for s in scores] == ["0.10", "0.25", "1.00"]
    assert [f"{s.paper_score:.2f}" for s in scores] == ["1.96", "3.31", "1.66"]
    assert [s.energy for s in scores] == pytest.approx([360.0, 900.0, 3600.0])  # J/kg
    assert len(scores[0].paper_classes) == 8


def test_passing_score_of_identical_tables_is_zero():
    m = orebreak.read_psd_csv(TABLE2)
    s = orebreak.score_psd(m, m)
    assert all(x.passing_score == 0.0 and x.paper_score == 0.0 for x in s)


def test_score_a_table_built_in_python():
    m = orebreak.read_psd_csv(TABLE2)
    series = [orebreak.PsdSeries(energy=x.energy, label=x.label, retained_pct=list(x.retained_pct))
              for x in m.series]
    sim = orebreak.PsdTable(source="python", aperture=list(m.aperture), series=series)
    assert [x.paper_score for x in orebreak.score_psd(m, sim)] == [0.0, 0.0, 0.0]


def test_t10_and_fit_ab_of_table2():
    m = orebreak.read_psd_csv(TABLE2)
    d0 = orebreak.fraction_original_size(45e-3, 37.5e-3)
    assert d0 == pytest.approx(41.08e-3, abs=1e-5)
    t10 = [orebreak.t_n(orebreak.psd_from_table(m, k), d0, 10) for k in range(3)]
    assert t10 == pytest.approx([5.13, 11.71, 40.41], abs=0.01)
    fit = orebreak.fit_ab([0.10, 0.25, 1.00], t10)
    assert fit.A <= 100 and fit.b > 0 and fit.Ab == pytest.approx(fit.A * fit.b)
    assert fit.dof == (2 if fit.A_at_bound else 1)  # A on its bound: b alone is fitted
    np.testing.assert_allclose(fit.fitted, t10, atol=0.5)


def test_fit_ab_rejects_too_few_points():
    with pytest.raises(ValueError):
        orebreak.fit_ab([0.1, 0.2], [5.0, 8.0])


def test_select_sizes_finds_the_papers_set():
    mm = 1e-3
    spec = orebreak.SizeSelectionSpec(
        sieves=[x * mm for x in (37.5, 26.5, 19.0, 13.2, 9.5, 6.7)],
        candidates=orebreak.diameter_grid(0.5 * mm, 5.0 * mm, 0.5 * mm, 4.75 * mm),
        tolerance=1 * mm, max_sizes=3)
    sel = orebreak.select_sizes(spec)
    sets = [tuple(round(d / mm, 6) for d in s.diameters) for s in sel.valid]
    assert (1.0, 2.0, 3.0) in sets
    assert sel.sets_tried > len(sel.valid) > 0
    with pytest.raises(TypeError):
        orebreak.SizeSelectionSpec(no_such_field=1)


def test_sieve_and_sizes():
    # One sphere of radius 1 mm: sieve size = diameter; equal masses on a 3 / 1.5 mm series.
    assert orebreak.sieve_size(np.zeros((1, 3)), [1e-3]) == pytest.approx(2e-3, rel=1e-12)
    psd = orebreak.sieve([2.5e-3, 1.0e-3, 2.0e-3], [1.0, 1.0, 2.0], [3e-3, 1.5e-3])
    np.testing.assert_allclose(psd.retained_pct, [0.0, 75.0, 25.0])
    assert psd.total_mass == 4.0 and psd.largest_size == 2.5e-3
    with pytest.raises(ValueError):
        orebreak.sieve([1e-3], [1.0, 2.0], [3e-3])


def test_a_malformed_table_is_refused_not_read_past():
    m = orebreak.read_psd_csv(TABLE2)
    one_class = orebreak.PsdSeries(energy=360.0, label="0.10", retained_pct=[100.0])
    short = orebreak.PsdTable(aperture=list(m.aperture), series=[one_class])
    with pytest.raises(ValueError, match="one value per sieve and the pan"):
        orebreak.score_psd(m, short)
    with pytest.raises(ValueError):
        orebreak.psd_from_table(short, 0)
    with pytest.raises(ValueError):
        orebreak.psd_from_table(m, 3)  # no such series


def test_fragment_sizes_of_another_state_are_refused():
    import conftest

    case = orebreak.load_case(conftest.SMALL_CASE)
    a = orebreak.build_specimen(case, threads=1).state
    fewer = {"specimen.counts": "{ d1 = 10, d2 = 5, d3 = 5 }"}
    b = orebreak.build_specimen(orebreak.load_case(conftest.SMALL_CASE, fewer), threads=1).state
    sizes = orebreak.fragment_sizes(a, orebreak.fragments(a))
    assert len(sizes) == len(orebreak.fragments(a)) and (sizes > 0).all()  # m
    with pytest.raises(ValueError, match="not of this state"):
        orebreak.fragment_sizes(b, orebreak.fragments(a))
