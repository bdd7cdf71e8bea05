#pragma once
// Error types and the program's exit-code contract:
//   0 success, 2 bad input, 3 numerical failure, 4 I/O error,
//   75 stopped on request (run --stop-after-steps) and resumable,
//   130 / 143 interrupted by SIGINT / SIGTERM (128 + signal) and resumable (docs/checkpoints.md).
#include <stdexcept>
#include <string>

namespace ob {

enum class ExitCode : int { success = 0, bad_input = 2, numerical_failure = 3, io_error = 4, stopped = 75 };

/// Bad user input. Carries where it came from so the message can name file, line and key.
class InputError : public std::runtime_error {
public:
    InputError(std::string file, int line, std::string key, const std::string& message)
        : std::runtime_error(format(file, line, key, message)), m_file(std::move(file)), m_line(line),
          m_key(std::move(key)) {}

    const std::string& file() const { return m_file; }
    int line() const { return m_line; }
    const std::string& key() const { return m_key; }

private:
    static std::string format(const std::string& file, int line, const std::string& key,
                              const std::string& message) {
        std::string out = file.empty() ? std::string("input") : file;
        if (line > 0) out.append(":").append(std::to_string(line));
        out.append(": ");
        if (!key.empty()) out.append(key).append(": ");
        out.append(message);
        return out;
    }
    std::string m_file;
    int m_line;
    std::string m_key;
};

/// The simulation blew up or cannot continue (NaN, particle left the domain, runaway overlap).
class NumericalError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file could not be read or written.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The work was stopped on request (a signal, or a requested stop step) at a point it can continue from;
/// the message says how. Carries the exit code (128 + signal, or ExitCode::stopped).
class Interrupted : public std::runtime_error {
public:
    Interrupted(int exit_code, const std::string& message)
        : std::runtime_error(message), m_exit_code(exit_code) {}
    int exit_code() const { return m_exit_code; }

private:
    int m_exit_code;
};

/// What the exception being handled means for the process: its exit code (1 for anything that is not one
/// of the errors above: an internal error) and its message.
struct Failure {
    int exit_code;
    bool internal;
    std::string reason;
    bool interrupted = false;  ///< an Interrupted: resumable, not a failure
};

/// Call only inside a catch block.
inline Failure current_failure() {
    try {
        throw;
    } catch (const Interrupted& e) {
        return {e.exit_code(), false, e.what(), true};
    } catch (const InputError& e) {
        return {static_cast<int>(ExitCode::bad_input), false, e.what()};
    } catch (const NumericalError& e) {
        return {static_cast<int>(ExitCode::numerical_failure), false, e.what()};
    } catch (const IoError& e) {
        return {static_cast<int>(ExitCode::io_error), false, e.what()};
    } catch (const std::exception& e) {
        return {1, true, e.what()};
    } catch (...) {
        return {1, true, "unknown exception"};
    }
}

}  // namespace ob
