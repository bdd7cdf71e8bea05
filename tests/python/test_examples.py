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
