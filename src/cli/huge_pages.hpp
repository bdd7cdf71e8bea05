#pragma once
// Transparent huge pages for the heap, on Linux with glibc.
//
// A step's gathers touch the particle, pair and bond arrays all over: ~10 MB for the 6,000-sphere peer
// case, 2,500 pages of 4 KiB, more than the core's second-level TLB holds, so most cache misses also miss
// the TLB. Backed by 2 MiB pages the same arrays need a handful of entries, and the peer cases run faster
// (docs/performance.md). glibc (2.35 on) asks the kernel for them
// when the tunable glibc.malloc.hugetlb=1 is set, and reads its tunables only at start-up: the program
// sets it and starts itself again, once. OREBREAK_HUGE_PAGES=0 turns this off; nothing is done under
// valgrind (it would lose the restarted program). The kernel's THP setting decides the rest ("never":
// no effect).
#include <optional>
#include <string>

namespace ob {

/// The environment the decision reads (null: unset).
struct HugePageEnvironment {
    const char* glibc_tunables = nullptr;  ///< GLIBC_TUNABLES
    const char* opt_out = nullptr;         ///< OREBREAK_HUGE_PAGES ("0": leave the heap alone)
    const char* restarted = nullptr;       ///< OREBREAK_HUGE_PAGES_RESTARTED (set by the restart)
    const char* ld_preload = nullptr;      ///< LD_PRELOAD (valgrind's preloads name "vgpreload")
};

/// The GLIBC_TUNABLES value to restart with (the existing ones with glibc.malloc.hugetlb=1 added), or none
/// when the program should run as it is: turned off, already restarted, the tunable already chosen, or
/// under valgrind.
std::optional<std::string> huge_page_tunables(const HugePageEnvironment& env);

/// Restarts the program (argv as given) with huge pages for the heap when huge_page_tunables() asks for
/// it; returns only when it does not, or when the restart failed (the program then runs as it is).
void restart_with_huge_pages(char** argv);

}  // namespace ob
