#pragma once
// Where the jobs of a calibration run: one process (LocalExecutor) or the ranks of an MPI job
// (make_mpi_executor, built with OREBREAK_MPI). Every rank runs the same driver code (SPMD): the list of
// jobs is the same on every rank, job j runs on rank j mod size with that rank's OpenMP threads, and every
// rank then holds every job's result, so the driver (and NLopt, which is deterministic) takes the same path
// on every rank and only rank 0 writes files. A job's result depends only on its inputs (the engine is
// bit-identical for any thread count), so a run on N ranks gives the serial run's results exactly.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ob {

class Executor {
public:
    virtual ~Executor() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    bool is_root() const { return rank() == 0; }
    /// Runs jobs 0 .. n-1 (job j on rank j mod size); returns every job's result (bytes), on every rank.
    virtual std::vector<std::string> run(std::size_t n,
                                         const std::function<std::string(std::size_t)>& job) = 0;
    /// Rank 0's `value` on every rank.
    virtual std::string broadcast(const std::string& value) = 0;
    /// How many of a batch of `n` jobs this rank runs at once (their OpenMP threads divide the rank's).
    virtual int side_by_side(std::size_t n) const {
        (void)n;
        return 1;
    }
};

/// One process: jobs 0 .. n-1 on `at_once` threads side by side, each thread taking the next job as it
/// finishes one (a job then runs with the OpenMP threads its caller gave it: the calibration gives each
/// the rank's threads / side_by_side(n), so a batch of fewer jobs than at_once keeps every core busy).
/// Results are returned in job order, whichever finished first. An exception a job lets
/// out (an interruption) stops the others from taking more; the first one is rethrown once the jobs
/// already started have returned.
class LocalExecutor final : public Executor {
public:
    explicit LocalExecutor(int at_once = 1) : m_at_once(at_once < 1 ? 1 : at_once) {}
    int rank() const override { return 0; }
    int size() const override { return 1; }
    int at_once() const { return m_at_once; }
    std::vector<std::string> run(std::size_t n, const std::function<std::string(std::size_t)>& job) override;
    std::string broadcast(const std::string& value) override { return value; }
    int side_by_side(std::size_t n) const override {
        return static_cast<int>(std::max<std::size_t>(1, std::min(n, static_cast<std::size_t>(m_at_once))));
    }

private:
    int m_at_once;
};

/// Whether this build has MPI support (CMake option OREBREAK_MPI).
bool mpi_built();
/// Whether the process was started by an MPI launcher (mpirun / mpiexec / srun set their variables).
bool launched_by_mpi();
/// An executor over MPI_COMM_WORLD; initialises MPI (and finalises it when destroyed, if it initialised
/// it). Throws std::runtime_error in a build without MPI.
std::unique_ptr<Executor> make_mpi_executor();

}  // namespace ob
