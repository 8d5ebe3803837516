#include "reasonnavi/core/allocator.hpp"

// Any C library header defines __GLIBC__ (via <features.h>); without one it is never defined and
// the tuning below would silently compile to nothing.
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cstdint>
#endif

namespace reasonnavi {

#if defined(__GLIBC__)
namespace {

// The heap is grown by `bytes` in pieces below the mmap threshold (so that they come from the
// heap), each piece marked for transparent huge pages (madvise, a hint the kernel may ignore),
// then freed back to the heap, which keeps them (trim threshold): the first touch of each 2 MB
// then costs one page fault instead of 512. Nothing is touched here, so nothing becomes
// resident.
void ReserveHugePageHeap(std::size_t bytes, std::size_t piece) {
  constexpr std::size_t kHugePage = std::size_t{2} << 20;
  std::array<void*, 64> pieces{};
  const std::size_t count = std::min(pieces.size(), bytes / piece);
  for (std::size_t i = 0; i < count; ++i) {
    pieces[i] = std::malloc(piece);
    if (pieces[i] == nullptr) break;
    auto* at = static_cast<char*>(pieces[i]);
    const std::size_t skip =
        (kHugePage - reinterpret_cast<std::uintptr_t>(at) % kHugePage) % kHugePage;
    const std::size_t length = piece > skip ? (piece - skip) / kHugePage * kHugePage : 0;
    if (length > 0) madvise(at + skip, length, MADV_HUGEPAGE);
  }
  for (void* p : pieces) std::free(p);
}

}  // namespace
#endif

void KeepLargeBuffersOnHeap() {
#if defined(__GLIBC__)
  constexpr int kMmapThresholdBytes = 32 << 20;  // glibc's maximum on 64 bits.
  constexpr int kTrimThresholdBytes = 512 << 20;
  constexpr int kTopPadBytes = 64 << 20;
  constexpr std::size_t kHugePageHeapBytes = std::size_t{192} << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
  mallopt(M_TOP_PAD, kTopPadBytes);
  ReserveHugePageHeap(kHugePageHeapBytes, kMmapThresholdBytes / 2);
#endif
}

}  // namespace reasonnavi
