#include "cli/command_specimen.hpp"

#include "analysis/specimen_stats.hpp"
#include "core/error.hpp"
#include "io/run_directory.hpp"
#include "io/specimen_config.hpp"
#include "io/specimen_io.hpp"
#include "scenario/specimen_build.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <filesystem>
#include <ostream>

namespace ob {

CLI::App* add_specimen_command(CLI::App& app, SpecimenOptions& o) {
    o.threads = omp_get_num_procs();
    CLI::App* c =
        app.add_subcommand("specimen", "Build a bonded ore specimen (dense random packing + bonds)");
    c->add_option("spec", o.spec_file, "Specimen file (TOML)")->required();
    c->add_option("--out", o.out_dir,
                  "Output directory (default: out/<spec name>); refused if it holds a previous build's files")
        ->type_name("DIR");
    c->add_flag("--overwrite", o.overwrite, "Replace a previous build's files in the output directory");
    c->add_option("--threads", o.threads,
                  "OpenMP threads (default: all processors; the specimen does not depend on it)")
        ->check(CLI::Range(1, 1024));
    c->add_option("--set", o.overrides, "Override a value: key.path=value (repeatable)");
    return c;
}

namespace {

int build_and_write(const SpecimenOptions& o, const SpecimenCase& c, const std::filesystem::path& dir,
                    std::ostream& out) {
    const MaterialTable mt(c.materials, c.material_pairs, NormalDamping::no_tension);
    const CheckedSpecimen built =
        build_checked_specimen(o.spec_file, c.specimen, c.types, mt, c.bonds.rules, o.threads);
    const Specimen& s = built.specimen;
    const SpecimenStats& st = built.stats;
    const double seconds = built.seconds;
    std::vector<std::string> names;
    for (const auto& m : c.materials) names.push_back(m.name);
    write_specimen(dir, s, st, c.types, names, seconds);
    out << fmt::format(
        "specimen {}: {} particles, fill fraction {:.4f}, {} bonds (coordination {:.2f}), mass {:.5g} kg\n",
        o.spec_file, st.particles, st.solid_volume / s.envelope.volume(), st.bonds, st.coordination_number,
        st.mass);
    out << fmt::format(
        "  overlap max {:.2e} mean {:.2e} of the smaller radius; fabric eigenvalues {:.3f} {:.3f} {:.3f}\n",
        st.max_overlap_ratio, st.mean_overlap_ratio, st.fabric_eigenvalues[0], st.fabric_eigenvalues[1],
        st.fabric_eigenvalues[2]);
    out << fmt::format("  built in {:.2f} s ({} relaxation sweeps); written to {}/\n", seconds,
                       s.packing.sweeps, dir.string());
    return 0;
}

}  // namespace

int run_specimen_command(const SpecimenOptions& o, std::ostream& out) {
    const SpecimenCase c = load_specimen_case(o.spec_file, o.overrides);
    const std::filesystem::path dir =
        o.out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(o.spec_file).stem()
                          : std::filesystem::path(o.out_dir);
    RunDirectory run_dir(dir, "specimen", o.spec_file, o.overwrite,
                         {"specimen.json", "particles.csv", "bonds.csv", "specimen.vtu"});
    return run_dir.run([&] { return build_and_write(o, c, dir, out); });
}

}  // namespace ob
