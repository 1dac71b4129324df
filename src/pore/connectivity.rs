//! Pore voxels connected across the domain along one axis (closed pores and
//! dead-end clusters that do not percolate are removed).
//!
//! Components are found by a flood fill with 6-connectivity; an axis marked
//! periodic wraps. [`connected_fluid_axes`] answers several axes of one periodicity with one
//! fill (the components are the same, only which of them percolate differs).
//!
//! Percolation along the flow axis:
//!
//! - non-periodic flow axis: the component touches both the first and the last
//!   layer;
//! - periodic flow axis: the component connects to its own periodic image, i.e.
//!   the flood fill reaches one voxel with two different wrap counts along the
//!   axis (a loop of non-zero winding). Touching both end layers is not enough:
//!   a cluster can touch both ends without carrying any flow around the loop.

use crate::model::{Axis, VoxelGrid};

/// Mask (x fastest, like `grid.solid`) of the pore voxels that percolate along `axis`.
pub fn connected_fluid(grid: &VoxelGrid, axis: Axis, periodic: [bool; 3]) -> Vec<bool> {
    connected_fluid_axes(grid, &[axis], periodic)
        .pop()
        .expect("one mask per axis")
}

/// [`connected_fluid`] for several axes of one periodicity in one flood fill (the
/// components do not depend on the axis, only which of them percolate): one mask per entry
/// of `axes`, each equal to `connected_fluid(grid, axis, periodic)`.
pub fn connected_fluid_axes(
    grid: &VoxelGrid,
    axes: &[Axis],
    periodic: [bool; 3],
) -> Vec<Vec<bool>> {
    let n = grid.shape;
    let len = grid.len();
    let tracked: Vec<usize> = axes.iter().map(|a| a.index()).collect();
    const UNSEEN: u32 = u32::MAX;
    let mut label = vec![UNSEEN; len];
    // Wrap count of each voxel along each tracked axis (relative to its component's start).
    let mut shift = vec![0i32; len * tracked.len()];
    let mut keep = vec![vec![false; len]; tracked.len()];
    let mut stack: Vec<usize> = Vec::new();
    let mut members: Vec<usize> = Vec::new();
    let mut next_label = 0u32;
    let m = tracked.len();
    for startv in 0..len {
        if grid.solid[startv] || label[startv] != UNSEEN {
            continue;
        }
        let lab = next_label;
        next_label += 1;
        label[startv] = lab;
        stack.clear();
        members.clear();
        stack.push(startv);
        let (mut low, mut high, mut wraps) = (vec![false; m], vec![false; m], vec![false; m]);
        while let Some(v) = stack.pop() {
            members.push(v);
            let c = grid.coords(v);
            for (t, &a) in tracked.iter().enumerate() {
                low[t] |= c[a] == 0;
                high[t] |= c[a] + 1 == n[a];
            }
            for b in 0..3 {
                for up in [false, true] {
                    let mut d = c;
                    // Crossing the periodic seam of axis b: the wrap count along b changes.
                    let mut seam = 0i32;
                    if up {
                        if c[b] + 1 == n[b] {
                            if !periodic[b] {
                                continue;
                            }
                            d[b] = 0;
                            seam = 1;
                        } else {
                            d[b] += 1;
                        }
                    } else if c[b] == 0 {
                        if !periodic[b] {
                            continue;
                        }
                        d[b] = n[b] - 1;
                        seam = -1;
                    } else {
                        d[b] -= 1;
                    }
                    let w = grid.index(d[0], d[1], d[2]);
                    if grid.solid[w] {
                        continue;
                    }
                    let first = label[w] == UNSEEN;
                    if first {
                        label[w] = lab;
                        stack.push(w);
                    }
                    for (t, &a) in tracked.iter().enumerate() {
                        let s = shift[v * m + t] + if a == b { seam } else { 0 };
                        if first {
                            shift[w * m + t] = s;
                        } else if shift[w * m + t] != s {
                            wraps[t] = true;
                        }
                    }
                }
            }
        }
        for (t, &a) in tracked.iter().enumerate() {
            let percolates = if periodic[a] {
                wraps[t]
            } else {
                low[t] && high[t]
            };
            if percolates {
                for &v in &members {
                    keep[t][v] = true;
                }
            }
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_from(
        shape: [usize; 3],
        mut solid: impl FnMut(usize, usize, usize) -> bool,
    ) -> VoxelGrid {
        let mut g = VoxelGrid::new_pore(shape, 1e-6);
        for k in 0..shape[2] {
            for j in 0..shape[1] {
                for i in 0..shape[0] {
                    let idx = g.index(i, j, k);
                    g.solid[idx] = solid(i, j, k);
                }
            }
        }
        g
    }

    #[test]
    fn closed_pore_is_removed() {
        // Solid block with one open channel along x and one isolated cavity.
        let g = grid_from([8, 8, 8], |i, j, k| {
            let channel = j == 2 && k == 2;
            let cavity = (5..7).contains(&i) && (5..7).contains(&j) && (5..7).contains(&k);
            !(channel || cavity)
        });
        let m = connected_fluid(&g, Axis::X, [true, true, true]);
        assert_eq!(m.iter().filter(|v| **v).count(), 8);
        assert!(!m[g.index(5, 5, 5)]);
        // The channel does not percolate along y or z.
        assert!(connected_fluid(&g, Axis::Y, [true; 3]).iter().all(|v| !v));
        assert!(connected_fluid(&g, Axis::Z, [true, true, false])
            .iter()
            .all(|v| !v));
    }

    #[test]
    fn periodic_flow_axis_needs_a_winding_loop() {
        // Two pore voxels at x = 0 and x = n − 1, joined only through the periodic
        // seam: one cluster touching both end layers, but no loop around x.
        let n = 6;
        let g = grid_from([n, 2, 1], |i, j, _| !(j == 0 && (i == 0 || i == n - 1)));
        let m = connected_fluid(&g, Axis::X, [true, false, false]);
        assert!(m.iter().all(|v| !v), "{m:?}");
        // The whole row open: the loop closes with winding 1.
        let g = grid_from([n, 2, 1], |_, j, _| j != 0);
        let m = connected_fluid(&g, Axis::X, [true, false, false]);
        assert_eq!(m.iter().filter(|v| **v).count(), n);
        // Without the seam the same row spans x from the first to the last layer.
        let m = connected_fluid(&g, Axis::X, [false, false, false]);
        assert_eq!(m.iter().filter(|v| **v).count(), n);
    }

    #[test]
    fn one_fill_for_several_axes_equals_one_fill_per_axis() {
        // White-noise pores (36 %, near the site-percolation threshold of 31 %).
        let mut s = 5u64;
        let g = grid_from([9, 7, 8], |_, _, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 40) % 100 < 64
        });
        for periodic in [[true; 3], [true, false, true], [false, false, false]] {
            let all = connected_fluid_axes(&g, &Axis::ALL, periodic);
            for (axis, mask) in Axis::ALL.into_iter().zip(&all) {
                assert_eq!(
                    *mask,
                    connected_fluid(&g, axis, periodic),
                    "{axis} {periodic:?}"
                );
            }
            let counts: Vec<usize> = all
                .iter()
                .map(|m| m.iter().filter(|v| **v).count())
                .collect();
            // This image percolates along some axes and not others for every periodicity, so
            // each axis' own wrap and end-layer tracking is exercised.
            assert!(
                counts.iter().any(|c| *c > 0) && counts.iter().any(|c| *c != counts[0]),
                "{periodic:?}: {counts:?}"
            );
        }
    }

    #[test]
    fn channel_wrapping_laterally_percolates() {
        // A diagonal staircase along x that only connects through the periodic y seam.
        let g = grid_from([4, 4, 1], |i, j, _| j != i);
        // Diagonal pores are not 6-connected: nothing percolates.
        assert!(connected_fluid(&g, Axis::X, [true, true, true])
            .iter()
            .all(|v| !v));
        let g = grid_from([4, 4, 1], |i, j, _| !(j == i || j == (i + 1) % 4));
        let m = connected_fluid(&g, Axis::X, [true, true, true]);
        assert_eq!(m.iter().filter(|v| **v).count(), 8);
    }
}
