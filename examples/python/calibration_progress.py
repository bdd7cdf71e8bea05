"""A calibration's progress, read from its directory while it runs or after: every evaluation of its
history.csv as a Markdown table (parameters, paper score per energy, objective, t10 per energy, computing
time, status), the best row so far marked, and optionally a plot of the objective against the evaluation
with the running best.

    PYTHONPATH=build/release/python python3 examples/python/calibration_progress.py \\
        validation/gold_ore/campaign --plot out/campaign_progress.png
"""

import argparse
import math

import numpy as np

import orebreak


def short_name(key):
    """The last part of a parameter's key (bonds.strength_scale -> strength_scale)."""
    return key.rsplit(".", 1)[-1]


def number(x, digits=4):
    if isinstance(x, (float, np.floating)) and math.isnan(x):
        return ""
    return f"{x:.{digits}g}"


def table(c):
    """The history as Markdown lines; the best finished row (smallest objective) in bold."""
    h = c.history
    labels = [f"{e:.2f}" for e in c.energies_kwh_t]
    head = (["eval", "stage"] + [short_name(k) for k in c.parameters] + [f"score {e}" for e in labels]
            + ["objective"] + [f"t10 {e} %" for e in labels] + ["time s", "status"])
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    best = c.best_observed()
    for k in range(len(c)):
        row = [str(h["evaluation"][k]), h["stage"][k]]
        row += [number(h[p][k]) for p in c.parameters]
        row += [number(h[f"score_E{e}"][k]) for e in labels]
        objective = number(h["objective"][k])
        if best is not None and h["evaluation"][k] == best["evaluation"] and h["stage"][k] == best["stage"]:
            objective = f"**{objective}**"
        row.append(objective)
        row += [number(h[f"t10_E{e}"][k], 3) for e in labels]
        row += [f"{h['wall_time_s'][k]:.0f}", h["status"][k]]
        lines.append("| " + " | ".join(row) + " |")
    return lines


def plot(c, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = c.history
    ok = np.array([s == "ok" and g != "final" for s, g in zip(h["status"], h["stage"])])
    ev = np.asarray(h["evaluation"])[ok]
    obj = np.asarray(h["objective"], dtype=float)[ok]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ev, obj, "o", label="evaluation")
    ax.step(ev, np.minimum.accumulate(obj), where="post", label="best so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective (percentage points)")
    ax.set_title(c.path)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="the calibration's --out directory")
    ap.add_argument("--plot", help="write the objective against the evaluation to this PNG")
    args = ap.parse_args()
    c = orebreak.read_calibration(args.dir)
    if c.history is None:
        raise SystemExit(f"{args.dir}: no history.csv yet")
    print("\n".join(table(c)))
    best = c.best_observed()
    if best is not None:
        values = ", ".join(f"{k} = {number(best[k])}" for k in c.parameters)
        objective = number(best["objective"])
        print(f"\nbest so far: evaluation {best['evaluation']}, objective {objective} ({values})")
    if c.summary is not None:
        b = c.summary["best"]
        print(f"the calibration's answer: evaluation {b['evaluation']}, objective {number(b['objective'])}")
    if args.plot:
        plot(c, args.plot)
        print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
