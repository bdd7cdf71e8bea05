"""Sweeps one bond parameter (bonds.strength_scale) on the small drop weight example and plots the PSD
curves and t10 against the specific energy for each value.

    PYTHONPATH=build/release/python python3 examples/python/sweep_bond_strength.py --out out/sweep

writes out/sweep/scale_<value>/ (one run directory per value) and out/sweep/sweep.png. --max-time-s cuts
each impact short (a quick look; tests/python/test_examples.py runs it so).
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import orebreak  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
SMALL_CASE = HERE.parent / "drop_weight" / "small_dwt.toml"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default=SMALL_CASE, type=pathlib.Path)
    p.add_argument("--scales", default="1,2,5", help="bonds.strength_scale values (comma-separated)")
    p.add_argument("--out", default=pathlib.Path("out/sweep"), type=pathlib.Path)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--max-time-s", type=float, default=None,
                   help="drop_weight.max_time_s (cut the impacts short)")
    p.add_argument("--overwrite", action="store_true")
    a = p.parse_args()

    scales = [float(x) for x in a.scales.split(",")]
    fig, (ax_psd, ax_t10) = plt.subplots(1, 2, figsize=(11, 4.5))
    for k, scale in enumerate(scales):
        overrides = {"bonds.strength_scale": scale}
        if a.max_time_s is not None:
            overrides["drop_weight.max_time_s"] = a.max_time_s
        case = orebreak.load_case(a.case, overrides)
        result = orebreak.run(case, out=a.out / f"scale_{scale:g}", threads=a.threads, overwrite=a.overwrite)
        energies, t10 = [], []
        for i, test in enumerate(result.tests):
            psd = test.pooled
            style = ["-", "--", ":"][i % 3]
            ax_psd.semilogx(psd.aperture * 1e3, psd.passing_pct, style, color=f"C{k}",
                            label=f"x{scale:g}, {test.label} kWh/t")
            ecs = sum(l.specific_energy for l in test.lumps) / len(test.lumps) / orebreak.KWH_PER_T
            energies.append(ecs)
            t10.append(test.t_family.t10)
        ax_t10.plot(energies, t10, "o-", color=f"C{k}", label=f"strength x{scale:g}")
        shown = ", ".join("n/a" if t is None else f"{t:.1f} %" for t in t10)
        print(f"strength_scale {scale:g}: t10 = {shown}")
    ax_psd.set_xlabel("sieve size [mm]")
    ax_psd.set_ylabel("passing [%]")
    ax_psd.set_title("PSD per strength scale and energy")
    ax_psd.legend(fontsize=7)
    ax_t10.set_xlabel("specific energy Ecs [kWh/t]")
    ax_t10.set_ylabel("t10 [%]")
    ax_t10.set_title("t10 against energy")
    ax_t10.legend(fontsize=8)
    fig.tight_layout()
    a.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out / "sweep.png", dpi=120)
    print(f"plot: {a.out / 'sweep.png'}")


if __name__ == "__main__":
    main()
