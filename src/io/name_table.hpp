#pragma once
// A name-value table of an enum (its config names) and the three things done with one: a name's value, a
// value's name, and the list of names for messages. The tables themselves are in io/config_names.hpp.
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace ob {

/// An enum's config names, in the order messages list them.
template <class E, std::size_t N>
using NameTable = std::array<std::pair<std::string_view, E>, N>;

/// The value named `name`; nullopt if the table has no such name.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const NameTable<E, N>& table, std::string_view name) {
    for (const auto& [n, v] : table)
        if (n == name) return v;
    return std::nullopt;
}

/// The config name of `value`. A value missing from its table is a programming error (std::logic_error).
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E value) {
    for (const auto& [n, v] : table)
        if (v == value) return n;
    throw std::logic_error("an enum value without a config name");
}

/// The table's names, quoted and comma-separated ("a", "b", "c"), for messages.
template <class E, std::size_t N>
std::string quoted_names(const NameTable<E, N>& table) {
    std::string list;
    for (const auto& [n, v] : table) list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
    return list;
}

}  // namespace ob
