// HugePageAllocator (core/huge_page_allocator.hpp): large blocks start on a 2 MiB boundary and carry the
// kernel's huge page advice, small ones come from operator new with their type's alignment, and the
// vectors built on it behave as std::vector does. Exact checks (addresses, contents, the mapping's flags
// in /proc/self/smaps): no tolerance. Whether the kernel then backs the pages with huge ones depends on
// its THP setting and free memory, so that is not tested.
#include "core/huge_page_allocator.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>

namespace {

using namespace ob;

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// The VmFlags line of the mapping that starts at `start` in /proc/self/smaps ("" if none).
std::string vm_flags_of_mapping_at(const void* start) {
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool in_mapping = false;
    while (std::getline(smaps, line)) {
        const std::size_t dash = line.find('-');
        if (dash != std::string::npos && dash > 0 && line.find(' ') > dash &&
            line.find_first_not_of("0123456789abcdef") == dash) {
            in_mapping = std::stoull(line.substr(0, dash), nullptr, 16) == address(start);
        } else if (in_mapping && line.rfind("VmFlags:", 0) == 0) {
            return line;
        }
    }
    return "";
}

TEST(HugePageAllocator, LargeBlocksStartOnAHugePageBoundary) {
    HugePageVector<double> v(huge_page_bytes / sizeof(double) * 3 + 5);  // 3 huge pages and a bit
    EXPECT_EQ(address(v.data()) % huge_page_bytes, 0u);
    std::iota(v.begin(), v.end(), 0.0);  // every byte of the block is writable
    EXPECT_EQ(v.back(), static_cast<double>(v.size() - 1));
}

TEST(HugePageAllocator, LargeBlocksCarryTheHugePageAdvice) {
    if (!std::filesystem::exists("/sys/kernel/mm/transparent_hugepage") ||
        !std::filesystem::exists("/proc/self/smaps")) {
        GTEST_SKIP() << "no transparent huge pages or no /proc/self/smaps here";
    }
    HugePageVector<std::uint32_t> v(huge_page_min_bytes / sizeof(std::uint32_t));
    const std::string flags = vm_flags_of_mapping_at(v.data());
    ASSERT_FALSE(flags.empty()) << "the block is not a mapping of its own";
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
}

TEST(HugePageAllocator, SmallBlocksKeepTheirTypesAlignment) {
    struct alignas(64) Line {
        double x[8];
    };
    static_assert(!uses_huge_pages(sizeof(Line) * 100));
    HugePageVector<Line> lines(100);
    EXPECT_EQ(address(lines.data()) % 64, 0u);
    HugePageVector<char> bytes(3);
    EXPECT_NE(bytes.data(), nullptr);
}

TEST(HugePageAllocator, GrowsCopiesAndMovesLikeStdVector) {
    HugePageVector<int> v;
    for (int k = 0; k < 1 << 20; ++k) v.push_back(k);  // through small blocks into huge ones (4 MiB)
    ASSERT_TRUE(uses_huge_pages(v.capacity() * sizeof(int)));
    HugePageVector<int> copy = v;
    EXPECT_EQ(copy, v);
    const int* data = copy.data();
    HugePageVector<int> moved = std::move(copy);
    EXPECT_EQ(moved.data(), data);  // equal allocators: the block changes hands, no copy
    EXPECT_EQ(moved[123'456], 123'456);
    moved.resize(10);
    moved.shrink_to_fit();  // back to a small block
    EXPECT_EQ(moved.back(), 9);
}

}  // namespace
