// LocalExecutor: the jobs of one process side by side. Exact checks (no tolerance): results in job order
// whatever finished first, the side-by-side threads really run jobs at once, and a job's exception stops
// the taking of new jobs and reaches the caller.
#include "calibration/executor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace ob {
namespace {

TEST(LocalExecutor, ReturnsTheResultsInJobOrder) {
    for (int at_once : {1, 2, 3, 8}) {
        LocalExecutor exec(at_once);
        EXPECT_EQ(exec.at_once(), at_once);
        const auto out = exec.run(7, [](std::size_t j) {
            // Later jobs finish first when side by side.
            std::this_thread::sleep_for(std::chrono::milliseconds(2 * (7 - static_cast<int>(j))));
            return std::to_string(j * j);
        });
        ASSERT_EQ(out.size(), 7u);
        for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(out[j], std::to_string(j * j)) << "at_once " << at_once;
    }
    EXPECT_TRUE(LocalExecutor(2).run(0, [](std::size_t) { return std::string("x"); }).empty());
    EXPECT_EQ(LocalExecutor(0).at_once(), 1);
}

TEST(LocalExecutor, RunsJobsSideBySide) {
    // Each of the first two jobs waits (up to 20 s) for the other to have started: one at a time, the first
    // would time out alone.
    LocalExecutor exec(2);
    std::mutex m;
    std::condition_variable cv;
    int started = 0;
    std::atomic<int> met{0};
    exec.run(2, [&](std::size_t) {
        std::unique_lock<std::mutex> g(m);
        ++started;
        cv.notify_all();
        if (cv.wait_for(g, std::chrono::seconds(20), [&] { return started == 2; })) ++met;
        return std::string();
    });
    EXPECT_EQ(met.load(), 2);
}

TEST(LocalExecutor, AJobsExceptionStopsTheRestAndReachesTheCaller) {
    for (int at_once : {1, 2}) {
        LocalExecutor exec(at_once);
        std::atomic<int> ran{0};
        EXPECT_THROW(exec.run(50,
                              [&](std::size_t j) {
                                  ++ran;
                                  if (j == 1) throw std::runtime_error("job 1");
                                  std::this_thread::sleep_for(std::chrono::milliseconds(5));
                                  return std::string();
                              }),
                     std::runtime_error);
        // Job 1 and at most the jobs already taken beside it ran: not the fifty.
        EXPECT_LE(ran.load(), 2 + at_once) << "at_once " << at_once;
    }
}

}  // namespace
}  // namespace ob
