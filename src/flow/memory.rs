//! [`return_freed_memory`]: hand the heap's freed pages back to the operating system after a
//! large solve.
//!
//! Why: the big vectors of a solve are mapped and unmapped on their own, but glibc keeps the
//! freed medium-sized blocks (coarse multigrid levels, row and plane buffers of the rayon
//! workers) in its per-thread arenas. Over the three directions of one `calsim transport`
//! run that retained memory added to the next solve's peak: 256³ peaked at 3.98 GiB for x, y
//! and z against 3.33 GiB for x alone.

/// Release the free memory of every malloc arena (glibc `malloc_trim(0)`); a no-op elsewhere.
pub fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns pages of free chunks to the kernel; it touches no
    // memory that is in use and takes the allocator's own locks.
    unsafe {
        libc::malloc_trim(0);
    }
}
