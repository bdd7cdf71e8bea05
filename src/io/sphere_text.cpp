#include "io/sphere_text.hpp"

#include "core/error.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <unordered_map>

namespace ob {

namespace {

/// Splits a line (comment stripped) into fields separated by blanks, tabs or commas.
std::vector<std::string_view> fields(std::string_view line) {
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> out;
    std::size_t k = 0;
    auto sep = [](char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r'; };
    while (k < line.size()) {
        while (k < line.size() && sep(line[k])) ++k;
        const std::size_t start = k;
        while (k < line.size() && !sep(line[k])) ++k;
        if (k > start) out.push_back(line.substr(start, k - start));
    }
    return out;
}

template <class F>
void for_each_line(const std::string& file, F&& f) {
    std::ifstream in(file);
    if (!in) throw InputError(file, 0, "", "cannot open the file");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const auto parts = fields(line);
        if (!parts.empty()) f(parts, number);
    }
    if (in.bad()) throw InputError(file, number, "", "read error");
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

}  // namespace

std::vector<SphereLine> read_sphere_text(const std::string& file) {
    std::vector<SphereLine> out;
    for_each_line(file, [&](const std::vector<std::string_view>& p, int line) {
        if (p.size() != 4)
            throw InputError(
                file, line, "",
                "expected 4 numbers `x y z r` (metres), found " + std::to_string(p.size()) + " fields");
        double v[4];
        for (int c = 0; c < 4; ++c) {
            const char* end = p[c].data() + p[c].size();
            const auto res = std::from_chars(p[c].data(), end, v[c]);
            if (res.ec != std::errc() || res.ptr != end || !std::isfinite(v[c]))
                throw InputError(
                    file, line, "",
                    "field " + std::to_string(c + 1) + " (" + quoted(p[c]) + ") is not a finite number");
        }
        if (!(v[3] > 0.0))
            throw InputError(file, line, "", "the radius must be positive, got " + quoted(p[3]));
        out.push_back(SphereLine{Vec3(v[0], v[1], v[2]), v[3], line});
    });
    if (out.empty()) throw InputError(file, 0, "", "no spheres (expected lines `x y z r`)");
    return out;
}

std::vector<BondLine> read_bond_text(const std::string& file, std::size_t spheres) {
    std::vector<BondLine> out;
    std::unordered_map<std::uint64_t, int> seen;  // ordered pair -> line
    for_each_line(file, [&](const std::vector<std::string_view>& p, int line) {
        if (p.size() != 2)
            throw InputError(
                file, line, "",
                "expected 2 sphere indices `i j`, found " + std::to_string(p.size()) + " fields");
        std::uint64_t v[2];
        for (int c = 0; c < 2; ++c) {
            const char* end = p[c].data() + p[c].size();
            const auto res = std::from_chars(p[c].data(), end, v[c]);
            if (res.ec != std::errc() || res.ptr != end)
                throw InputError(file, line, "",
                                 "field " + std::to_string(c + 1) + " (" + quoted(p[c]) +
                                     ") is not a non-negative integer");
            if (v[c] >= spheres)
                throw InputError(file, line, "",
                                 "sphere index " + std::to_string(v[c]) + " is out of range (the " +
                                     "packing has " + std::to_string(spheres) + " spheres, indices from 0)");
        }
        if (v[0] == v[1]) throw InputError(file, line, "", "a bond needs two different spheres");
        const std::uint64_t key = (std::min(v[0], v[1]) << 32) | std::max(v[0], v[1]);
        const auto [it, fresh] = seen.emplace(key, line);
        if (!fresh)
            throw InputError(file, line, "",
                             "the bond " + std::to_string(v[0]) + " - " + std::to_string(v[1]) +
                                 " is listed twice (first on line " + std::to_string(it->second) + ")");
        out.push_back(BondLine{static_cast<std::uint32_t>(v[0]), static_cast<std::uint32_t>(v[1]), line});
    });
    return out;
}

}  // namespace ob
