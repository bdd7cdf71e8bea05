#pragma once
// Test support: run the real `orebreak` executable as a child process with a time limit, capturing its
// exit status, stdout and stderr. Unlike cli() (in-process), this sees crashes (signals), hangs and
// aborts from sanitizers as what they are.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace ob::test {

struct ProcessResult {
    int code = -1;           ///< exit code, or -1 if it did not exit normally
    int signal = 0;          ///< the terminating signal, 0 if none
    bool timed_out = false;  ///< killed after the time limit
    std::string out, err;
};

/// A child process started by start_process, its output going to temporary files.
struct ChildProcess {
    pid_t pid = -1;
    std::string out_file, err_file;
};

/// Starts `program ARGS...` with stdin from /dev/null (wait for it with wait_process).
inline ChildProcess start_process(const std::string& program, const std::vector<std::string>& args) {
    static int counter = 0;
    const auto base = std::filesystem::temp_directory_path() /
                      ("orebreak_proc_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    ChildProcess c;
    c.out_file = base.string() + ".out";
    c.err_file = base.string() + ".err";
    std::vector<std::string> all{program};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    c.pid = ::fork();
    if (c.pid < 0) {
        ADD_FAILURE() << "fork failed";
        return c;
    }
    if (c.pid == 0) {
        const int in = ::open("/dev/null", O_RDONLY);
        const int out = ::open(c.out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open(c.err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (in < 0 || out < 0 || err < 0) ::_exit(127);
        ::dup2(in, 0);
        ::dup2(out, 1);
        ::dup2(err, 2);
        ::execv(program.c_str(), argv.data());
        ::_exit(127);
    }
    return c;
}

/// Waits for the child (killing it after `timeout_s` seconds) and collects its status and output.
inline ProcessResult wait_process(ChildProcess& c, double timeout_s = 30.0) {
    ProcessResult r;
    if (c.pid < 0) return r;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    for (;;) {
        const pid_t w = ::waitpid(c.pid, &status, WNOHANG);
        if (w == c.pid) break;
        if (std::chrono::steady_clock::now() > deadline) {
            ::kill(c.pid, SIGKILL);
            ::waitpid(c.pid, &status, 0);
            r.timed_out = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    c.pid = -1;
    if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    auto slurp = [](const std::string& f) {
        std::ifstream in(f, std::ios::binary);
        std::stringstream s;
        s << in.rdbuf();
        return s.str();
    };
    r.out = slurp(c.out_file);
    r.err = slurp(c.err_file);
    std::filesystem::remove(c.out_file);
    std::filesystem::remove(c.err_file);
    return r;
}

/// Runs `program ARGS...` with stdin from /dev/null; kills it after `timeout_s` seconds.
inline ProcessResult run_process(const std::string& program, const std::vector<std::string>& args,
                                 double timeout_s = 30.0) {
    ChildProcess c = start_process(program, args);
    return wait_process(c, timeout_s);
}

}  // namespace ob::test
