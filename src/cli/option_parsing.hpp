#pragma once
// Parsing the list-valued command-line options of select-sizes and fit-ab (strings end here). Errors are
// InputError naming the option, e.g. "input: --sieves: \"6.7,x\": \"x\" is not a number".
#include <string>
#include <utility>
#include <vector>

namespace ob {

/// "6.7,9.5,13.2" -> {6.7, 9.5, 13.2}; every entry a finite number (spaces around entries allowed).
std::vector<double> parse_number_list(const std::string& text, const std::string& option);

/// "0.5:5:0.5" -> {first, last, step}.
struct GridSpec {
    double first = 0.0, last = 0.0, step = 0.0;
};
GridSpec parse_grid(const std::string& text, const std::string& option);

/// "0.1:5.1,0.25:11.7" -> {{0.1, 5.1}, {0.25, 11.7}}.
std::vector<std::pair<double, double>> parse_pairs(const std::string& text, const std::string& option);

}  // namespace ob
