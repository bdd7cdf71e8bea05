#include "runner/timing_report.hpp"

#include <fmt/format.h>

namespace ob {

nlohmann::json timing_json(const StepTiming& t) {
    nlohmann::json threads = nlohmann::json::array();
    for (std::size_t k = 0; k < t.parts.size(); ++k)
        threads.push_back({{"first_pass_s", t.parts[k].first_pass},
                           {"pairs_bonds_s", t.parts[k].pairs_bonds},
                           {"gather_s", t.parts[k].gather},
                           {"waiting_s", t.waiting(k)}});
    return {{"steps", t.steps},
            {"wall_s", t.wall},
            {"teams_s", t.teams},
            {"neighbor_builds", t.neighbor_builds},
            {"neighbor_build_s", t.neighbor_build},
            {"other_s", t.other()},
            {"threads", threads}};
}

std::string timing_table(const StepTiming& t) {
    if (t.steps == 0 || !(t.wall > 0.0)) return {};
    const double pct = 100.0 / t.wall;
    std::string s = fmt::format("timing: {} steps, {:.3f} s in step()\n", t.steps, t.wall);
    s += fmt::format("  {:<8} {:>17} {:>17} {:>17} {:>17}\n", "thread", "first pass", "pairs+bonds", "gather",
                     "waiting");
    auto cell = [&](double x) { return fmt::format("{:>8.3f} s {:>4.1f} %", x, x * pct); };
    for (std::size_t k = 0; k < t.parts.size(); ++k) {
        const StepTiming::Part& p = t.parts[k];
        s += fmt::format("  {:<8} {} {} {} {}\n", k, cell(p.first_pass), cell(p.pairs_bonds), cell(p.gather),
                         cell(t.waiting(k)));
    }
    s += fmt::format("  neighbour list: {} builds, {}\n", t.neighbor_builds, cell(t.neighbor_build));
    s += fmt::format("  other (serial step code, loads, damping): {}\n", cell(t.other()));
    return s;
}

}  // namespace ob
