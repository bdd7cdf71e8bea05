"""Reads a drop weight run directory (by default the main job's, out/paper_dwt) and draws the Table 6
comparison: per energy, the measured % retained in the paper's 8 scoring classes (Table 2), the paper's own
simulated % (Table 6) and the run's, with the scores.

    PYTHONPATH=build/release/python python3 examples/python/table6_comparison.py --run out/paper_dwt

writes <run>/table6_comparison.png (or --plot PATH).
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import orebreak  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE.parents[1].parent / "shared" / "data"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", default=pathlib.Path("out/paper_dwt"), type=pathlib.Path)
    p.add_argument("--measured", default=DATA / "dwt_gold_ore_table2.csv", type=pathlib.Path)
    p.add_argument("--paper", default=DATA / "paper_simulated_psd_table6.csv", type=pathlib.Path)
    p.add_argument("--plot", type=pathlib.Path, default=None)
    a = p.parse_args()

    run = orebreak.read_run(a.run)
    if run.psd is None:
        raise SystemExit(f"{a.run}: no psd.csv (is it a finished drop_weight run?)")
    measured = orebreak.read_psd_csv(a.measured)
    ours = {s.label: s for s in orebreak.score_psd(measured, run.psd)}
    paper = {s.label: s for s in orebreak.score_psd(measured, orebreak.read_psd_csv(a.paper))}
    labels = [l for l in ours if l in paper]
    if not labels:
        raise SystemExit(f"{a.run}: none of its energies is one of the paper's")

    fig, axes = plt.subplots(1, len(labels), figsize=(5 * len(labels), 4.2), squeeze=False)
    for ax, label in zip(axes[0], labels):
        classes = ours[label].paper_classes
        names = [f"{c.aperture * 1e3:g}" if c.aperture > 0 else "<4.75" for c in classes]
        x = np.arange(len(classes))
        ax.bar(x - 0.27, [c.measured for c in classes], 0.27, label="measured (Table 2)")
        ax.bar(x, [c.simulated for c in paper[label].paper_classes], 0.27,
               label=f"paper (Table 6): {paper[label].paper_score:.2f}")
        ax.bar(x + 0.27, [c.simulated for c in classes], 0.27,
               label=f"this run: {ours[label].paper_score:.2f}")
        ax.set_xticks(x, names, rotation=45)
        ax.set_xlabel("retained on sieve [mm]")
        ax.set_ylabel("retained [%]")
        ax.set_title(f"Ecs = {label} kWh/t (score, percentage points)")
        ax.legend(fontsize=8)
        print(f"E = {label} kWh/t: score {ours[label].paper_score:.2f} "
              f"(paper {paper[label].paper_score:.2f})")
    fig.tight_layout()
    out = a.plot or a.run / "table6_comparison.png"
    fig.savefig(out, dpi=120)
    print(f"plot: {out}")


if __name__ == "__main__":
    main()
