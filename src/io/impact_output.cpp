#include "io/impact_output.hpp"

#include <fmt/format.h>

namespace ob {

namespace {
nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
}  // namespace

nlohmann::json impact_summary_json(const ImpactResult& r) {
    nlohmann::json j;
    j["scenario"] = "impact";
    j["contact_duration_s"] = r.contact_duration;
    j["max_overlap_m"] = r.max_overlap;
    j["max_normal_force_n"] = r.max_normal_force;
    j["restitution_normal"] = r.restitution_normal;
    j["rebound_velocity_m_s"] = vec(r.rebound_velocity);
    j["rebound_angular_velocity_rad_s"] = vec(r.rebound_angular_velocity);
    j["target_rebound_velocity_m_s"] = vec(r.target_rebound_velocity);
    j["target_rebound_angular_velocity_rad_s"] = vec(r.target_rebound_angular_velocity);
    j["separated"] = r.separated;
    j["steps"] = r.steps;
    j["dt_s"] = r.dt;
    j["hertz_elastic_theory"] = {{"applies", r.elastic},
                                 {"max_overlap_m", r.hertz.max_overlap},
                                 {"max_normal_force_n", r.hertz.max_normal_force},
                                 {"contact_duration_s", r.hertz.contact_duration}};
    return j;
}

std::string impact_series_csv(const ImpactResult& r) {
    std::string out = "time_s,overlap_m,normal_force_n,tangential_force_n\n";
    for (const auto& s : r.series)
        out += fmt::format("{:.9e},{:.9e},{:.9e},{:.9e}\n", s.time, s.overlap, s.normal_force,
                           s.tangential_force);
    return out;
}

}  // namespace ob
