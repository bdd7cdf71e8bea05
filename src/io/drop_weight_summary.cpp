#include "io/drop_weight_summary.hpp"

#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace ob {

namespace {

const nlohmann::json& member(const nlohmann::json& j, const std::string& key, const std::string& path,
                             const std::string& file) {
    if (!j.is_object() || !j.contains(key)) throw InputError(file, 0, path + key, "missing");
    return j.at(key);
}

double number(const nlohmann::json& j, const std::string& key, const std::string& path,
              const std::string& file) {
    const nlohmann::json& v = member(j, key, path, file);
    if (!v.is_number()) throw InputError(file, 0, path + key, "must be a number, got " + v.dump());
    return v.get<double>();
}

std::optional<double> optional_number(const nlohmann::json& j, const std::string& key,
                                      const std::string& path, const std::string& file) {
    const nlohmann::json& v = member(j, key, path, file);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) throw InputError(file, 0, path + key, "must be a number or null, got " + v.dump());
    return v.get<double>();
}

}  // namespace

std::vector<SimulatedBreakage> parse_drop_weight_summary(const std::string& text, const std::string& file) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(file, 0, "", std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object() || j.value("scenario", std::string()) != "drop_weight")
        throw InputError(file, 0, "scenario",
                         "not the summary of a drop_weight run (scenario = \"drop_weight\")");
    const nlohmann::json& tests = member(j, "tests", "", file);
    if (!tests.is_array() || tests.empty()) throw InputError(file, 0, "tests", "must be a non-empty array");
    std::vector<SimulatedBreakage> out;
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const std::string at = "tests[" + std::to_string(i) + "].";
        const nlohmann::json& t = tests[i];
        SimulatedBreakage s;
        const nlohmann::json& label = member(t, "label", at, file);
        s.label = label.is_string() ? label.get<std::string>() : label.dump();
        s.original_size_mm = number(t, "original_size_mm", at, file);
        const nlohmann::json& family = member(t, "t_family", at, file);
        const std::string fam = at + "t_family.";
        s.t.t2 = optional_number(family, "t2", fam, file);
        s.t.t4 = optional_number(family, "t4", fam, file);
        s.t.t10 = optional_number(t, "t10", at, file);
        s.t.t25 = optional_number(family, "t25", fam, file);
        s.t.t50 = optional_number(family, "t50", fam, file);
        s.t.t75 = optional_number(family, "t75", fam, file);
        const nlohmann::json& reps = member(t, "replicates", at, file);
        if (!reps.is_array() || reps.empty())
            throw InputError(file, 0, at + "replicates", "must be a non-empty array");
        for (std::size_t r = 0; r < reps.size(); ++r)
            s.ecs_kwh_t +=
                number(reps[r], "specific_energy_kwh_t", at + "replicates[" + std::to_string(r) + "].", file);
        s.replicates = reps.size();
        s.ecs_kwh_t /= static_cast<double>(reps.size());
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<SimulatedBreakage> read_drop_weight_summary(const std::string& path) {
    std::filesystem::path p(path);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) p /= "summary.json";
    std::ifstream in(p);
    if (!in) throw InputError(p.string(), 0, "", "cannot read the file");
    std::stringstream s;
    s << in.rdbuf();
    return parse_drop_weight_summary(s.str(), p.string());
}

}  // namespace ob
