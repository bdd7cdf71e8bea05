// How often the machine takes each core away from a busy thread, and what that costs a team of threads
// that meets once per step (as orebreak's does).
//
//   build/release/bench/bench_interruptions [seconds (default 3)] [gap threshold in µs (default 2)]
//
// One thread per core (pinned: CPU 0, 1, ...), each spinning on the clock for the same seconds and
// logging every gap between two readings longer than the threshold: time the core ran something else
// (the hypervisor, an interrupt, another process). Printed per core: gaps per millisecond, the share of
// time lost, a histogram of gap lengths. Then, for steps of several lengths τ, the loss of one thread
// (mean gap time per step / τ) against the loss of the team (mean over steps of the largest gap time
// of any core in that step / τ): a team that waits for its slowest thread at each step pays the worst
// core's interruptions, one thread only its own. Their ratio bounds the speed-up on this machine before
// any cost of the code: T threads reach at most T (1 + loss of one) / (1 + loss of the team).
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Gap {
    double start_us;  // from the common start
    double length_us;
};

// Spins until `seconds` after `t0`, logging the gaps longer than `threshold_us`.
std::vector<Gap> spin(Clock::time_point t0, double seconds, double threshold_us) {
    std::vector<Gap> gaps;
    gaps.reserve(1 << 16);
    Clock::time_point last = Clock::now();
    for (;;) {
        const Clock::time_point now = Clock::now();
        const double g = std::chrono::duration<double, std::micro>(now - last).count();
        if (g > threshold_us)
            gaps.push_back({std::chrono::duration<double, std::micro>(last - t0).count(), g});
        last = now;
        if (std::chrono::duration<double>(now - t0).count() > seconds) return gaps;
    }
}

}  // namespace

int main(int argc, char** argv) {
    const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
    const double threshold_us = argc > 2 ? std::atof(argv[2]) : 2.0;
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    if (!(seconds > 0.0) || !(threshold_us > 0.0)) {
        std::fprintf(stderr,
                     "bench_interruptions: usage: bench_interruptions [seconds > 0] "
                     "[threshold_us > 0]\n");
        return 2;
    }
    std::vector<std::vector<Gap>> gaps(cores);
    std::vector<int> pinned(cores, 0);
    const Clock::time_point t0 = Clock::now() + std::chrono::milliseconds(20);  // all threads started
    std::vector<std::thread> team;
    for (unsigned c = 0; c < cores; ++c)
        team.emplace_back([&, c] {
            cpu_set_t set;
            CPU_ZERO(&set);
            CPU_SET(c, &set);
            pinned[c] = pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0 ? 1 : 0;
            while (Clock::now() < t0) {
            }
            gaps[c] = spin(t0, seconds, threshold_us);
        });
    for (std::thread& t : team) t.join();

    const double total_us = seconds * 1e6;
    std::printf("%u cores, %.1f s, gaps over %.1f µs\n", cores, seconds, threshold_us);
    for (unsigned c = 0; c < cores; ++c)
        if (!pinned[c])
            std::printf("(thread %u could not be pinned to CPU %u: the scheduler placed it)\n", c, c);
    std::printf("core  gaps/ms  time lost  <5 µs  5-10  10-20  20-50  50-200  >200 µs\n");
    for (unsigned c = 0; c < cores; ++c) {
        double lost = 0.0;
        int hist[6] = {};
        for (const Gap& g : gaps[c]) {
            lost += g.length_us;
            const double l = g.length_us;
            ++hist[l < 5 ? 0 : l < 10 ? 1 : l < 20 ? 2 : l < 50 ? 3 : l < 200 ? 4 : 5];
        }
        const double per_ms = static_cast<double>(gaps[c].size()) / (total_us / 1000.0);
        std::printf("%4u  %7.2f  %8.2f %%  %5d  %4d  %5d  %5d  %6d  %7d\n", c, per_ms,
                    100.0 * lost / total_us, hist[0], hist[1], hist[2], hist[3], hist[4], hist[5]);
    }
    std::printf("\nstep τ     loss, one thread   loss, team (worst core per step)   speed-up bound\n");
    for (const double tau : {100.0, 360.0, 1000.0, 3600.0, 20000.0}) {
        const auto steps = static_cast<std::size_t>(total_us / tau);
        if (steps == 0) continue;
        std::vector<std::vector<double>> per_step(cores, std::vector<double>(steps, 0.0));
        for (unsigned c = 0; c < cores; ++c)
            for (const Gap& g : gaps[c]) {
                const auto k = static_cast<std::size_t>(g.start_us / tau);
                if (k < steps) per_step[c][k] += g.length_us;
            }
        double one = 0.0;
        double team_loss = 0.0;
        for (std::size_t k = 0; k < steps; ++k) {
            double worst = 0.0;
            for (unsigned c = 0; c < cores; ++c) {
                one += per_step[c][k];
                worst = std::max(worst, per_step[c][k]);
            }
            team_loss += worst;
        }
        one /= static_cast<double>(cores) * static_cast<double>(steps) * tau;
        team_loss /= static_cast<double>(steps) * tau;
        std::printf("%7.0f µs  %14.2f %%  %32.2f %%  %13.2f\n", tau, 100.0 * one, 100.0 * team_loss,
                    cores * (1.0 + one) / (1.0 + team_loss));
    }
    return 0;
}
