#pragma once
// HugePageAllocator: an allocator for the large per-particle and per-pair arrays that asks the kernel for
// transparent huge pages (2 MiB) where the block is large enough to fill them.
//
// A step's gathers touch the particle, pair and bond arrays all over; on 4 KiB pages a large case has more
// pages in use than the core's second-level TLB holds, so most cache misses also miss the TLB, and a
// 2 MiB page covers 512 of them with one entry. A block of at least huge_page_min_bytes is mapped on its
// own, starting on a 2 MiB boundary and rounded up to whole 2 MiB pages, and marked
// madvise(MADV_HUGEPAGE): under the kernel's THP settings "madvise" and "always" its pages are then huge
// as they are first touched ("never": 4 KiB pages as usual). Smaller blocks come from operator new as with
// std::allocator (rounding them up would waste more memory than it saves TLB entries). Where mmap or
// madvise do not exist (not Linux), every block comes from operator new. The allocator decides where the
// bytes live, never what they hold: results do not depend on it.
#include <cstddef>
#include <new>
#include <vector>

namespace ob {

/// The size of a transparent huge page on x86-64 and arm64 Linux (bytes).
inline constexpr std::size_t huge_page_bytes = std::size_t{2} << 20;
/// Blocks from this size on are mapped on huge page boundaries (bytes): at most half of the last huge
/// page is left over.
inline constexpr std::size_t huge_page_min_bytes = huge_page_bytes / 2;

/// True when a block of this size gets its own huge-page mapping.
constexpr bool uses_huge_pages(std::size_t bytes) { return bytes >= huge_page_min_bytes; }

/// A block of `bytes` (> 0) aligned to `alignment` (a power of two, at most huge_page_bytes): its own
/// mapping on a huge page boundary when uses_huge_pages(bytes), else from operator new. Throws
/// std::bad_alloc when there is no memory.
void* allocate_huge_page_block(std::size_t bytes, std::size_t alignment);
/// Returns a block from allocate_huge_page_block with the same bytes and alignment.
void deallocate_huge_page_block(void* block, std::size_t bytes, std::size_t alignment) noexcept;

template <class T>
class HugePageAllocator {
public:
    using value_type = T;

    HugePageAllocator() noexcept = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(allocate_huge_page_block(n * sizeof(T), alignof(T)));
    }
    void deallocate(T* p, std::size_t n) noexcept {
        deallocate_huge_page_block(p, n * sizeof(T), alignof(T));
    }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const noexcept {
        return true;  // stateless: any instance frees what another allocated
    }
};

/// A contiguous array of T on huge pages once it is large (HugePageAllocator).
template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace ob
