#include "calibration/executor.hpp"

#include <cstdlib>
#include <stdexcept>

namespace ob {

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
