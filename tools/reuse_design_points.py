#!/usr/bin/env python3
"""Start a GP_EI calibration's history with another calibration's design points.

    python3 tools/reuse_design_points.py SOURCE.toml SOURCE_OUT TARGET.toml TARGET_OUT

Two GP_EI calibrations with the same base case, `set`, parameters, replicates, seeds and initial points
start from the same Latin-hypercube design: the design does not depend on the objective. A lump's result
depends on its specimen seed, its energy and the point's overrides only, not on the other energies of the
run, so the source's design rows already hold the target's results at every energy the source computed.
This writes TARGET_OUT/history.csv with those rows (the target's columns: its energies' scores, largest
fragments and t10, and its objective from its own fit energies and weights), and `orebreak calibrate
TARGET.toml --out TARGET_OUT` then replays them and goes on with its own surrogate. The hold-out
calibration of docs/validation.md (fitted on 0.10 and 1.00 kWh/t, 0.25 predicted) starts this way from
the main campaign's design.

The design is the first initial_points optimise rows of the source (fewer if the target's max_evaluations
is smaller); its finished ones (status ok) are copied, renumbered in order; a failed one is left for the
target to compute (its failure may lie at an energy the target does not run). `wall_time_s` stays the
source's (it covers the source's energies). Refuses, with exit code 2, a pair whose design or lumps could
differ, a target fit energy the source did not fit, a source whose design is not finished, and a
TARGET_OUT that already has a history.
"""
import os
import pathlib
import sys
import tempfile
import tomllib

# Keys of the calibration file that may differ between the two: everything else decides the design or the
# lumps, or the scores against the measured test.
FREE_TOP = {"fit_energies_kwh_t", "holdout_energies_kwh_t", "weights"}
FREE_OPTIMISE = {"max_evaluations", "batch", "ei_tolerance", "patience", "max_wall_time_s"}
PATH_KEYS = {"base_case", "measured_psd_csv"}
DEFAULT_MAX_EVALUATIONS = 30  # [optimise] max_evaluations when not given (src/io/calibration_config.cpp)


def fail(message):
    print(f"reuse_design_points: {message}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")


def comparable(spec, path):
    """The keys that decide the design and the lumps, paths resolved against the file's folder."""
    out = {}
    for k, v in spec.items():
        if k in FREE_TOP:
            continue
        if k == "optimise":
            out[k] = {ok: ov for ok, ov in v.items() if ok not in FREE_OPTIMISE}
        elif k in PATH_KEYS:
            out[k] = str((pathlib.Path(path).resolve().parent / v).resolve())
        else:
            out[k] = v
    return out


def label(kwh_t):
    """The history's column label of an energy (`score_E0.10`): two decimals in kWh/t."""
    return f"{kwh_t:.2f}"


def energies(spec):
    """The calibration's energies in its history's column order: the fit ones, then the hold-out ones."""
    out = []
    for e in spec.get("fit_energies_kwh_t", []) + spec.get("holdout_energies_kwh_t", []):
        if not any(abs(e - x) <= 1e-9 * e for x in out):
            out.append(e)
    return out


def columns(spec):
    c = ["evaluation", "stage", "candidate"] + [p["key"] for p in spec.get("parameters", [])]
    es = [label(e) for e in energies(spec)]
    c += [f"score_E{e}" for e in es]
    if spec.get("objective") == "passing_score":
        c += [f"passing_E{e}" for e in es]
    c.append("objective")
    c += [f"largest_mm_E{e}" for e in es] + [f"t10_E{e}" for e in es]
    return c + ["wall_time_s", "status", "overrides"]


def escape(s):
    return s.replace("%", "%25").replace(",", "%2C").replace("\n", "%0A")


