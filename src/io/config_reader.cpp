#include "io/config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <filesystem>
#include <sstream>

namespace ob {

bool Range::contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
}

std::string Range::describe() const {
    std::ostringstream s;
    s.precision(10);
    const bool lo_inf = std::isinf(lo);
    const bool hi_inf = std::isinf(hi);
    if (lo == 0.0 && hi_inf) return lo_open ? "a positive number" : "a number >= 0";
    if (lo_inf && hi_inf) return "a finite number";
    s << "a number in " << (lo_open ? "(" : "[") << lo << ", ";
    if (hi_inf)
        s << "inf)";
    else
        s << hi << (hi_open ? ")" : "]");
    return s.str();
}

ConfigReader::ConfigReader(const toml::table& table, std::string path, std::string file,
                           std::shared_ptr<const std::set<std::string>> overridden)
    : m_table(&table), m_path(std::move(path)), m_file(std::move(file)), m_overridden(std::move(overridden)) {
}

std::string ConfigReader::full(std::string_view key) const {
    return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
}

int ConfigReader::line() const { return static_cast<int>(m_table->source().begin.line); }

void ConfigReader::fail(std::string_view key, const std::string& message) const {
    const toml::node* node = m_table->get(key);
    if (m_overridden && m_overridden->count(full(key))) throw InputError("--set", 0, full(key), message);
    const int line_no = node ? static_cast<int>(node->source().begin.line) : line();
    throw InputError(m_file, line_no, full(key), message);
}

bool ConfigReader::has(std::string_view key) const { return m_table->contains(key); }

bool ConfigReader::is_string(std::string_view key) const {
    const toml::node* n = m_table->get(key);
    return n && n->is_string();
}

bool ConfigReader::is_array(std::string_view key) const {
    const toml::node* n = m_table->get(key);
    return n && n->is_array();
}

int ConfigReader::line_of(std::string_view key) const {
    const toml::node* n = m_table->get(key);
    return n ? static_cast<int>(n->source().begin.line) : line();
}

const toml::node* ConfigReader::get(std::string_view key) {
    m_taken.insert(std::string(key));
    return m_table->get(key);
}

namespace {
const char* type_name(const toml::node& n) {
    switch (n.type()) {
        case toml::node_type::table:
            return "a table";
        case toml::node_type::array:
            return "an array";
        case toml::node_type::string:
            return "a string";
        case toml::node_type::integer:
            return "an integer";
        case toml::node_type::floating_point:
            return "a number";
        case toml::node_type::boolean:
            return "a boolean";
        default:
            return "a date/time";
    }
}
}  // namespace

double ConfigReader::as_number(std::string_view key, const toml::node& node, Range range) const {
    double v = 0.0;
    if (auto i = node.as_integer())
        v = static_cast<double>(i->get());
    else if (auto f = node.as_floating_point())
        v = f->get();
    else
        fail(key, std::string("expected a number, got ") + type_name(node));
    if (!std::isfinite(v)) fail(key, "expected a finite number, got " + std::to_string(v));
    if (!range.contains(v)) {
        std::ostringstream s;
        s.precision(10);
        s << "must be " << range.describe() << ", got " << v;
        fail(key, s.str());
    }
    return v;
}

double ConfigReader::number(std::string_view key, Range range) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required number is missing");
    return as_number(key, *n, range);
}

double ConfigReader::number_or(std::string_view key, double fallback, Range range) {
    const toml::node* n = get(key);
    return n ? as_number(key, *n, range) : fallback;
}

std::optional<double> ConfigReader::optional_number(std::string_view key, Range range) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    return as_number(key, *n, range);
}

std::int64_t ConfigReader::integer(std::string_view key, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required integer is missing");
    auto i = n->as_integer();
    if (!i) fail(key, std::string("expected an integer, got ") + type_name(*n));
    if (i->get() < lo || i->get() > hi)
        fail(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                      std::to_string(i->get()));
    return i->get();
}

std::int64_t ConfigReader::integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo,
                                      std::int64_t hi) {
    return has(key) ? integer(key, lo, hi) : (accept(key), fallback);
}

bool ConfigReader::boolean_or(std::string_view key, bool fallback) {
    const toml::node* n = get(key);
    if (!n) return fallback;
    auto b = n->as_boolean();
    if (!b) fail(key, std::string("expected true or false, got ") + type_name(*n));
    return b->get();
}

