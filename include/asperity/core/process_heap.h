#pragma once
// Heap settings for an executable that owns its process (the asperity CLI), never for a
// library's host: a Python interpreter or an application embedding asperity keeps its own.

namespace asperity {

/// Sets glibc's malloc for one short run that allocates a few large arrays and frees them at
/// the end, and asks for transparent huge pages for the heap's first 64 MiB. Call it once, at
/// the start of main, before the work allocates. What it changes (docs/benchmarks.md,
/// "The heap of the CLI"):
///   - blocks from 4 MiB (detail::kHugePageAdviceMin) are always mapped on their own, where
///     the hot arrays' own advice reaches them; smaller ones always come from the heap (glibc's
///     threshold otherwise moves with the blocks freed, up to 32 MiB);
///   - the heap grows by 64 MiB at a time and gives memory back only above 128 MiB free at
///     its top, so it is one mapping that the advice covers, not grown and shrunk per array;
///   - that first 64 MiB is advised MADV_HUGEPAGE: a mesh of 40K vertices (arrays of ≈ 1 MB,
///     too small for the per-array advice) then faults 2 MiB pages, a quarter of its page
///     faults, where each fault costs ≈ 4 µs on a virtual machine.
/// Changes no result; does nothing off glibc or Linux, nor when THP is "never"; never fails.
void tune_process_heap() noexcept;

}  // namespace asperity