def read_history(path, expected):
    try:
        lines = pathlib.Path(path).read_text().splitlines()
    except OSError as e:
        fail(f"{path}: {e}")
    lines = [ln for ln in lines if ln and not ln.startswith("#")]
    if not lines:
        fail(f"{path}: no header")
    header = lines[0].split(",")
    if header != [escape(c) for c in expected]:
        fail(f"{path}: its columns are not those of its calibration file; was it written by another one?")
    return [dict(zip(header, ln.split(","))) for ln in lines[1:]]


def main():
    if len(sys.argv) >= 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0)
    if len(sys.argv) != 5:
        fail("usage: reuse_design_points.py SOURCE.toml SOURCE_OUT TARGET.toml TARGET_OUT")
    source_file, source_out, target_file, target_out = sys.argv[1:]
    source, target = load(source_file), load(target_file)
    for name, spec in ((source_file, source), (target_file, target)):
        opt = spec.get("optimise", {})
        if opt.get("algorithm") != "GP_EI":
            fail(f"{name}: [optimise] algorithm is not \"GP_EI\"; only a Latin-hypercube design is "
                 "independent of the objective")
        if "initial_points" not in opt:
            fail(f"{name}: [optimise] initial_points is not given; give the design's size in both files")
        for key in ("screening", "sweep", "rock_targets"):
            if key in spec:
                fail(f"{name}: [{key}] is given; only drop-weight design points are reused")
    a, b = comparable(source, source_file), comparable(target, target_file)
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            fail(f"{target_file}: `{key}` differs from {source_file}'s; the design points or their lumps "
                 "would not be the same")
    fitted = source.get("fit_energies_kwh_t", [])
    for e in target.get("fit_energies_kwh_t", []):
        if not any(abs(e - x) <= 1e-9 * e for x in fitted):
            fail(f"{target_file}: fit energy {e} kWh/t is not one of {source_file}'s fit energies {fitted}")
    history = pathlib.Path(target_out) / "history.csv"
    if history.exists():
        fail(f"{history} exists already: the target has its own history (remove it to start it again)")

    source_history = pathlib.Path(source_out) / "history.csv"
    rows = [r for r in read_history(source_history, columns(source)) if r["stage"] == "optimise"]
    # The design is the first initial_points points (fewer when max_evaluations is smaller), the first
    # optimise rows in the file's order (a resumed run may have numbered a final row between them).
    opt = target["optimise"]
    design = min(int(opt["initial_points"]), int(opt.get("max_evaluations", DEFAULT_MAX_EVALUATIONS)))
    if len(rows) < design:
        fail(f"{source_history}: {len(rows)} of the {design} design points are finished; run "
             f"{source_file} through its design first")
    rows = [r for r in rows[:design] if r["status"] == "ok"]
    if not rows:
        fail(f"{source_history}: none of the {design} design points finished without a failure")
    fit_labels = [label(e) for e in target["fit_energies_kwh_t"]]
    # The target's other energies (its hold-out) are left empty, as its own optimise rows have them.
    unfitted = {f"{c}{e}" for e in map(label, energies(target)) if e not in fit_labels
                for c in ("score_E", "passing_E", "largest_mm_E", "t10_E")}
    weights = target.get("weights", [1.0] * len(fit_labels))
    term = "passing_E" if target.get("objective") == "passing_score" else "score_E"
    cols = columns(target)
    text = (f"# orebreak calibrate: every evaluation of {escape(target_file)} (rerunning with the same --out "
            "replays these rows instead of recomputing them); evaluations 1-"
            f"{len(rows)} are {escape(source_file)}'s design points\n")
    text += ",".join(escape(c) for c in cols) + "\n"
    for n, r in enumerate(rows, start=1):
        objective = 0.0
        for w, e in zip(weights, fit_labels):
            objective += w * float(r[term + e])
        out = dict(r, evaluation=str(n), objective=repr(objective))
        text += ",".join("" if c in unfitted else out.get(c, "") for c in cols) + "\n"
    history.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=history.parent, prefix=".history.csv.")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, history)
    print(f"reuse_design_points: {history}: {len(rows)} design point(s) of {source_out}/history.csv")


if __name__ == "__main__":
    main()
