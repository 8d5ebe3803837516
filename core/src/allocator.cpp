#include "reasonnavi/core/allocator.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace reasonnavi {

void KeepLargeBuffersOnHeap() {
#if defined(__GLIBC__)
  constexpr int kMmapThresholdBytes = 256 << 20;
  constexpr int kTrimThresholdBytes = 512 << 20;
  constexpr int kTopPadBytes = 64 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
  mallopt(M_TOP_PAD, kTopPadBytes);
#endif
}

}  // namespace reasonnavi
