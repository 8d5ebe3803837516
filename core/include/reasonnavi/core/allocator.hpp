// reasonnavi/core/allocator.hpp
//
// Process-wide allocator tuning for programs that own their process (the reasonnavi binary and
// the benchmarks that stand for it). Libraries never call this: it changes the whole process.
#pragma once

namespace reasonnavi {

// Preprocessing allocates and frees grid-sized buffers (distance maps, label images, masks) of
// several MB to tens of MB many times per map. glibc serves each allocation above its mmap
// threshold from fresh pages, which the kernel faults in and zeroes on first touch, and
// returns them on free. This raises the mmap threshold to 32 MB (glibc's maximum) and keeps
// up to 512 MB of freed memory in the heap, so those buffers are reused instead, and marks the
// first 192 MB of the heap for transparent huge pages (one fault per 2 MB; a hint the kernel may
// ignore). On the 3.5 Mpx PAL office map it cut `preprocess` CPU time by about a sixth
// (2.07 -> 1.73 s), at about a third more peak RSS (176 -> 243 MB; office_g 227 -> 299 MB)
// (bench/preprocess_whole.cpp, --glibc-malloc-defaults to compare). A no-op where glibc's
// mallopt is not available.
void KeepLargeBuffersOnHeap();

}  // namespace reasonnavi
