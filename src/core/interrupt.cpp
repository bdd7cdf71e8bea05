#include "core/interrupt.hpp"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace ob {

namespace {

// The only process-wide mutable state (see the header): written by the handler, read by the loops.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void on_signal(int sig) {
    if (g_signal.exchange(sig) != 0) ::_exit(128 + sig);  // second request: stop now, no checkpoint
}

}  // namespace

InterruptGuard::InterruptGuard() {
    g_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;  // system calls in flight (file writes) continue rather than fail with EINTR
    ::sigaction(SIGINT, &sa, &m_previous_int);
    ::sigaction(SIGTERM, &sa, &m_previous_term);
}

InterruptGuard::~InterruptGuard() {
    ::sigaction(SIGINT, &m_previous_int, nullptr);
    ::sigaction(SIGTERM, &m_previous_term, nullptr);
    g_signal.store(0);
}

int interrupt_requested() { return g_signal.load(std::memory_order_relaxed); }

int interrupt_exit_code(int sig) { return 128 + sig; }

const char* signal_name(int sig) {
    switch (sig) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        default:
            return "a signal";
    }
}

}  // namespace ob
