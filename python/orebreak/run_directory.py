"""A run directory (`orebreak run`'s or `orebreak.run`'s output) read into Python objects.

summary.json and status.json become dicts, psd.csv a PsdTable (the library's reader), the per-lump CSV
files (fragments, hammer) columns of NumPy arrays, or pandas DataFrames when pandas is installed.
"""

import glob
import json
import os
import re

from . import _orebreak

try:
    import pandas as _pandas
except ImportError:  # pandas is optional
    _pandas = None


def _json_file(path):
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _table(columns):
    return _pandas.DataFrame(columns) if _pandas is not None else columns


def _per_lump(dir, stem):
    """{(test label, replicate): table} for E<label>/<stem>_r<replicate>.csv."""
    out = {}
    for path in sorted(glob.glob(os.path.join(dir, "E*", stem + "_r*.csv"))):
        m = re.fullmatch(r"E(.+)", os.path.basename(os.path.dirname(path)))
        r = re.fullmatch(stem + r"_r(\d+)\.csv", os.path.basename(path))
        if m and r:
            out[(m.group(1), int(r.group(1)))] = _table(_orebreak._read_csv(path))
    return out


class RunDirectory:
    """What a run left in its directory.

    path; status (status.json) and summary (summary.json) as dicts (None when absent); psd: psd.csv as a
    PsdTable (energies J/kg, apertures m), None when absent; psd_table: the same as columns (sieve_mm and
    retained % per energy label; a DataFrame with pandas); fragments and hammer: {(label, replicate):
    columns} from E<label>/fragments_r<replicate>.csv and hammer_r<replicate>.csv (units in the column
    names).
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        if not os.path.isdir(self.path):
            raise FileNotFoundError(f"{self.path}: no such run directory")
        self.status = _json_file(os.path.join(self.path, "status.json"))
        self.summary = _json_file(os.path.join(self.path, "summary.json"))
        psd_path = os.path.join(self.path, "psd.csv")
        self.psd = _orebreak.read_psd_csv(psd_path) if os.path.exists(psd_path) else None
        self.fragments = _per_lump(self.path, "fragments")
        self.hammer = _per_lump(self.path, "hammer")

    @property
    def psd_table(self):
        if self.psd is None:
            return None
        import numpy as np

        classes = [a * 1e3 for a in self.psd.aperture] + [0.0]  # the pan as 0 mm
        columns = {"sieve_mm": np.array(classes)}
        for s in self.psd.series:
            columns[s.label] = np.array(s.retained_pct)
        return _table(columns)

    def __repr__(self):
        status = self.status["status"] if self.status else "no status"
        return f"RunDirectory({self.path!r}, {status})"


def read_run(dir):
    """Reads a run directory (see RunDirectory)."""
    return RunDirectory(dir)