std::string ConfigReader::string(std::string_view key) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required string is missing");
    auto s = n->as_string();
    if (!s) fail(key, std::string("expected a string, got ") + type_name(*n));
    return s->get();
}

std::string ConfigReader::string_or(std::string_view key, std::string fallback) {
    return has(key) ? string(key) : (accept(key), fallback);
}

std::string ConfigReader::choice(std::string_view key, const std::vector<std::string>& choices) {
    std::string v = string(key);
    for (const auto& c : choices)
        if (c == v) return v;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
    fail(key, "\"" + v + "\" is not one of " + list);
}

std::string ConfigReader::choice_or(std::string_view key, const std::vector<std::string>& choices,
                                    std::string fallback) {
    return has(key) ? choice(key, choices) : (accept(key), fallback);
}

std::vector<double> ConfigReader::numbers(std::string_view key, Range range) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required array of numbers is missing");
    auto a = n->as_array();
    if (!a) fail(key, std::string("expected an array of numbers, got ") + type_name(*n));
    std::vector<double> out;
    for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::node& e = *a->get(k);
        if (!e.is_number())
            fail(key, "element " + std::to_string(k) + ": expected a number, got " + type_name(e));
        double v = e.is_integer() ? static_cast<double>(e.as_integer()->get()) : e.as_floating_point()->get();
        if (!std::isfinite(v) || !range.contains(v)) {
            std::ostringstream s;
            s.precision(10);
            s << "element " << k << " must be " << range.describe() << ", got " << v;
            fail(key, s.str());
        }
        out.push_back(v);
    }
    return out;
}

std::vector<std::string> ConfigReader::strings(std::string_view key) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required array of strings is missing");
    auto a = n->as_array();
    if (!a) fail(key, std::string("expected an array of strings, got ") + type_name(*n));
    std::vector<std::string> out;
    for (std::size_t k = 0; k < a->size(); ++k) {
        auto s = a->get(k)->as_string();
        if (!s) fail(key, "element " + std::to_string(k) + ": expected a string");
        out.push_back(s->get());
    }
    return out;
}

