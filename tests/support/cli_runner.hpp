#pragma once
// Test support: run orebreak subcommands in-process and edit text fixtures.
#include "cli/cli.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ob::test {

struct CliResult {
    int code;
    std::string out, err;
};

/// Runs `orebreak ARGS...` through run_cli and captures exit code, stdout and stderr.
inline CliResult cli(std::vector<std::string> args) {
    args.insert(args.begin(), "orebreak");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::ostringstream out, err;
    const int code = run_cli(static_cast<int>(argv.size()), argv.data(), out, err);
    return {code, out.str(), err.str()};
}

/// A temporary directory path private to this process (tests of several checkouts may run at once).
inline std::filesystem::path temp_dir(const std::string& name) {
    return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

inline std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The text of `path` with the first occurrence of `from` replaced by `to` (a failure if absent).
inline std::string edited(const std::string& path, const std::string& from, const std::string& to) {
    std::string text = read_text(path);
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    return text;
}

}  // namespace ob::test
