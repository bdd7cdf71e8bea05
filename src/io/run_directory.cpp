#include "io/run_directory.hpp"

#include "io/atomic_file.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <csignal>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>

namespace ob {

namespace {

const char* const status_file = "status.json";

std::string now_utc() {
    const auto now = std::chrono::system_clock::now();
    return fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::chrono::system_clock::to_time_t(now)));
}

}  // namespace

namespace {

/// DIR/status.json as JSON (nullopt if absent); InputError if it is not a status file.
std::optional<nlohmann::json> read_status_json(const std::filesystem::path& dir) {
    const std::filesystem::path p = dir / status_file;
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) return std::nullopt;
    std::ifstream in(p, std::ios::binary);
    if (!in) throw InputError(p.string(), 0, "", "cannot open the file");
    std::stringstream s;
    s << in.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(s.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("status") || !j["status"].is_string())
        throw InputError(p.string(), 0, "status",
                         "not an orebreak status file (expected a JSON object with \"status\")");
    return j;
}

}  // namespace

std::optional<std::string> read_run_status(const std::filesystem::path& dir) {
    const std::optional<nlohmann::json> j = read_status_json(dir);
    if (!j) return std::nullopt;
    return (*j)["status"].get<std::string>();
}

RunDirectory RunDirectory::resume(std::filesystem::path dir, std::string command, std::string input) {
    const std::string where = dir.string();
    const std::optional<nlohmann::json> j = read_status_json(dir);
    if (!j)
        throw InputError(where, 0, "",
                         "no status.json: not the output directory of an orebreak run to resume");
    const std::string status = (*j)["status"].get<std::string>();
    if (status == "complete")
        throw InputError(where, 0, "", "the run in this directory is complete; there is nothing to resume");
    if (status == "running" && j->contains("pid") && (*j)["pid"].is_number_integer()) {
        const long pid = (*j)["pid"].get<long>();
        if (pid > 0 && pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) == 0)
            throw InputError(
                where, 0, "",
                "process " + std::to_string(pid) + " is still running in this directory; stop it first");
    }
    RunDirectory r;
    r.m_dir = std::move(dir);
    r.m_command = std::move(command);
    r.m_input = !input.empty()                                      ? std::move(input)
                : j->contains("input") && (*j)["input"].is_string() ? (*j)["input"].get<std::string>()
                                                                    : std::string();
    r.m_started = j->contains("started_utc") && (*j)["started_utc"].is_string()
                      ? (*j)["started_utc"].get<std::string>()
                      : now_utc();
    r.m_resumed =
        (j->contains("resumed") && (*j)["resumed"].is_number_integer() ? (*j)["resumed"].get<int>() : 0) + 1;
    r.write_status("running", std::nullopt, "");
    return r;
}

RunDirectory::RunDirectory(std::filesystem::path dir, std::string command, std::string input, bool overwrite,
                           std::vector<std::string> result_files)
    : m_dir(std::move(dir)), m_command(std::move(command)), m_input(std::move(input)), m_started(now_utc()) {
    std::error_code ec;
    if (std::filesystem::exists(m_dir, ec) && !std::filesystem::is_directory(m_dir, ec))
        throw InputError(m_dir.string(), 0, "", "the output path exists and is not a directory");
    std::vector<std::string> candidates{status_file};
    candidates.insert(candidates.end(), result_files.begin(), result_files.end());
    std::vector<std::string> found;
    for (const std::string& f : candidates)
        if (std::filesystem::exists(m_dir / f, ec)) found.push_back(f);
    if (!found.empty()) {
        if (!overwrite) {
            std::string what;
            for (const auto& f : found) what += (what.empty() ? "" : ", ") + f;
            std::string status;
            std::string resume;
            try {
                if (auto st = read_run_status(m_dir)) {
                    status = " (status: " + *st + ")";
                    if (*st == "interrupted")
                        resume = ", or continue it with orebreak run --resume " + m_dir.string();
                }
            } catch (const InputError&) {
                status = " (unreadable status.json)";
            }
            throw InputError(m_dir.string(), 0, "",
                             "the output directory holds a previous run's outputs" + status + ": " + what +
                                 "; choose another --out directory or pass --overwrite to replace them" +
                                 resume);
        }
        for (const auto& f : found) {
            std::filesystem::remove(m_dir / f, ec);
            if (ec) throw IoError("cannot remove " + (m_dir / f).string() + ": " + ec.message());
        }
    }
    ensure_directory(m_dir);
    write_status("running", std::nullopt, "");
}

void RunDirectory::write_status(const std::string& status, const std::optional<int>& exit_code,
                                const std::string& reason) {
    nlohmann::json j;
    j["format"] = "orebreak run status 1";
    j["status"] = status;
    j["command"] = m_command;
    j["input"] = m_input;
    j["pid"] = static_cast<long>(::getpid());
    j["started_utc"] = m_started;
    if (status != "running") j["finished_utc"] = now_utc();
    if (exit_code) j["exit_code"] = *exit_code;
    if (!reason.empty()) j["reason"] = reason;
    if (m_resumed > 0) j["resumed"] = m_resumed;
    // Reasons carry user text (file names, values): replace invalid UTF-8 rather than throw.
    write_file_atomic(m_dir / status_file,
                      j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

void RunDirectory::complete() { write_status("complete", std::nullopt, ""); }

void RunDirectory::interrupted(int exit_code, const std::string& reason) noexcept {
    try {
        write_status("interrupted", exit_code, reason);
    } catch (...) {  // the checkpoint is written; the status is a courtesy
    }
}

void RunDirectory::fail(int exit_code, const std::string& reason) noexcept {
    try {
        write_status("failed", exit_code, reason);
    } catch (...) {  // the original error is what the user needs to see
    }
}

}  // namespace ob
