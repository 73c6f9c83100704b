#pragma once
// A process-wide allocator policy for executables (the engine never calls it itself).
//
// glibc returns a freed block above its mmap threshold (128 KiB at first) to the kernel and trims
// the heap's top above 128 KiB, so the next allocation of that size touches fresh pages again. On
// this project's machines (virtual machines) a page fault costs microseconds: a stiffness probe's
// KLU factorisation at 1024 particles took 10.5 ms cold and 4.4 ms with freed memory kept
// (docs/stiffness.md, "Run time"). retain_freed_memory() raises both thresholds so that freed
// memory is reused by the process instead (mallopt(3): M_MMAP_THRESHOLD, M_TRIM_THRESHOLD).
// The cost is memory that stays mapped after its peak use.
namespace granbend {

void retain_freed_memory();

}  // namespace granbend
