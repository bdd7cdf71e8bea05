#include "io/breakage_json.hpp"

namespace ob {

namespace {

nlohmann::json response_json(const BreakageResponse& r) {
    nlohmann::json j = nlohmann::json::object();
    nlohmann::json p = nlohmann::json::array();
    for (const T10Point& t : r.points) p.push_back({{"ecs_kwh_t", t.ecs}, {"t10_pct", t.t10}});
    j["points"] = p;
    if (!r.fit) {
        j["note"] = r.note;
        return j;
    }
    const AbFit& f = *r.fit;
    j["A"] = f.A;
    j["b"] = f.b;
    j["Ab"] = f.Ab;
    j["A_at_bound"] = f.A_at_bound;
    j["se_A"] = f.se_A ? nlohmann::json(*f.se_A) : nlohmann::json(nullptr);
    j["se_b"] = f.se_b;
    j["se_Ab"] = f.se_Ab;
    return j;
}

}  // namespace

nlohmann::json breakage_comparison_json(const BreakageComparison& c) {
    return {{"original_size_mm", c.original_size * 1e3},
            {"simulated", response_json(c.simulated)},
            {"measured", response_json(c.measured)}};
}

}  // namespace ob
