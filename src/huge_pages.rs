//! [`HugePageAllocator`]: the system allocator, asking Linux for transparent huge pages on
//! large blocks. The `calsim` binary installs it as its global allocator.
//!
//! Why: the flow solvers sweep 7-point stencils over grids of up to 256³ nodes. A row's
//! neighbours one plane up or down lie n² elements away (256 KiB in `f32` at 256³), so every
//! stencil row touches five 4 KiB pages per vector and the TLB misses on most of them; the
//! first touch of each fresh page is a page fault besides. Debian's kernels default to
//! `transparent_hugepage=madvise`: a process gets 2 MiB pages only where it asks with
//! `madvise(MADV_HUGEPAGE)`. Asking for every block of at least [`MIN_ADVISED_BYTES`] cut
//! the CPU time of `calsim transport` on a 256³ image by about 5 % (side by side: −5.6 %
//! twice; `docs/performance.md`, the 256³ section).
//!
//! What it does: allocation, zeroed allocation and reallocation go to [`std::alloc::System`]
//! unchanged; a block of at least [`MIN_ADVISED_BYTES`] then has the 2 MiB-aligned part of
//! its address range advised. The advice only sets a flag on that address range: it changes
//! no content and no pointer, and a kernel without transparent huge pages refuses it
//! harmlessly (the result is ignored). Small blocks are left alone, so that the many small
//! allocations neither pay a system call nor round up to 2 MiB of memory. Elsewhere than on
//! Linux the allocator is the system allocator.

use std::alloc::{GlobalAlloc, Layout, System};

/// The size of a transparent huge page on x86-64 and (with 4 KiB base pages) aarch64.
pub const HUGE_PAGE_BYTES: usize = 2 << 20;

/// Blocks from this size on are advised (two huge pages: a smaller block rarely contains a
/// whole aligned huge page).
pub const MIN_ADVISED_BYTES: usize = 2 * HUGE_PAGE_BYTES;

/// The system allocator with huge-page advice on large blocks (see the module doc).
#[derive(Debug, Default, Clone, Copy)]
pub struct HugePageAllocator;

/// The 2 MiB-aligned part `[start, end)` of the block at `ptr` of `size` bytes, or `None`
/// when the block is smaller than [`MIN_ADVISED_BYTES`] (from that size on it always
/// contains a whole huge page).
pub fn advised_range(ptr: usize, size: usize) -> Option<(usize, usize)> {
    if ptr == 0 || size < MIN_ADVISED_BYTES {
        return None;
    }
    let start = ptr.checked_next_multiple_of(HUGE_PAGE_BYTES)?;
    let end = (ptr + size) / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
    (end > start).then_some((start, end))
}

/// Ask for huge pages on the aligned part of a block (a no-op for small blocks and off Linux).
fn advise(ptr: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if let Some((start, end)) = advised_range(ptr as usize, size) {
        // SAFETY: [start, end) lies inside the block just returned by the system allocator,
        // which this process owns; MADV_HUGEPAGE only marks the range as eligible for huge
        // pages (contents and mappings stay as they are). A failure (EINVAL without THP) is
        // harmless and ignored.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, size);
}

// SAFETY: every method forwards to `System` with the caller's arguments and returns its
// result unchanged; the advice afterwards touches no memory and keeps every block valid.
unsafe impl GlobalAlloc for HugePageAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on to `System`.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through this allocator with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `dealloc`; `new_size` is the caller's, checked by its contract.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        advise(p, new_size);
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_advised_range_is_the_aligned_interior_of_large_blocks() {
        let h = HUGE_PAGE_BYTES;
        assert_eq!(advised_range(0, 10 * h), None);
        assert_eq!(advised_range(h, MIN_ADVISED_BYTES - 1), None);
        assert_eq!(advised_range(h, MIN_ADVISED_BYTES), Some((h, 3 * h)));
        // Unaligned both ends: rounded inwards.
        assert_eq!(advised_range(h + 16, 3 * h), Some((2 * h, 4 * h)));
        // Two pages' worth, unaligned: one whole huge page inside.
        assert_eq!(advised_range(h + 16, 2 * h), Some((2 * h, 3 * h)));
    }

    /// The allocator's blocks are usable like the system's, and on Linux a large block lies
    /// in a mapping flagged for huge pages (`hg` in `/proc/self/smaps`) — skipped, with the
    /// reason printed, where the kernel has no transparent huge pages.
    #[test]
    fn a_large_block_is_zeroed_usable_and_advised() {
        let a = HugePageAllocator;
        let size = 8 * HUGE_PAGE_BYTES;
        let layout = Layout::from_size_align(size, 64).unwrap();
        // SAFETY: a non-zero layout; the block is written within its size and freed once.
        unsafe {
            let p = a.alloc_zeroed(layout);
            assert!(!p.is_null());
            let block = std::slice::from_raw_parts_mut(p, size);
            assert!(block.iter().all(|&b| b == 0));
            block[size - 1] = 7;
            let q = a.realloc(p, layout, 2 * size);
            assert!(!q.is_null());
            assert_eq!(*q.add(size - 1), 7);
            #[cfg(target_os = "linux")]
            check_flag(q as usize, 2 * size);
            a.dealloc(q, Layout::from_size_align(2 * size, 64).unwrap());
        }
    }

    #[cfg(target_os = "linux")]
    fn check_flag(ptr: usize, size: usize) {
        let thp = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled");
        match thp {
            Ok(s) if !s.contains("[never]") => {}
            other => {
                println!("skipped: no transparent huge pages on this kernel ({other:?})");
                return;
            }
        }
        let (start, _) = advised_range(ptr, size).unwrap();
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        let mut inside = false;
        for line in smaps.lines() {
            if let Some((range, _)) = line.split_once(' ') {
                if let Some((lo, hi)) = range.split_once('-') {
                    if let (Ok(lo), Ok(hi)) =
                        (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16))
                    {
                        inside = lo <= start && start < hi;
                        continue;
                    }
                }
            }
            if inside && line.starts_with("VmFlags:") {
                assert!(
                    line.split_whitespace().any(|f| f == "hg"),
                    "the mapping of the block is not advised: {line}"
                );
                return;
            }
        }
        panic!("the block at {start:#x} is in no mapping of /proc/self/smaps");
    }
}
