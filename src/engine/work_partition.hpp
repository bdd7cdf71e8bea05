#pragma once
// Load balance of a step's parallel passes: which thread computes which contiguous range of blocks.
//
// Each kind of work (the pairs and bonds; the particles' first pass and gather) is split into one
// contiguous range per thread by an estimate of its cost, in proportion to per-thread shares. The shares
// follow the measured times, but only in windows of steps, and the ranges are recomputed only when the
// shares change or the block counts do (a new neighbour list): between those, each thread computes the
// same blocks step after step and their data stays in its core's cache. (On the 2-core machine this was
// measured on, a cache line takes about 250 ns from one core to the other, and the two cores do not run
// at the same speed: ranges that shift every step cost more than they balance, and so does stealing
// blocks from a slower thread.) Who computes what never changes a result: every block writes its own slots.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ob {

/// Splits items 0 .. n-1 into contiguous ranges, part t taking about the fraction share[t] of the total cost:
/// part t is bounds[t] .. bounds[t+1]-1.
template <class Cost>
void balanced_split(std::size_t n, const std::vector<double>& share, Cost cost,
                    std::vector<std::size_t>& bounds) {
    const std::size_t parts = share.size();
    bounds.assign(parts + 1, n);
    bounds[0] = 0;
    double total = 0.0;
    for (std::size_t b = 0; b < n; ++b) total += cost(b);
    double acc = 0.0;
    double target = share[0] * total;
    std::size_t t = 1;
    for (std::size_t b = 0; b < n && t < parts; ++b) {
        acc += cost(b);
        while (t < parts && acc >= target) {
            bounds[t] = b + 1;
            target += share[t++] * total;
        }
    }
}

/// Per-part shares of one kind of work, adapted to the measured times.
class WorkShares {
public:
    /// Steps per window of measured times, at most.
    static constexpr int window = 16;
    /// A window also ends once its busiest part has spent this long (s): on a large block one step takes
    /// tens of milliseconds, 16 of them are longer than many runs, and moving a split costs little against
    /// such a step.
    static constexpr double window_seconds = 0.1;

    /// Equal shares when the part count changed.
    void ensure(std::size_t parts) {
        if (m_share.size() == parts) return;
        m_share.assign(parts, 1.0 / static_cast<double>(parts));
        m_seconds.assign(parts, 0.0);
        m_steps = 0;
        m_changed = false;
        ++m_version;
    }

    const std::vector<double>& shares() const { return m_share; }
    /// Changes whenever the shares do.
    std::uint64_t version() const { return m_version; }

    /// Adds one step's busy seconds per part. At the end of a window (`window` steps, or fewer that took
    /// `window_seconds`), the shares that would equalise the parts' measured rates (seconds per share) are
    /// approached half way when they predict the slowest part at least 3 % faster. The window after a
    /// change is not measured: the blocks that changed threads are still moving between the caches. True
    /// when the shares changed.
    bool record(const std::vector<double>& seconds) {
        const std::size_t parts = m_share.size();
        if (parts < 2 || seconds.size() != parts) return false;
        double busiest = 0.0;
        for (std::size_t t = 0; t < parts; ++t) {
            m_seconds[t] += seconds[t];
            busiest = std::max(busiest, m_seconds[t]);
        }
        if (++m_steps < window && busiest < window_seconds) return false;
        m_steps = 0;
        const bool settled = !m_changed;
        m_changed = false;
        double inv_rate_sum = 0.0;
        double slowest = 0.0;
        for (std::size_t t = 0; t < parts; ++t) {
            inv_rate_sum += m_seconds[t] > 0.0 ? m_share[t] / m_seconds[t] : 0.0;
            slowest = std::max(slowest, m_seconds[t]);
        }
        bool usable = settled;
        for (double x : m_seconds) usable = usable && x > 0.0;
        // Equal rates: share_t / seconds_t / sum, each part then taking 1 / inv_rate_sum.
        if (usable && 1.0 / inv_rate_sum < 0.97 * slowest) {
            double sum = 0.0;
            for (std::size_t t = 0; t < parts; ++t) {
                const double ideal = m_share[t] / m_seconds[t] / inv_rate_sum;
                // Never below a fifth of an equal share (a thread the machine stalled for a while).
                m_share[t] = std::max(0.5 * (m_share[t] + ideal), 0.2 / static_cast<double>(parts));
                sum += m_share[t];
            }
            for (double& x : m_share) x /= sum;
            ++m_version;
            m_changed = true;
        }
        std::fill(m_seconds.begin(), m_seconds.end(), 0.0);
        return m_changed;
    }

private:
    std::vector<double> m_share;
    std::vector<double> m_seconds;  // per part, summed over the window so far
    int m_steps = 0;
    bool m_changed = false;  // the shares changed at the end of the last window
    std::uint64_t m_version = 0;
};

}  // namespace ob
