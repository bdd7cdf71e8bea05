// libFuzzer target: the case-file and specimen-file readers (TOML -> CaseSpec / SpecimenCase), with
// --set overrides, and the resolved-case writer. The input is TOML text; leading lines "#set key=value"
// (TOML comments, so seeds stay valid cases) are applied as --set overrides first.
// The contract under test: any input either reads or fails with InputError (exit code 2 in the CLI).
// Any other exception escapes and libFuzzer reports it (the CLI would say "internal error", exit 1);
// sanitizer findings abort. A case that reads must also have a resolved table that reads again.
#include "core/error.hpp"
#include "integrate/time_step.hpp"
#include "io/case_config.hpp"
#include "io/config_reader.hpp"
#include "io/specimen_config.hpp"
#include "physics/material.hpp"
#include "scenario/impact.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

void resolved_reads_again(const ob::CaseSpec& spec) {
    // The drop weight's step is chosen per test, after the build.
    if (!std::holds_alternative<ob::ImpactCase>(spec.scenario)) return;
    const ob::MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const ob::TimeStepReport report = ob::impact_time_step(spec, mt);
    double dt = 0.0;
    try {
        dt = ob::choose_time_step(spec.time.dt, spec.time.force_dt, report);
    } catch (const std::domain_error&) {  // a requested step above the stable one: InputError in the CLI
        return;
    }
    std::ostringstream text;
    text << ob::resolved_case_table(spec, report, dt) << "\n";
    try {
        ob::read_case(ob::parse_toml_text(text.str(), "config.resolved.toml"), "config.resolved.toml");
    } catch (const ob::InputError& e) {
        std::fprintf(stderr, "the resolved case does not read again: %s\n%s\n", e.what(), text.str().c_str());
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> overrides;
    for (std::size_t pos = 0; text.compare(pos, 5, "#set ") == 0;) {
        const std::size_t end = text.find('\n', pos);
        overrides.push_back(
            text.substr(pos + 5, end == std::string::npos ? std::string::npos : end - pos - 5));
        if (end == std::string::npos) break;
        pos = end + 1;
    }
    try {
        toml::table root = ob::parse_toml_text(text, "fuzz.toml");
        auto keys = std::make_shared<std::set<std::string>>();
        for (const std::string& o : overrides) keys->insert(ob::apply_override(root, o));
        try {
            resolved_reads_again(ob::read_case(root, "fuzz.toml", keys));
        } catch (const ob::InputError&) {
        }
        try {
            ob::read_specimen_case(root, "fuzz.toml", keys);
        } catch (const ob::InputError&) {
        }
    } catch (const ob::InputError&) {
    }
    return 0;
}
