//! Pore space from packings: geometric porosity against an independent Monte
//! Carlo estimate (overlaps and periodic images), a 9-sphere clump against its
//! exact union volume, voxel porosity converging to the geometric one, the
//! connected porosity per direction and the `solid.npy` mask. The ignored test
//! prints the voxel-size convergence table of docs/validation-openfoam.md.

use calsim::io::image::{read_image, write_npy_mask, ImageOptions};
use calsim::model::{Body, ClumpLayout, Packing, Sphere};
use calsim::pore::{geometric_porosity, summarise, voxelise};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` spheres of diameter `d` at random (overlapping) positions in a box of side
/// `side` with a bed of height `height`; centres may poke through the plates.
fn random_packing(n: usize, d: f64, side: f64, height: f64, seed: u64) -> Packing {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let spheres = (0..n)
        .map(|i| Sphere {
            id: i as u64,
            body: None,
            radius_m: 0.5 * d * rng.random_range(0.8..1.2),
            position_m: [
                rng.random_range(0.0..side),
                rng.random_range(0.0..side),
                rng.random_range(-0.2 * d..height + 0.2 * d),
            ],
            velocity_m_s: [0.0; 3],
        })
        .collect();
    Packing::of_spheres("test", [side, side, 2.0 * height], height, spheres)
}

/// Monte Carlo porosity: fraction of random points in no sphere (or periodic image).
fn monte_carlo(p: &Packing, samples: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let (lx, ly) = (p.box_m[0], p.box_m[1]);
    let mut pore = 0usize;
    for _ in 0..samples {
        let x = [
            rng.random_range(0.0..lx),
            rng.random_range(0.0..ly),
            rng.random_range(p.bottom_z_m..p.top_z_m),
        ];
        let inside = p.spheres.iter().any(|s| {
            let mut dx = (x[0] - s.position_m[0]).abs() % lx;
            dx = dx.min(lx - dx);
            let mut dy = (x[1] - s.position_m[1]).abs() % ly;
            dy = dy.min(ly - dy);
            let dz = x[2] - s.position_m[2];
            dx * dx + dy * dy + dz * dz <= s.radius_m * s.radius_m
        });
        pore += usize::from(!inside);
    }
    pore as f64 / samples as f64
}

#[test]
fn geometric_porosity_matches_monte_carlo() {
    let p = random_packing(60, 8e-6, 40e-6, 30e-6, 1);
    let (eps, how) = geometric_porosity(&p);
    let samples = 100_000;
    let mc = monte_carlo(&p, samples);
    let sigma = (mc * (1.0 - mc) / samples as f64).sqrt();
    eprintln!("geometric {eps:.5} ({how}); Monte Carlo {mc:.5} ± {sigma:.5}");
    assert!((eps - mc).abs() < 4.0 * sigma, "{eps} vs {mc} ± {sigma}");
    assert!(eps > 0.2 && eps < 0.9);
}

#[test]
fn clump_volume_is_counted_once() {
    let layout = ClumpLayout::ellipsoid(8e-6, 2.0, 9).unwrap();
    let centre = [20e-6, 20e-6, 15e-6];
    // Tilted 30° about y: the clump stays inside the bed.
    let t = 30f64.to_radians() / 2.0;
    let q = [t.cos(), 0.0, t.sin(), 0.0];
    let body = Body {
        id: 0,
        centre_m: centre,
        quaternion: q,
        velocity_m_s: [0.0; 3],
        angular_velocity_rad_s: [0.0; 3],
        semi_axes_m: layout.semi_axes_m,
    };
    let axis = body.long_axis();
    let spheres = layout
        .spheres
        .iter()
        .enumerate()
        .map(|(i, s)| Sphere {
            id: i as u64,
            body: Some(0),
            radius_m: s.radius_m,
            position_m: [0, 1, 2].map(|c| centre[c] + axis[c] * s.offset_m[0]),
            velocity_m_s: [0.0; 3],
        })
        .collect();
    let mut p = random_packing(0, 1.0, 40e-6, 30e-6, 0);
    p.spheres = spheres;
    p.bodies = vec![body];
    let (eps, _) = geometric_porosity(&p);
    let want = 1.0 - layout.clump_volume_m3 / (40e-6 * 40e-6 * 30e-6);
    assert!((eps - want).abs() < 1e-4, "{eps} vs {want}");
    let g = voxelise(&p, 0.25e-6).unwrap();
    assert!(
        (g.porosity() - want).abs() < 1e-3,
        "voxel {} vs {want}",
        g.porosity()
    );
}

#[test]
fn summary_and_solid_mask() {
    let p = random_packing(60, 8e-6, 40e-6, 30e-6, 2);
    let (s, g) = summarise(&p, 1e-6).unwrap();
    assert_eq!(g.shape, [40, 40, 30]);
    assert!((s.porosity_voxel - s.porosity).abs() < 0.01, "{s:?}");
    for d in ["x", "y", "z"] {
        let c = s.connected_porosity[d];
        assert!(c > 0.0 && c <= s.porosity_voxel + 1e-12, "{d}: {c}");
    }
    let json = serde_json::to_string(&s).unwrap();
    assert!(json.contains("porosity_method"));
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("pore/0/solid.npy");
    write_npy_mask(&g, &path).unwrap();
    let back = read_image(&path, &ImageOptions::default()).unwrap();
    assert_eq!(back.solid, g.solid);
}

/// The porosity voxel-size convergence table (docs/validation-openfoam.md):
/// `cargo test --test pore_packing -- --ignored --nocapture`.
#[test]
#[ignore]
fn porosity_voxel_convergence_table() {
    let d = 8e-6;
    let p = random_packing(150, d, 60e-6, 40e-6, 3);
    let (eps, how) = geometric_porosity(&p);
    println!();
    println!();
    println!("geometric porosity {eps:.5} ({how})\n");
    println!("| voxel size | d/h | voxels | voxel porosity | difference |");
    println!("|---|---|---|---|---|");
    for per_d in [4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0] {
        let g = voxelise(&p, d / per_d).unwrap();
        println!(
            "| {:.3} µm | {per_d} | {}x{}x{} | {:.5} | {:+.5} |",
            g.voxel_size_m * 1e6,
            g.shape[0],
            g.shape[1],
            g.shape[2],
            g.porosity(),
            g.porosity() - eps
        );
    }
}
