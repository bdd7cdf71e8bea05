// The start-up restart with huge pages for the heap (cli/huge_pages.hpp): when it asks for one, with which
// tunables, and that it never asks twice. Reference: glibc's tunable syntax (name=value pairs joined by ':').
#include "cli/huge_pages.hpp"

#include <gtest/gtest.h>

using namespace ob;

TEST(HugePages, AddsTheTunableToAnEmptyOrExistingSet) {
    EXPECT_EQ(huge_page_tunables({}), "glibc.malloc.hugetlb=1");
    HugePageEnvironment env;
    env.glibc_tunables = "glibc.malloc.arena_max=2";
    EXPECT_EQ(huge_page_tunables(env), "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
    env.glibc_tunables = "";
    EXPECT_EQ(huge_page_tunables(env), "glibc.malloc.hugetlb=1");
}

TEST(HugePages, LeavesTheProgramAloneWhenToldOrAlreadyDone) {
    HugePageEnvironment env;
    env.opt_out = "0";
    EXPECT_FALSE(huge_page_tunables(env));
    env.opt_out = "1";  // anything but 0 keeps them on
    EXPECT_TRUE(huge_page_tunables(env));
    env = {};
    env.restarted = "1";  // once only, even if the tunable did not survive the restart
    EXPECT_FALSE(huge_page_tunables(env));
    env = {};
    env.glibc_tunables = "glibc.malloc.hugetlb=0";  // the user's own choice stands
    EXPECT_FALSE(huge_page_tunables(env));
    env.glibc_tunables = "glibc.malloc.tcache_count=0:glibc.malloc.hugetlb=2";
    EXPECT_FALSE(huge_page_tunables(env));
    env = {};
    env.ld_preload = "/usr/libexec/valgrind/vgpreload_core-amd64-linux.so";
    EXPECT_FALSE(huge_page_tunables(env));
    env.ld_preload = "/usr/lib/libjemalloc.so";
    EXPECT_TRUE(huge_page_tunables(env));
}
