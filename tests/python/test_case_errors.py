"""load_case: the same validation and messages as the command line, raised with its exit-code category.

Reference: the orebreak executable on the same input (its stderr line "error: <message>" and exit code).
"""

import pytest

import orebreak
from conftest import SMALL_CASE, set_args


def test_version():
    assert orebreak.__version__.count(".") == 2


def test_loads_the_small_example():
    case = orebreak.load_case(SMALL_CASE)
    assert case.scenario == "drop_weight"
    assert case.test_labels == ["0.10", "0.25", "1.00"]
    assert case.sieves[0] > case.sieves[-1] > 0  # m, descending
    assert case.original_size == pytest.approx(0.016)  # m (original_size_mm = 16)


def test_overrides_apply():
    case = orebreak.load_case(SMALL_CASE, {"drop_weight.replicates": 3, "specimen.seed": 7})
    assert case.replicates == 3
    assert case.overrides == ["drop_weight.replicates=3", "specimen.seed=7"]


@pytest.mark.parametrize("overrides", [
    {"drop_weight.replicates": -1},             # out of range
    {"materials.0.restitution": 1.5},           # out of range
    {"drop_weight.no_such_key": 1},             # unknown key: the valid ones are listed
    {"time.steps_per_contact": "many"},         # wrong type
])
def test_bad_override_same_message_as_cli(overrides, cli):
    with pytest.raises(orebreak.InputError) as e:
        orebreak.load_case(SMALL_CASE, overrides)
    code, _, err = cli("check", SMALL_CASE, *set_args(overrides))
    assert code == 2 and e.value.exit_code == 2
    assert err.strip() == "error: " + str(e.value)
    assert e.value.key  # names the key


def test_missing_file_is_input_error(tmp_path, cli):
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(orebreak.InputError) as e:
        orebreak.load_case(missing)
    code, _, err = cli("check", missing)
    assert code == 2
    assert err.strip() == "error: " + str(e.value)


def test_file_line_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL_CASE.read_text().replace("restitution = 0.5", "restitution = -0.5", 1)
                   .replace('"../../../shared', '"' + str(SMALL_CASE.parents[3] / "shared")))
    with pytest.raises(orebreak.InputError) as e:
        orebreak.load_case(bad)
    assert e.value.file == str(bad)
    assert e.value.line == next(i + 1 for i, l in enumerate(bad.read_text().splitlines()) if "-0.5" in l)
    assert e.value.key.endswith("restitution")
    assert isinstance(e.value, ValueError) and isinstance(e.value, orebreak.Error)
