#pragma once
// Writers for the impact scenario: summary.json and the force/overlap time series.
#include "scenario/impact.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace ob {

nlohmann::json impact_summary_json(const ImpactResult& r);
std::string impact_series_csv(const ImpactResult& r);

}  // namespace ob
