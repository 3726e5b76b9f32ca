#pragma once
/// \file allocator.h
/// Process-wide tuning of the C allocator, called first by the rfeps executable and the benchmarks.
///
/// glibc serves blocks above its mmap threshold (128 KiB at start, raised dynamically up to
/// 32 MiB as such blocks are freed) with fresh mmap pages, zeroed by the kernel on first touch,
/// and returns freed heap tops to the system above its trim threshold. The stages allocate and
/// free arrays of several MiB per call (neighbourhood transposes, per-point matrices, L-BFGS
/// vectors), so with the defaults a stage's time depended on what ran before it in the process:
/// measured on step 1 of the 50K block (BM_Denoise, 2 threads), 117K page faults and 760 ms
/// clean when run alone, 47K and ~590 ms with the thresholds below.
/// RFEPS_DEFAULT_MALLOC=1 in the environment leaves glibc's defaults.

namespace rfeps {

/// Sets the mmap threshold to 256 MiB and the trim threshold to 512 MiB (glibc only; elsewhere
/// and with RFEPS_DEFAULT_MALLOC=1 it does nothing). Returns whether it changed anything.
bool tune_allocator();

}  // namespace rfeps
