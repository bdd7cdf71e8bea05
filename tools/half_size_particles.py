#!/usr/bin/env python3
"""Run a case built on the seed paper's Table 3 with basic particles of half the size.

    python3 tools/half_size_particles.py run CASE.toml [orebreak run arguments ...]
    python3 tools/half_size_particles.py check CASE.toml [--set ...]

The same rock at a finer resolution (docs/validation.md, "Basic particles of half the size"): every
particle type's diameter halves, the specimen's counts grow eightfold (the same solid fraction in the same
envelope), the bond contact radius offset and a crushable material's reference diameter halve, and the
bonds come from validation/resolution/bond_parameters_half_size.csv (Table 3 with the bond lengths halved:
stiffnesses per unit area doubled, strengths kept, r0 halved). Everything else, `--set` overrides
included, is passed to `orebreak run` (or `check`) unchanged; $OREBREAK names the binary (default
build/release/src/orebreak). Prints the command before running it.
"""
import os
import pathlib
import shlex
import shutil
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
HALF_TABLE = ROOT / "validation" / "resolution" / "bond_parameters_half_size.csv"
TABLE3_NAME = "bond_parameters_table3.csv"


def fail(message):
    print(f"half_size_particles: {message}", file=sys.stderr)
    sys.exit(2)


def overrides(case_path):
    try:
        with open(case_path, "rb") as f:
            case = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{case_path}: {e}")
    bonds = case.get("bonds", {})
    if not str(bonds.get("table_csv", "")).endswith(TABLE3_NAME):
        fail(f"{case_path}: [bonds] table_csv is not the seed paper's {TABLE3_NAME}; "
             "the half-size table is Table 3's")
    if "pairs" in bonds:
        fail(f"{case_path}: [[bonds.pairs]] is given; its rules (lengths, radii, stiffnesses) are not "
             "scaled here")
    if "specimen_dir" in case.get("drop_weight", {}) or "import" in case:
        fail(f"{case_path}: the specimen is read from files (drop_weight.specimen_dir or [import]); "
             "only a specimen built from [specimen] can be rebuilt at half the size")
    types = case.get("particle_types", [])
    diameters = [t.get("diameter_mm") for t in types]
    if None in diameters or sorted(diameters) != [1.0, 2.0, 3.0]:
        fail(f"{case_path}: [[particle_types]] diameter_mm are {diameters}, not Table 3's 1 / 2 / 3 mm")
    specimen = case.get("specimen", {})
    counts = specimen.get("counts")
    if counts is None and "volume_fractions" not in specimen:
        fail(f"{case_path}: [specimen] has neither counts nor volume_fractions")
    table = os.path.relpath(HALF_TABLE, pathlib.Path(case_path).resolve().parent)
    sets = [f"bonds.table_csv={table}"]
    sets += [f"particle_types.{i}.diameter_mm={d / 2:g}" for i, d in enumerate(diameters)]
    # volume_fractions give eight times the counts by themselves once the diameters halve.
    sets += [f"specimen.counts.{name}={8 * n}" for name, n in (counts or {}).items()]
    if "contact_radius_offset_mm" in bonds:
        sets.append(f"bonds.contact_radius_offset_mm={bonds['contact_radius_offset_mm'] / 2:g}")
    # A crushable basic particle keeps its strength relative to its size: the law's reference diameter
    # halves with the particles (the Weibull size effect would otherwise make the small spheres stronger
    # than the contacts' overlap allows, and they pinch instead of crushing).
    for i, m in enumerate(case.get("materials", [])):
        if "crush_reference_diameter_mm" in m:
            sets.append(f"materials.{i}.crush_reference_diameter_mm={m['crush_reference_diameter_mm'] / 2:g}")
    return [arg for s in sets for arg in ("--set", s)]


def main():
    if len(sys.argv) >= 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0)
    if len(sys.argv) < 3 or sys.argv[1] not in ("run", "check"):
        fail("usage: half_size_particles.py run|check CASE.toml [arguments ...]")
    subcommand, case = sys.argv[1], sys.argv[2]
    if not os.path.isfile(case):
        fail(f"{case}: no such case file")
    binary = shutil.which(os.environ.get("OREBREAK", str(ROOT / "build" / "release" / "src" / "orebreak")))
    if binary is None:
        fail("no orebreak binary: build it (cmake --build --preset release) or name it in $OREBREAK")
    command = [binary, subcommand, case] + overrides(case) + sys.argv[3:]
    print(shlex.join(command), flush=True)
    os.execv(binary, command)


if __name__ == "__main__":
    main()
