"""ParaView frames of a drop-weight lump (``E<label>/frames/r<r>_<n>.vtu``, ASCII VTK written by orebreak)
as NumPy arrays, and where in the lump its bonds broke.

A frame holds the particles (points: position, radius, id, velocity, fragment id) and the bonds (two-point
line cells with ``is_bond`` = 1, ``intact``, tensile and shear stress); docs/models/drop_weight.md,
"Outputs". ``bond_damage`` places each bond at its midpoint in a first frame (the lump as posed, before
the impact) and reads whether it is intact in a later one.
"""

import re as _re

import numpy as _np


class Frame:
    """One frame: ``positions`` (n, 3) m, ``point_data`` {name: array per particle}, ``bonds`` (m, 2)
    particle indices of the frame's bond cells, ``bond_data`` {name: array per bond}."""

    def __init__(self, positions, point_data, bonds, bond_data):
        self.positions = positions
        self.point_data = point_data
        self.bonds = bonds
        self.bond_data = bond_data


def _arrays(block):
    out = {}
    for m in _re.finditer(r'<DataArray([^>]*)>(.*?)</DataArray>', block, _re.S):
        name = _re.search(r'Name="([^"]+)"', m.group(1))
        kind = _re.search(r'type="([^"]+)"', m.group(1)).group(1)
        comps = _re.search(r'NumberOfComponents="(\d+)"', m.group(1))
        values = _np.array(m.group(2).split(), dtype=float if kind.startswith("Float") else _np.int64)
        if comps and int(comps.group(1)) > 1:
            values = values.reshape(-1, int(comps.group(1)))
        out[name.group(1) if name else ""] = values
    return out


def read_frame(path):
    """Reads one particle frame (not a ``*_hammer.vtu``). Raises ValueError when the file is not one."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if 'format="ascii"' not in text or "<UnstructuredGrid>" not in text:
        raise ValueError(f"{path}: not an ASCII VTK unstructured grid written by orebreak")
    def section(tag):
        m = _re.search(rf"<{tag}(?:\s[^>]*)?>(.*?)</{tag}>", text, _re.S)
        return m.group(1) if m else ""
    positions = _arrays(section("Points"))[""].reshape(-1, 3)
    point_data = _arrays(section("PointData"))
    cell_data = _arrays(section("CellData"))
    cells = _arrays(section("Cells"))
    if "is_bond" not in cell_data or "connectivity" not in cells:
        raise ValueError(f"{path}: no bond cells (is it a hammer frame?)")
    offsets = cells["offsets"]
    starts = _np.concatenate([[0], offsets[:-1]])
    is_bond = cell_data["is_bond"] == 1
    if _np.any(offsets[is_bond] - starts[is_bond] != 2):
        raise ValueError(f"{path}: a bond cell without two points")
    conn = cells["connectivity"]
    bonds = _np.stack([conn[starts[is_bond]], conn[starts[is_bond] + 1]], axis=1)
    bond_data = {k: v[is_bond] for k, v in cell_data.items() if k != "is_bond"}
    return Frame(positions, point_data, bonds, bond_data)


def bond_damage(first, last, height_bands=8, side_edges_mm=(0.0, 4.0, 8.0, float("inf"))):
    """Broken fraction of the bonds by height above the anvil and by distance to the nearest side.

    ``first`` and ``last`` are frames (or paths) of the same lump with the same bonds: each bond is placed
    at its midpoint in ``first``, between the lowest and highest particle centre there cut into
    ``height_bands`` equal bands, and by its distance to the nearest vertical face of the box around the
    particle centres (bins with the edges ``side_edges_mm``); ``last`` says whether it is intact. Returns a
    dict: ``height_mm`` (band edges above the lowest centre), ``side_mm`` (bin edges), ``bonds`` and
    ``broken`` (counts, bands x bins), ``broken_fraction`` (NaN where a cell has no bond), ``total`` and
    ``total_broken``.
    """
    if not isinstance(first, Frame):
        first = read_frame(first)
    if not isinstance(last, Frame):
        last = read_frame(last)
    if first.bonds.shape != last.bonds.shape or not _np.array_equal(first.bonds, last.bonds):
        raise ValueError("bond_damage: the two frames do not list the same bonds")
    if not _np.array_equal(first.point_data.get("id"), last.point_data.get("id")):
        raise ValueError("bond_damage: the two frames do not hold the same particles in the same order")
    p = first.positions
    mid = 0.5 * (p[first.bonds[:, 0]] + p[first.bonds[:, 1]])
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    height = _np.linspace(0.0, z1 - z0, height_bands + 1)
    lo, hi = p[:, :2].min(axis=0), p[:, :2].max(axis=0)
    side = _np.minimum(mid[:, :2] - lo, hi - mid[:, :2]).min(axis=1) * 1e3
    h = _np.clip(_np.searchsorted(height, mid[:, 2] - z0, side="right") - 1, 0, height_bands - 1)
    edges = _np.asarray(side_edges_mm, dtype=float)
    s = _np.clip(_np.searchsorted(edges, side, side="right") - 1, 0, len(edges) - 2)
    broken = last.bond_data["intact"] == 0
    bonds = _np.zeros((height_bands, len(edges) - 1), dtype=_np.int64)
    nbroken = _np.zeros_like(bonds)
    _np.add.at(bonds, (h, s), 1)
    _np.add.at(nbroken, (h, s), broken.astype(_np.int64))
    with _np.errstate(invalid="ignore", divide="ignore"):
        fraction = _np.where(bonds > 0, nbroken / _np.maximum(bonds, 1), _np.nan)
    return {"height_mm": height * 1e3, "side_mm": edges, "bonds": bonds, "broken": nbroken,
            "broken_fraction": fraction, "total": int(len(broken)), "total_broken": int(broken.sum())}
