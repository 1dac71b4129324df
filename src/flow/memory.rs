//! Memory of the native solves: [`solve_peak_bytes`] estimates the peak of one direction
//! before anything is allocated, [`available_bytes`] reads what the system can give, and
//! [`return_freed_memory`] hands the heap's freed pages back after a large solve.
//!
//! The estimate is the Stokes MINRES phase, the largest of a direction (the diffusion solve
//! and the streamline tracer need less): a part per cell of the solved grid (the velocity and
//! pressure-Poisson multigrid hierarchies, three full-grid scratch buffers, the compact index
//! tables, the temporaries of BFBt and of the multigrid cycles, the image and its masks), a
//! part per unknown (open face or fluid cell: seven compact `f64` Krylov vectors and the
//! `f32` right-hand side, `src/flow/compact.rs`), and a fixed part: the process's own and
//! what a run over several directions holds on top of one direction's peak (see
//! [`BYTES_BASE`]). The byte counts per cell and unknown are those of docs/performance.md
//! ("Memory of the Stokes solve", 256³); "Memory estimate against measured peaks" there
//! checks the estimate against the peak RSS of `calsim transport` along x alone and along
//! x, y, z (`scripts/memory-estimate-check.sh`).
//!
//! Why `return_freed_memory`: the big vectors of a solve are mapped and unmapped on their
//! own, but glibc keeps the freed medium-sized blocks (coarse multigrid levels, row and plane
//! buffers of the rayon workers) in its per-thread arenas. Over the three directions of one
//! `calsim transport` run that retained memory added to the next solve's peak: 256³ peaked at
//! 3.98 GiB for x, y and z against 3.33 GiB for x alone. It does not undo all of it: glibc
//! raises its mmap threshold to the size of a freed mapped block (up to 32 MiB), so at
//! medium sizes, where a solve's vectors lie under that bound, the next direction's vectors
//! come from the arenas and a run over x, y and z still peaks above x alone
//! (docs/performance.md, "Memory estimate against measured peaks").

use crate::model::{Axis, VoxelGrid};

/// Bytes per cell of the solved grid that do not depend on the pore space.
const BYTES_PER_CELL: u64 = 112;
/// Bytes per unknown: seven compact `f64` vectors (MINRES' six and x) and the `f32` rhs.
const BYTES_PER_UNKNOWN: u64 = 7 * 8 + 4;
/// The fixed part: the process without a solve (code, thread stacks, allocator arenas) and
/// what a run over several directions adds to one direction's peak. `calsim transport`
/// checks the largest direction against the limit, but with two or more axes the kept
/// periodic system (`NativeStokes::keeping_system`) is held through the tracer and τ_f and
/// into the next direction's start, and glibc keeps some of the freed blocks under its mmap
/// threshold in its arenas. That excess is bounded rather than per cell (most of the
/// difference at 128³, little of it at 256³), so it goes here, where it does not inflate the
/// estimate of the large images the check is for.
const BYTES_BASE: u64 = 128 << 20;

/// Estimated peak bytes of a native solve of `grid` along `axis`, with `reservoir` open
/// layers added at each end (0 for a periodic drive): counts the pore cells and the open faces
/// (both cells pore, periodic sides) without allocating.
pub fn solve_peak_bytes(grid: &VoxelGrid, axis: Axis, reservoir: usize) -> u64 {
    let [nx, ny, nz] = grid.shape;
    let a = axis.index();
    let pore = |i: usize, j: usize, k: usize| !grid.solid[i + nx * (j + ny * k)];
    let mut unknowns: u64 = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if !pore(i, j, k) {
                    continue;
                }
                // The cell and its faces towards +x, +y, +z whose far cell is pore too.
                unknowns += 1
                    + u64::from(pore((i + 1) % nx, j, k))
                    + u64::from(pore(i, (j + 1) % ny, k))
                    + u64::from(pore(i, j, (k + 1) % nz));
            }
        }
    }
    // Reservoir layers are open: one cell and three faces per voxel.
    let section = (grid.shape.iter().product::<usize>() / grid.shape[a]) as u64;
    let reservoir_cells = 2 * reservoir as u64 * section;
    let cells = grid.solid.len() as u64 + reservoir_cells;
    unknowns += 4 * reservoir_cells;
    BYTES_BASE + BYTES_PER_CELL * cells + BYTES_PER_UNKNOWN * unknowns
}

/// The memory the system can give now (`MemAvailable` of `/proc/meminfo`), where known.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Release the free memory of every malloc arena (glibc `malloc_trim(0)`); a no-op elsewhere.
pub fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns pages of free chunks to the kernel; it touches no
    // memory that is in use and takes the allocator's own locks.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(shape: [usize; 3], solid: impl Fn(usize) -> bool) -> VoxelGrid {
        VoxelGrid {
            shape,
            voxel_size_m: 1.0,
            origin_m: [0.0; 3],
            solid: (0..shape.iter().product()).map(solid).collect(),
        }
    }

    #[test]
    fn open_box_counts_a_cell_and_three_faces_per_voxel() {
        let g = grid([4, 5, 6], |_| false);
        let cells = 120;
        assert_eq!(
            solve_peak_bytes(&g, Axis::X, 0),
            BYTES_BASE + BYTES_PER_CELL * cells + BYTES_PER_UNKNOWN * 4 * cells
        );
        // Two reservoirs of 2 layers of 5 × 6 voxels along x.
        let extra = 2 * 2 * 30;
        assert_eq!(
            solve_peak_bytes(&g, Axis::X, 2),
            BYTES_BASE + BYTES_PER_CELL * (cells + extra) + BYTES_PER_UNKNOWN * 4 * (cells + extra)
        );
    }

    #[test]
    fn solid_voxels_and_their_faces_are_no_unknowns() {
        // Alternate solid layers along x: pore cells keep only their y and z faces.
        let g = grid([4, 3, 3], |c| c % 4 % 2 == 1);
        let cells = 36;
        let pore = 18;
        assert_eq!(
            solve_peak_bytes(&g, Axis::Z, 0),
            BYTES_BASE + BYTES_PER_CELL * cells + BYTES_PER_UNKNOWN * 3 * pore
        );
    }
}
