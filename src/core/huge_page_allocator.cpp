#include "core/huge_page_allocator.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ob {

namespace {

#if defined(__linux__)
std::size_t whole_huge_pages(std::size_t bytes) {
    return (bytes + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes;
}
#endif

void* allocate_small(std::size_t bytes, std::size_t alignment) {
    if (alignment > __STDCPP_DEFAULT_NEW_ALIGNMENT__)
        return ::operator new (bytes, std::align_val_t{alignment});
    return ::operator new(bytes);
}

void deallocate_small(void* block, std::size_t alignment) noexcept {
    if (alignment > __STDCPP_DEFAULT_NEW_ALIGNMENT__) {
        ::operator delete (block, std::align_val_t{alignment});
    } else {
        ::operator delete(block);
    }
}

}  // namespace

void* allocate_huge_page_block(std::size_t bytes, std::size_t alignment) {
#if defined(__linux__)
    if (uses_huge_pages(bytes)) {
        const std::size_t length = whole_huge_pages(bytes);
        if (length < bytes || length > SIZE_MAX - huge_page_bytes) throw std::bad_alloc();  // no such block
        // Map one huge page more than needed, then unmap the parts before the first boundary and after
        // the block, so that the block starts on a boundary and nothing else shares its pages.
        const std::size_t mapped = length + huge_page_bytes;
        void* const raw = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (raw == MAP_FAILED) throw std::bad_alloc();
        const auto start = reinterpret_cast<std::uintptr_t>(raw);
        const std::uintptr_t aligned = (start + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes;
        const std::size_t head = aligned - start;
        if (head > 0) munmap(raw, head);
        const std::size_t tail = mapped - head - length;
        if (tail > 0) munmap(reinterpret_cast<void*>(aligned + length), tail);
        void* const block = reinterpret_cast<void*>(aligned);
        madvise(block, length, MADV_HUGEPAGE);  // advice only: a kernel without THP keeps 4 KiB pages
        return block;
    }
#endif
    return allocate_small(bytes, alignment);
}

void deallocate_huge_page_block(void* block, std::size_t bytes, std::size_t alignment) noexcept {
    if (!block) return;
#if defined(__linux__)
    if (uses_huge_pages(bytes)) {
        munmap(block, whole_huge_pages(bytes));
        return;
    }
#else
    (void)bytes;
#endif
    deallocate_small(block, alignment);
}

}  // namespace ob
