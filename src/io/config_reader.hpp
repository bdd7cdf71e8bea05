#pragma once
// A thin typed reader over one TOML table. Every value a parser takes is checked for type and range
// and recorded; finish() rejects any key that was not taken, listing the valid ones. Errors are
// InputError with the file, line and full dotted key.
#include "core/error.hpp"
#include "core/types.hpp"
#include "io/name_table.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace ob {

/// Allowed range of a number. Bounds are inclusive unless marked open.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false;
    bool hi_open = false;

    static Range any() { return {}; }
    static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
    static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
    static Range closed(double a, double b) { return {a, b, false, false}; }
    static Range open(double a, double b) { return {a, b, true, true}; }
    static Range open_closed(double a, double b) { return {a, b, true, false}; }
    bool contains(double v) const;
    std::string describe() const;
};

class ConfigReader {
public:
    /// `overridden` lists the full keys set with --set (messages then name "--set", not the file).
    ConfigReader(const toml::table& table, std::string path, std::string file,
                 std::shared_ptr<const std::set<std::string>> overridden = nullptr);

    bool has(std::string_view key) const;
    bool is_string(std::string_view key) const;
    bool is_array(std::string_view key) const;
    /// Source line of a key (or of this table if the key is absent).
    int line_of(std::string_view key) const;

    double number(std::string_view key, Range range = Range::any());
    double number_or(std::string_view key, double fallback, Range range = Range::any());
    std::optional<double> optional_number(std::string_view key, Range range = Range::any());
    std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi);
    std::int64_t integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
    bool boolean_or(std::string_view key, bool fallback);
    std::string string(std::string_view key);
    std::string string_or(std::string_view key, std::string fallback);
    /// A string that must be one of `choices`.
    std::string choice(std::string_view key, const std::vector<std::string>& choices);
    std::string choice_or(std::string_view key, const std::vector<std::string>& choices,
                          std::string fallback);
    /// A string that must be one of the table's names (io/config_names.hpp): its value. Any other string
    /// is an error at the key that lists the names.
    template <class E, std::size_t N>
    E choice(std::string_view key, const NameTable<E, N>& names) {
        const std::string v = string(key);
        if (const std::optional<E> e = value_of(names, v)) return *e;
        fail(key, "\"" + v + "\" is not one of " + quoted_names(names));
    }
    template <class E, std::size_t N>
    E choice_or(std::string_view key, const NameTable<E, N>& names, E fallback) {
        return has(key) ? choice(key, names) : (accept(key), fallback);
    }
    Vec3 vec3(std::string_view key, Range range = Range::any());
    Vec3 vec3_or(std::string_view key, const Vec3& fallback, Range range = Range::any());
    std::vector<double> numbers(std::string_view key, Range range = Range::any());
    std::vector<std::string> strings(std::string_view key);

    /// A sub-table (required, or empty if absent with table_or_empty).
    ConfigReader table(std::string_view key);
    ConfigReader table_or_empty(std::string_view key);
    /// An array of tables ([[key]]); empty if absent.
    std::vector<ConfigReader> tables(std::string_view key);

    /// Marks a key as known without reading it (e.g. handled elsewhere).
    void accept(std::string_view key) { m_taken.insert(std::string(key)); }

    /// Rejects unknown keys: call after all values have been read.
    void finish() const;

    /// An InputError for `key` at its line (or the table's line if absent).
    [[noreturn]] void fail(std::string_view key, const std::string& message) const;

    const std::string& path() const { return m_path; }
    const std::string& file() const { return m_file; }
    int line() const;

private:
    const toml::node* get(std::string_view key);
    std::string full(std::string_view key) const;
    double as_number(std::string_view key, const toml::node& node, Range range) const;

    const toml::table* m_table;
    std::string m_path;
    std::string m_file;
    std::set<std::string> m_taken;
    std::shared_ptr<const std::set<std::string>> m_overridden;
};

/// Parses a TOML file into a table. Syntax errors become InputError with line and column; a missing
/// or unreadable file is InputError too (it is the user's input).
toml::table parse_toml_file(const std::string& file);
/// The same for text already in memory; `file` names it in messages.
toml::table parse_toml_text(const std::string& text, const std::string& file);

/// Applies one "--set dotted.key=value" override. The value is read as a TOML value; if it is not
/// valid TOML it is taken as a string. Numeric path parts index arrays of tables.
/// Returns the key in the form messages use ("materials[0].restitution").
std::string apply_override(toml::table& root, const std::string& assignment);

/// `path` as given in `file`: absolute paths stay, relative ones are taken from the file's directory.
std::string resolve_relative_to(const std::string& file, const std::string& path);

/// True when `path` names a regular file. Never throws: a name the file system rejects (too long,
/// invalid) is simply not a file, so the caller reports it as the user's input error.
bool is_existing_file(const std::filesystem::path& path) noexcept;

}  // namespace ob
