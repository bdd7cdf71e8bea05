#pragma once
// Interruption by SIGINT / SIGTERM: a long command installs an InterruptGuard, its loops poll
// interrupt_requested() once per step, and on a request stop at the end of the step, write what lets the
// work continue (a checkpoint, the finished evaluations) and exit with interrupt_exit_code().
//
// The flag the handler sets is the one piece of process-wide mutable state in orebreak: a signal handler
// can reach nothing else. It is a lock-free std::atomic<int> (async-signal-safe to store), private to
// interrupt.cpp; nothing but the handler writes it except InterruptGuard's constructor (which clears it).
// A second signal while the first is pending ends the process at once with 128 + signal (the user asked
// twice: do not wait for the step to finish).
#include <signal.h>

namespace ob {

/// Installs the handlers for SIGINT and SIGTERM for its lifetime (the previous ones are restored after).
/// Not nestable: one guard at a time (the command's).
class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;

private:
    struct sigaction m_previous_int {};
    struct sigaction m_previous_term {};
};

/// The signal received since the guard was installed (SIGINT or SIGTERM), or 0.
int interrupt_requested();
/// The conventional exit code for stopping on signal `sig`: 128 + sig (130 for SIGINT, 143 for SIGTERM).
int interrupt_exit_code(int sig);
/// "SIGINT" / "SIGTERM" / "signal N".
const char* signal_name(int sig);

}  // namespace ob
