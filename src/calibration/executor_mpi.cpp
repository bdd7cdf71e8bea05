// The MPI executor (compiled only with OREBREAK_MPI). Jobs are dealt round-robin; results are then
// broadcast from their owners in job order (lengths first), so every rank ends with the same vector.
#include "calibration/executor.hpp"

#include <mpi.h>

#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace ob {

namespace {

class MpiExecutor final : public Executor {
public:
    MpiExecutor() {
        int initialised = 0;
        MPI_Initialized(&initialised);
        if (!initialised) {
            int provided = 0;
            // Only the main thread calls MPI (OpenMP regions never do): FUNNELED is enough.
            MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
            m_owns = true;
        }
        MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
        MPI_Comm_size(MPI_COMM_WORLD, &m_size);
    }
    ~MpiExecutor() override {
        if (m_owns) {
            int finalised = 0;
            MPI_Finalized(&finalised);
            if (!finalised) MPI_Finalize();
        }
    }
    int rank() const override { return m_rank; }
    int size() const override { return m_size; }

    std::vector<std::string> run(std::size_t n, const std::function<std::string(std::size_t)>& job) override {
        std::vector<std::string> out(n);
        for (std::size_t j = static_cast<std::size_t>(m_rank); j < n; j += static_cast<std::size_t>(m_size))
            out[j] = job(j);
        for (std::size_t j = 0; j < n; ++j)
            out[j] = bcast(out[j], static_cast<int>(j % static_cast<std::size_t>(m_size)));
        return out;
    }
    std::string broadcast(const std::string& value) override { return bcast(value, 0); }

private:
    std::string bcast(const std::string& value, int root) {
        unsigned long long len = value.size();
        MPI_Bcast(&len, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
        std::string s = m_rank == root ? value : std::string(len, '\0');
        // Chunks below INT_MAX bytes (MPI counts are int).
        const std::size_t chunk = 1u << 30;
        for (std::size_t off = 0; off < len; off += chunk) {
            const int count = static_cast<int>(std::min<std::size_t>(chunk, len - off));
            MPI_Bcast(s.data() + off, count, MPI_CHAR, root, MPI_COMM_WORLD);
        }
        return s;
    }
    int m_rank = 0;
    int m_size = 1;
    bool m_owns = false;
};

}  // namespace

bool mpi_built() { return true; }

std::unique_ptr<Executor> make_mpi_executor() { return std::make_unique<MpiExecutor>(); }

}  // namespace ob
