#pragma once
/// \file
/// PixelBuffer: the byte vector of a whole output image (RgbaImage, NChannelImage). At print
/// resolution one is hundreds of MB (letter at 600 dpi, CMYK: 168 MB). A std::vector<uint8_t>
/// of that size first zero-fills it with memset, one 4 KiB page fault at a time. That was
/// measured at about a third of `tessera render`'s time on such a page, more than the render.
/// Here a large buffer is fresh anonymous memory: already zero, so it is not filled. It is
/// asked to be backed by transparent huge pages (MADV_HUGEPAGE; a no-op where the kernel says
/// never), which gives a 2 MiB page per fault when the renderer first writes it. A small
/// buffer comes from calloc, zero too. Either way every byte reads as 0 until written.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <sys/mman.h>
#include <vector>

namespace tessera::render {

/// Zeroed memory, with a large allocation page-mapped for huge pages. Stateless.
template <typename T> struct ZeroedPageAllocator {
    using value_type = T;
    /// From this many bytes on, an allocation is its own mapping.
    static constexpr size_t kMapBytes = size_t(4) << 20;
    static constexpr size_t kHugePage = size_t(2) << 20;

    ZeroedPageAllocator() = default;
    template <typename U> ZeroedPageAllocator(const ZeroedPageAllocator<U>&) noexcept {}

    T* allocate(size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes < kMapBytes) {
            void* p = std::calloc(n == 0 ? 1 : n, sizeof(T));
            if (p == nullptr) throw std::bad_alloc();
            return static_cast<T*>(p);
        }
        const size_t length = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void* p = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
        (void)madvise(p, length, MADV_HUGEPAGE); // advice only: small pages if refused
#endif
        return static_cast<T*>(p);
    }

    void deallocate(T* p, size_t n) noexcept {
        const size_t bytes = n * sizeof(T);
        if (bytes < kMapBytes) {
            std::free(p);
            return;
        }
        munmap(p, (bytes + kHugePage - 1) / kHugePage * kHugePage);
    }

    /// Default insertion leaves the (already zero) memory as it is.
    template <typename U> void construct(U* p) noexcept { ::new (static_cast<void*>(p)) U; }
    template <typename U, typename... Args> void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(static_cast<Args&&>(args)...);
    }

    template <typename U> bool operator==(const ZeroedPageAllocator<U>&) const noexcept {
        return true;
    }
};

/// Bytes that read as zero until written; `PixelBuffer(n)` costs no fill.
using PixelBuffer = std::vector<uint8_t, ZeroedPageAllocator<uint8_t>>;

} // namespace tessera::render
