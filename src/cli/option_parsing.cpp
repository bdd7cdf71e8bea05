#include "cli/option_parsing.hpp"

#include "core/error.hpp"

#include <charconv>
#include <cmath>

namespace ob {

namespace {

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (const char c : text) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

double number(const std::string& entry, const std::string& text, const std::string& option) {
    const std::string e = trim(entry);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(e.data(), e.data() + e.size(), v);
    if (e.empty() || ec != std::errc() || ptr != e.data() + e.size() || !std::isfinite(v))
        throw InputError("", 0, option, "\"" + text + "\": \"" + e + "\" is not a number");
    return v;
}

}  // namespace

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
    if (trim(text).empty()) throw InputError("", 0, option, "empty list");
    std::vector<double> out;
    for (const std::string& e : split(text, ',')) out.push_back(number(e, text, option));
    return out;
}

GridSpec parse_grid(const std::string& text, const std::string& option) {
    const std::vector<std::string> parts = split(text, ':');
    if (parts.size() != 3) throw InputError("", 0, option, "\"" + text + "\": expected FIRST:LAST:STEP (mm)");
    GridSpec g{number(parts[0], text, option), number(parts[1], text, option),
               number(parts[2], text, option)};
    if (!(g.first > 0.0) || !(g.step > 0.0) || g.last < g.first)
        throw InputError("", 0, option, "\"" + text + "\": needs 0 < FIRST <= LAST and STEP > 0");
    return g;
}

std::vector<std::pair<double, double>> parse_pairs(const std::string& text, const std::string& option) {
    if (trim(text).empty()) throw InputError("", 0, option, "empty list");
    std::vector<std::pair<double, double>> out;
    for (const std::string& e : split(text, ',')) {
        const std::vector<std::string> xy = split(e, ':');
        if (xy.size() != 2)
            throw InputError("", 0, option, "\"" + text + "\": \"" + trim(e) + "\" is not of the form X:Y");
        out.emplace_back(number(xy[0], text, option), number(xy[1], text, option));
    }
    return out;
}

}  // namespace ob
