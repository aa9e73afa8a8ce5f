// The heap settings of medmesh's programs (the command, the benchmarks): for a process that
// allocates a few hundred MB in steps and exits. Not for a library's callers: it changes malloc's
// behaviour for the whole process.
#pragma once

namespace medmesh {

/// Keeps freed memory in the heap (no separate mappings for large blocks, no trimming), so that a
/// later step reuses pages instead of touching fresh ones. With MEDMESH_HUGE_PAGES=1 it also grows
/// the heap once by a large reservation (address space only) where the kernel is asked for
/// transparent huge pages (madvise mode): fewer page faults (a 100k-segment medial axis from about
/// 85k to about 5k), but each first touch clears 2 MB, and on the 2-core VMs measured on 2026-12-24
/// that cost more than it saved (off by default). Does nothing that fails where the kernel offers
/// no huge pages or the heap cannot grow.
/// Call once, first thing in main().
void configure_process_heap();

}  // namespace medmesh
