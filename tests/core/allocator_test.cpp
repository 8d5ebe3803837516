// KeepLargeBuffersOnHeap must change glibc's allocator, not compile to nothing: a 20 MB buffer
// (above glibc's default mmap threshold of 128 KB, below the 32 MB set) comes from the heap.
// (Before the fix the function tested __GLIBC__ before any libc header and did nothing.)
#include "reasonnavi/core/allocator.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace reasonnavi {
namespace {

#if defined(__GLIBC__)
TEST(KeepLargeBuffersOnHeap, LargeBuffersComeFromTheHeap) {
  KeepLargeBuffersOnHeap();
  const std::size_t mapped_before = mallinfo2().hblkhd;  // Bytes in mmap-ed chunks.
  constexpr std::size_t kBytes = std::size_t{20} << 20;
  // Touched through a volatile pointer, so that the compiler cannot elide the allocation.
  auto* buffer = static_cast<volatile char*>(std::malloc(kBytes));
  ASSERT_NE(buffer, nullptr);
  for (std::size_t i = 0; i < kBytes; i += 4096) buffer[i] = 1;
  const std::size_t mapped_after = mallinfo2().hblkhd;
  std::free(const_cast<char*>(buffer));
  EXPECT_LT(mapped_after, mapped_before + kBytes) << "the 20 MB buffer was mmap-ed";
}
#endif

}  // namespace
}  // namespace reasonnavi
