"""The two example scripts of examples/python/ run on the small case (impacts cut to 0.3 ms) and write
their plots. Regression only: that they run and draw, not what the curves show.
"""

import os
import subprocess
import sys

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run_script(name, *args, cwd):
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True,
                       text=True,
                       cwd=cwd, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_sweep_then_table6(tmp_path):
    out = tmp_path / "sweep"
    text = run_script("sweep_bond_strength.py", "--scales", "0.5,2", "--max-time-s", "0.0003",
                      "--threads", "2",
                      "--out", out, cwd=tmp_path)
    assert text.count("strength_scale") == 2
    assert (out / "sweep.png").stat().st_size > 10_000
    text = run_script("table6_comparison.py", "--run", out / "scale_2", cwd=tmp_path)
    assert "E = 1.00 kWh/t: score" in text and "(paper 1.66)" in text
    assert (out / "scale_2" / "table6_comparison.png").stat().st_size > 10_000


def run_half_size(*args, cwd):
    script = SOURCE_DIR / "tools" / "half_size_particles.py"
    env = {**os.environ, "OREBREAK": os.environ.get("OREBREAK_BINARY", "orebreak")}
    return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=env)


def test_half_size_particles_halves_the_types_and_multiplies_the_counts(tmp_path):
    p = run_half_size("check", SOURCE_DIR / "examples" / "rock_tests" / "ucs.toml", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    command = p.stdout.splitlines()[0]
    for s in ("particle_types.0.diameter_mm=0.5", "particle_types.1.diameter_mm=1 ",
              "particle_types.2.diameter_mm=1.5", "specimen.counts.d1=4024", "specimen.counts.d2=2416",
              "specimen.counts.d3=3224", "bonds.contact_radius_offset_mm=0.05",
              "validation/resolution/bond_parameters_half_size.csv"):
        assert s in command, command
    assert "valid" in p.stdout


def test_half_size_particles_refuses_a_case_without_table3(tmp_path):
    p = run_half_size("check", SOURCE_DIR / "examples" / "chung_ooi" / "test1_glass.toml", cwd=tmp_path)
    assert p.returncode == 2
    assert "table_csv" in p.stderr
    p = run_half_size("simulate", SOURCE_DIR / "examples" / "rock_tests" / "ucs.toml", cwd=tmp_path)
    assert p.returncode == 2 and "usage" in p.stderr


def test_half_size_particles_halves_the_crushing_reference_diameter():
    import importlib.util

    spec = importlib.util.spec_from_file_location("half_size", SOURCE_DIR / "tools" / "half_size_particles.py")
    half_size = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(half_size)
    args = half_size.overrides(str(SOURCE_DIR / "examples" / "drop_weight" / "paper_dwt.toml"))
    sets = args[1::2]
    assert args[0::2] == ["--set"] * len(sets)
    assert "materials.0.crush_reference_diameter_mm=0.5" in sets
    assert "specimen.counts.d1=20000" in sets and "particle_types.2.diameter_mm=1.5" in sets
