#include "calibration/executor.hpp"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ob {

std::vector<std::string> LocalExecutor::run(std::size_t n,
                                            const std::function<std::string(std::size_t)>& job) {
    std::vector<std::string> out(n);
    std::mutex lock;
    std::size_t next = 0;
    std::exception_ptr failure;
    auto work = [&] {
        for (;;) {
            std::size_t j;
            {
                const std::lock_guard<std::mutex> g(lock);
                if (failure || next >= n) return;
                j = next++;
            }
            try {
                std::string r = job(j);
                const std::lock_guard<std::mutex> g(lock);
                out[j] = std::move(r);
            } catch (...) {
                const std::lock_guard<std::mutex> g(lock);
                if (!failure) failure = std::current_exception();
                return;
            }
        }
    };
    const auto threads = static_cast<std::size_t>(side_by_side(n));
    if (threads <= 1) {
        work();
    } else {
        std::vector<std::thread> team;
        try {
            for (std::size_t t = 0; t < threads; ++t) team.emplace_back(work);
        } catch (...) {  // a thread that could not start: the started ones take no new job and are joined
            const std::lock_guard<std::mutex> g(lock);
            if (!failure) failure = std::current_exception();
        }
        for (std::thread& t : team) t.join();
    }
    if (failure) std::rethrow_exception(failure);
    return out;
}

bool launched_by_mpi() {
    // Open MPI, MPICH / Hydra and PMIx launchers.
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

#ifndef OREBREAK_HAVE_MPI
bool mpi_built() { return false; }
std::unique_ptr<Executor> make_mpi_executor() {
    throw std::runtime_error("this orebreak was built without MPI (CMake option OREBREAK_MPI)");
}
#endif

}  // namespace ob
