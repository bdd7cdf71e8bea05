#pragma once
// Deterministic parallel reduction: the sum is formed over fixed-size blocks, each summed in index
// order, then the block sums in block order. The result is bit-identical for any thread count.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace ob {

inline constexpr std::size_t reduce_block = 2048;

/// As below, with the block sums kept in `partial` (reused: no allocation once it is large enough).
template <class T, class F>
T deterministic_sum(std::size_t n, int threads, T zero, F&& term, std::vector<T>& partial) {
    const std::size_t blocks = (n + reduce_block - 1) / reduce_block;
    if (blocks <= 1) {
        T s = zero;
        for (std::size_t k = 0; k < n; ++k) s += term(k);
        return s;
    }
    partial.assign(blocks, zero);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t b = 0; b < blocks; ++b) {
        T s = zero;
        const std::size_t end = std::min(n, (b + 1) * reduce_block);
        for (std::size_t k = b * reduce_block; k < end; ++k) s += term(k);
        partial[b] = s;
    }
    T s = zero;
    for (std::size_t b = 0; b < blocks; ++b) s += partial[b];
    return s;
}

template <class T, class F>
T deterministic_sum(std::size_t n, int threads, T zero, F&& term) {
    std::vector<T> partial;
    return deterministic_sum(n, threads, zero, std::forward<F>(term), partial);
}

}  // namespace ob