Vec3 ConfigReader::vec3(std::string_view key, Range range) {
    std::vector<double> v = numbers(key, range);
    if (v.size() != 3) fail(key, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
    return {v[0], v[1], v[2]};
}

Vec3 ConfigReader::vec3_or(std::string_view key, const Vec3& fallback, Range range) {
    return has(key) ? vec3(key, range) : (accept(key), fallback);
}

ConfigReader ConfigReader::table(std::string_view key) {
    const toml::node* n = get(key);
    if (!n) fail(key, "required table [" + full(key) + "] is missing");
    auto t = n->as_table();
    if (!t) fail(key, std::string("expected a table, got ") + type_name(*n));
    return ConfigReader(*t, full(key), m_file, m_overridden);
}

ConfigReader ConfigReader::table_or_empty(std::string_view key) {
    static const toml::table empty;
    if (!has(key)) {
        accept(key);
        return ConfigReader(empty, full(key), m_file, m_overridden);
    }
    return table(key);
}

std::vector<ConfigReader> ConfigReader::tables(std::string_view key) {
    const toml::node* n = get(key);
    std::vector<ConfigReader> out;
    if (!n) return out;
    auto a = n->as_array();
    if (!a) fail(key, std::string("expected an array of tables [[") + full(key) + "]], got " + type_name(*n));
    for (std::size_t k = 0; k < a->size(); ++k) {
        auto t = a->get(k)->as_table();
        if (!t) fail(key, "element " + std::to_string(k) + ": expected a table");
        out.emplace_back(*t, full(key) + "[" + std::to_string(k) + "]", m_file, m_overridden);
    }
    return out;
}

void ConfigReader::finish() const {
    for (auto&& [k, v] : *m_table) {
        const std::string key(k.str());
        if (m_taken.count(key)) continue;
        std::string valid;
        for (const auto& t : m_taken) valid += (valid.empty() ? "" : ", ") + t;
        if (valid.empty()) valid = "(none)";
        const int line_no = static_cast<int>(v.source().begin.line);
        const bool from_set = m_overridden && m_overridden->count(full(key));
        throw InputError(from_set ? "--set" : m_file, from_set ? 0 : line_no, full(key),
                         "unknown key; valid keys here: " + valid);
    }
}

toml::table parse_toml_file(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file, 0, "", "cannot open the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(file, 0, "", "cannot read the file");
    return parse_toml_text(ss.str(), file);
}

toml::table parse_toml_text(const std::string& text, const std::string& file) {
    if (const auto nul = text.find('\0'); nul != std::string::npos) {
        const int line = 1 + static_cast<int>(std::count(
                                 text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
        throw InputError(file, line, "", "not a text file (contains NUL bytes)");
    }
    try {
        return toml::parse(text, file);
    } catch (const toml::parse_error& e) {
        throw InputError(file, std::max(1, static_cast<int>(e.source().begin.line)), "",
                         "TOML syntax error at column " + std::to_string(e.source().begin.column) + ": " +
                             std::string(e.description()));
    }
}

std::string apply_override(toml::table& root, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError("--set", 0, assignment, "expected key.path=value");
    const std::string path = assignment.substr(0, eq);
    const std::string value = assignment.substr(eq + 1);

    // The value as TOML, else as a plain string.
    // One value only: "1\nx = 2" parses as TOML but would silently drop the rest, so it is refused.
    if (value.find_first_of("\r\n") != std::string::npos)
        throw InputError("--set", 0, path, "the value must be on one line");
    if (value.find('\0') != std::string::npos)
        throw InputError("--set", 0, path, "the value contains a NUL byte");
    toml::table holder;
    try {
        holder = toml::parse("v = " + value, std::string_view("--set"));
    } catch (const toml::parse_error&) {
        std::ostringstream quoted;
        quoted << toml::value<std::string>(value);
        try {
            holder = toml::parse("v = " + quoted.str(), std::string_view("--set"));
        } catch (const toml::parse_error& e) {
            throw InputError("--set", 0, path, "cannot read the value: " + std::string(e.description()));
        }
    }
    if (holder.size() != 1 || !holder.contains("v"))
        throw InputError("--set", 0, path, "expected one value after '='");

    std::vector<std::string> parts;
    std::string part;
    std::istringstream ps(path);
    while (std::getline(ps, part, '.')) {
        if (part.empty()) throw InputError("--set", 0, path, "empty part in the key path");
        parts.push_back(part);
    }
    toml::node* cur = &root;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        const std::string& p = parts[k];
        if (auto t = cur->as_table()) {
            if (!t->contains(p)) t->insert(p, toml::table{});
            cur = t->get(p);
        } else if (auto a = cur->as_array()) {
            // An element by index, or the table element whose `name` is the part
            // (materials.gold_ore.friction).
            toml::node* found = nullptr;
            const bool numeric =
                !p.empty() && p.size() < 10 && p.find_first_not_of("0123456789") == std::string::npos;
            if (numeric) {
                const std::size_t idx = std::stoul(p);
                if (idx >= a->size())
                    throw InputError("--set", 0, path, "array index " + p + " is out of range");
                found = a->get(idx);
            } else {
                for (toml::node& e : *a)
                    if (auto et = e.as_table();
                        et && et->get_as<std::string>("name") && et->get_as<std::string>("name")->get() == p)
                        found = &e;
                if (!found)
                    throw InputError("--set", 0, path,
                                     "'" + p + "' is neither an array index nor the name of an element");
            }
            cur = found;
        } else {
            throw InputError("--set", 0, path, "'" + p + "' is not a table");
        }
    }
    auto t = cur->as_table();
    if (!t) throw InputError("--set", 0, path, "the parent of the last key is not a table");
    holder.get("v")->visit([&](auto& value_node) { t->insert_or_assign(parts.back(), value_node); });
    std::string key;
    for (const auto& p : parts) {
        const bool index = !p.empty() && p.find_first_not_of("0123456789") == std::string::npos;
        key += index ? "[" + p + "]" : (key.empty() ? p : "." + p);
    }
    return key;
}

std::string resolve_relative_to(const std::string& file, const std::string& path) {
    const std::filesystem::path p = path;
    if (p.is_absolute()) return p.string();
    const std::filesystem::path base = std::filesystem::path(file).parent_path();
    return ((base.empty() ? std::filesystem::path(".") : base) / p).lexically_normal().string();
}

bool is_existing_file(const std::filesystem::path& path) noexcept {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}

}  // namespace ob
