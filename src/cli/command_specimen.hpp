#pragma once
// `orebreak specimen SPEC.toml --out DIR`: build a bonded specimen and write it (docs/specimen_format.md).
#include <CLI/CLI.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace ob {

struct SpecimenOptions {
    std::string spec_file;
    std::string out_dir;
    std::vector<std::string> overrides;
    int threads = 1;
    bool overwrite = false;  ///< replace a previous build's files in out_dir
};

CLI::App* add_specimen_command(CLI::App& app, SpecimenOptions& options);
int run_specimen_command(const SpecimenOptions& options, std::ostream& out);

}  // namespace ob
