#include "cli/huge_pages.hpp"

#include <cstdlib>
#include <cstring>

#if defined(__linux__) && defined(__GLIBC__)
#include <unistd.h>
#endif

namespace ob {

std::optional<std::string> huge_page_tunables(const HugePageEnvironment& env) {
    if (env.opt_out && std::strcmp(env.opt_out, "0") == 0) return std::nullopt;
    if (env.restarted) return std::nullopt;  // once only: a libc that drops GLIBC_TUNABLES must not loop
    if (env.ld_preload && std::strstr(env.ld_preload, "vgpreload")) return std::nullopt;
    const std::string tunables = env.glibc_tunables ? env.glibc_tunables : "";
    if (tunables.find("glibc.malloc.hugetlb=") != std::string::npos) return std::nullopt;  // the user chose
    return tunables.empty() ? std::string("glibc.malloc.hugetlb=1") : tunables + ":glibc.malloc.hugetlb=1";
}

void restart_with_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
    const std::optional<std::string> tunables =
        huge_page_tunables({std::getenv("GLIBC_TUNABLES"), std::getenv("OREBREAK_HUGE_PAGES"),
                            std::getenv("OREBREAK_HUGE_PAGES_RESTARTED"), std::getenv("LD_PRELOAD")});
    if (!tunables || !argv || !argv[0]) return;
    if (setenv("GLIBC_TUNABLES", tunables->c_str(), 1) != 0) return;
    if (setenv("OREBREAK_HUGE_PAGES_RESTARTED", "1", 1) != 0) return;
    execv("/proc/self/exe", argv);  // returns only on failure: run on without
#else
    (void)argv;
#endif
}

}  // namespace ob
