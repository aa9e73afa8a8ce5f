// The heap settings of medmesh's programs (the command, the benchmarks): for a process that
// allocates a few hundred MB in steps and exits. Not for a library's callers: it changes malloc's
// behaviour for the whole process.
#pragma once

namespace medmesh {

/// Keeps freed memory in the heap (no separate mappings for large blocks, no trimming), so that a
/// later step reuses pages instead of touching fresh ones, and grows the heap once by a large
/// reservation (address space only) where the kernel is asked for transparent huge pages (madvise
/// mode, the usual default). On a virtual machine page faults are dear: a 100k-segment medial axis
/// goes from about 85k of them to about 5k; CGAL's triangulation of a 300k-cell solid faults its
/// cell array in at about a tenth of its time otherwise. Does nothing that fails where the kernel
/// offers no huge pages or the heap cannot grow. MEDMESH_NO_HUGE_PAGES=1 leaves out the huge pages.
/// Call once, first thing in main().
void configure_process_heap();

}  // namespace medmesh
