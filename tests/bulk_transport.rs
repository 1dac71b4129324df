//! Bulk transport numbers of a bed: the window measurement against periodic references, the
//! diffusive factor's ε convention, and the bulk columns of a real run.
//!
//! - An SC sphere array four cells tall between two plates: its bulk K (measured inside the
//!   bulk region of the confined solve) equals the periodic unit cell's K, along the bed and
//!   through it.
//! - A straight channel beside a closed pore: τ_f carries the image's pore fraction
//!   (TauFactor's ε), so τ_f = (channel + closed pore) / channel.
//! - A random medium periodic in x, y and z (overlapping spheres), three periods tall between
//!   plates: its bulk K equals the periodic cell's K along and through the bed. Unlike the SC
//!   array it has no symmetry plane at the cut, so the bulk numbers' z convention (slab
//!   pressures, reservoirs) is checked on a medium where flow through the bed is not a mirror
//!   image of flow along it.
//! - The demo bed at 0 %: the bulk K_zz / K_xy is nearer 1 than the confined one, and the
//!   resolution columns are present and finite.

mod common;

use calsim::case::presets::preset_case;
use calsim::case::FlowEngine;
use calsim::flow::NativeStokes;
use calsim::metrics::transport::{transport_image, TransportOptions};
use calsim::model::{Axis, Packing, Sphere, VoxelGrid};
use calsim::pore::bulk::{bulk_layers, BulkRule};
use calsim::workflow::flow_item::{run_flow, FlowItem};
use rand::{Rng, SeedableRng};

/// An SC array of spheres of solid fraction `c`, `cells_z` cells tall and 2 × 2 wide, cell
/// side `a`, between plates at the cell boundaries (the array's symmetry planes).
fn sc_bed(c: f64, a: f64, cells_z: usize) -> Packing {
    let r = (3.0 * c / (4.0 * std::f64::consts::PI)).cbrt() * a;
    let mut spheres = Vec::new();
    for k in 0..cells_z {
        for j in 0..2 {
            for i in 0..2 {
                let p = [
                    (i as f64 + 0.5) * a,
                    (j as f64 + 0.5) * a,
                    (k as f64 + 0.5) * a,
                ];
                spheres.push(Sphere::free(spheres.len() as u64, p, r));
            }
        }
    }
    let h = cells_z as f64 * a;
    Packing::of_spheres("test", [2.0 * a, 2.0 * a, 2.0 * h], h, spheres)
}

/// The periodic K of one SC unit cell along `axis`, on `n` voxels per side.
fn unit_cell_k(c: f64, a: f64, n: usize, axis: Axis) -> f64 {
    let (g, _) = common::flow::sc_array(n, c, a / n as f64);
    periodic_k(&g, axis)
}

/// The periodic K along `axis` of the grid (periodic in x, y and z).
fn periodic_k(grid: &VoxelGrid, axis: Axis) -> f64 {
    let opts = TransportOptions {
        axes: vec![axis],
        viscosity_pa_s: 3.2e-3,
        density_kg_m3: 1300.0,
        threads: 2,
        ..TransportOptions::default()
    };
    let solver = NativeStokes::new(Default::default());
    transport_image(grid, &opts, &solver, None)
        .unwrap()
        .directions[axis.name()]
    .permeability_m2
}

/// The bed's bulk K in `region` and its confined K along `axis`, from one native flow item
/// of `case`, for particles of diameter `d`.
fn bed_k(
    case: &calsim::case::Case,
    (grid, packing): (&VoxelGrid, &Packing),
    region: &calsim::model::BulkRegion,
    d: f64,
    axis: Axis,
) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let item = FlowItem {
        grid,
        axis,
        engine: FlowEngine::Native,
        dir: dir.path().to_path_buf(),
        log_dir: dir.path().to_path_buf(),
        threads: 2,
        packing: Some(packing),
        bulk: Some(region),
        diameter_m: d,
    };
    let (t, _) = run_flow(case, &item).unwrap();
    let bulk = t.bulk.expect("bulk numbers").permeability_m2.unwrap();
    (bulk, t.permeability_m2)
}

#[test]
fn sc_bed_bulk_k_equals_the_periodic_cell_along_and_through_the_bed() {
    let (c, a, n) = (0.216, 10e-6, 16);
    let packing = sc_bed(c, a, 4);
    let grid = calsim::pore::voxelise(&packing, a / n as f64).unwrap();
    assert_eq!(grid.shape, [32, 32, 64]);
    // Lengths in lattice cells: a window of whole cells (one cell off each plate) and end
    // slabs one cell thick, since a periodic medium's layer fluxes and pressures vary within
    // a cell and only whole periods average them exactly.
    let region = bulk_layers(&grid, a, &BulkRule::default());
    assert_eq!(region.z_layers, [16, 48]);
    assert!(region.too_thin.is_none(), "{region:?}");
    let mut case = preset_case("demo").unwrap();
    case.flow.resolution_check = false;
    // Staircase walls on both sides: the unit cell below is solved on its voxels, so the bed
    // must be too (sub-voxel walls move the walls and with them K, by about 2 % here).
    case.flow.subvoxel = false;
    for axis in [Axis::X, Axis::Z] {
        let (k_bulk, k_confined) = bed_k(&case, (&grid, &packing), &region, a, axis);
        let k_cell = unit_cell_k(c, a, n, axis);
        let rel = k_bulk / k_cell - 1.0;
        println!(
            "{axis}: bulk {k_bulk:.4e}, periodic cell {k_cell:.4e} ({:+.2} %), confined {:.4e}",
            100.0 * rel,
            k_confined
        );
        assert!(rel.abs() < 0.02, "{axis}: bulk {k_bulk} vs cell {k_cell}");
        // The confined value carries the walls (along the bed) or the reservoirs (through it).
        assert!(k_confined > 0.0);
    }
}

/// Centres of `n` overlapping spheres placed uniformly in a cube of side `period` (a Boolean
/// model: statistically isotropic, porosity exp(−n V / period³)).
fn boolean_centres(n: usize, period: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            [
                rng.random::<f64>() * period,
                rng.random::<f64>() * period,
                rng.random::<f64>() * period,
            ]
        })
        .collect()
}

/// The medium `periods` periods tall between plates at z = 0 and `periods · period`: every
/// sphere repeated along z (one image below and one above, so the plates cut the medium as
/// the periodic cell's own images continue it). x and y are periodic in the voxeliser.
fn stacked_bed(centres: &[[f64; 3]], r: f64, period: f64, periods: usize) -> Packing {
    let mut spheres = Vec::new();
    for k in -1..=periods as i64 {
        for c in centres {
            let p = [c[0], c[1], c[2] + k as f64 * period];
            spheres.push(Sphere::free(spheres.len() as u64, p, r));
        }
    }
    let h = periods as f64 * period;
    Packing::of_spheres("test", [period, period, 2.0 * h], h, spheres)
}

#[test]
fn random_bed_bulk_k_equals_the_periodic_cell_along_and_through_the_bed() {
    // Spheres of 10 µm at 12 voxels per diameter in a period of 4 diameters: porosity
    // exp(−1.05) ≈ 0.35, about that of the calendered beds' bulk.
    let (d, n_per_d, periods) = (10e-6, 12usize, 3usize);
    let period = 4.0 * d;
    let h = d / n_per_d as f64;
    let n = (1.05 * period.powi(3) / (std::f64::consts::PI / 6.0 * d.powi(3))).round() as usize;
    let mut case = preset_case("demo").unwrap();
    case.flow.resolution_check = false;
    // Staircase walls on both sides, as the periodic cell is solved on its voxels.
    case.flow.subvoxel = false;
    // A window of whole periods (half a period off each plate), so the layer average along
    // the bed is the cell's exactly; only the plates' disturbance and the z convention remain.
    let rule = BulkRule {
        margin_diameters: 2.0,
        ..BulkRule::default()
    };
    let mut worst: f64 = 0.0;
    for seed in 1..=2u64 {
        let centres = boolean_centres(n, period, seed);
        let bed = stacked_bed(&centres, d / 2.0, period, periods);
        let grid = calsim::pore::voxelise(&bed, h).unwrap();
        let m = (period / h).round() as usize;
        assert_eq!(grid.shape, [m, m, periods * m]);
        let region = bulk_layers(&grid, d, &rule);
        assert_eq!(region.z_layers, [m / 2, periods * m - m / 2]);
        // The periodic cell is the middle period of the bed's own voxels.
        let cell = VoxelGrid {
            shape: [m, m, m],
            voxel_size_m: h,
            origin_m: [0.0; 3],
            solid: grid.solid[m * m * m..2 * m * m * m].to_vec(),
        };
        for axis in Axis::ALL {
            let (k_bulk, k_confined) = bed_k(&case, (&grid, &bed), &region, d, axis);
            let k_cell = periodic_k(&cell, axis);
            let rel = k_bulk / k_cell - 1.0;
            println!(
                "seed {seed}, porosity {:.3}, {axis}: bulk {k_bulk:.4e}, periodic cell {k_cell:.4e} ({:+.2} %), confined {:.4e}",
                cell.porosity(),
                100.0 * rel,
                k_confined
            );
            worst = worst.max(rel.abs());
        }
    }
    assert!(worst < 0.03, "largest |bulk / periodic − 1| = {worst}");
}

#[test]
fn tortuosity_factor_counts_closed_pores_in_epsilon() {
    // A straight channel 4 × 4 voxels along x in a 16³ solid, plus a closed 4³ pore.
    let mut g = VoxelGrid {
        shape: [16, 16, 16],
        voxel_size_m: 1e-6,
        origin_m: [0.0; 3],
        solid: vec![true; 16 * 16 * 16],
    };
    for k in 2..6 {
        for j in 2..6 {
            for i in 0..16 {
                let idx = g.index(i, j, k);
                g.solid[idx] = false;
            }
        }
    }
    for k in 10..14 {
        for j in 10..14 {
            for i in 6..10 {
                let idx = g.index(i, j, k);
                g.solid[idx] = false;
            }
        }
    }
    let opts = TransportOptions {
        axes: vec![Axis::X],
        ..TransportOptions::default()
    };
    let solver = NativeStokes::new(Default::default());
    let factor: calsim::metrics::transport::FactorFn<'_> = &calsim::workflow::engines::factor_fn;
    let r = transport_image(&g, &opts, &solver, Some(factor)).unwrap();
    let tau = r.directions["x"].tortuosity_factor.unwrap();
    // ε = (256 + 64) / 4096, D_eff / D = 256 / 4096: τ_f = 320 / 256.
    assert!((tau - 1.25).abs() < 1e-3, "τ_f = {tau}");
}

#[test]
fn demo_bed_bulk_is_nearer_isotropic_than_confined_and_carries_error_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/demo.toml"),
    )
    .unwrap()
        + "\n[calendering]\ndegrees_pct = [0]\n";
    assert!(
        !text.contains("[calendering]\ndegrees_pct = [0, "),
        "{text}"
    );
    std::fs::write(&case, text).unwrap();
    let run = dir.path().join("run");
    for args in [
        vec![
            "prepare",
            case.to_str().unwrap(),
            "-o",
            run.to_str().unwrap(),
        ],
        vec!["run", run.to_str().unwrap(), "--quiet", "--jobs", "2"],
        vec!["collect", run.to_str().unwrap()],
    ] {
        let o = common::calsim(&args, dir.path());
        assert!(o.status.success(), "{args:?}: {}", common::text(&o));
    }
    let mut rdr = csv::Reader::from_path(run.join("results/results.csv")).unwrap();
    let head: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let row: Vec<String> = rdr
        .records()
        .next()
        .unwrap()
        .unwrap()
        .iter()
        .map(String::from)
        .collect();
    let get = |name: &str| -> f64 {
        let i = head
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        row[i]
            .parse()
            .unwrap_or_else(|_| panic!("{name} = {:?}", row[i]))
    };
    // K_zz over the mean of K_xx and K_yy, for the column suffix (bulk "_m2", confined
    // "_confined_m2").
    let ratio = |suffix: &str| {
        get(&format!("permeability_zz{suffix}"))
            / (0.5
                * (get(&format!("permeability_xx{suffix}"))
                    + get(&format!("permeability_yy{suffix}"))))
    };
    let bulk = ratio("_m2");
    let confined = ratio("_confined_m2");
    println!("demo at 0 %: K_zz / K_xy bulk {bulk:.3}, confined {confined:.3}");
    assert!(
        (bulk.ln()).abs() < (confined.ln()).abs(),
        "bulk {bulk} confined {confined}"
    );
    for axis in ["xx", "yy", "zz"] {
        let e = get(&format!("permeability_{axis}_rel_error"));
        assert!(e.is_finite() && e >= 0.0, "{axis}: {e}");
        let k = get(&format!("permeability_{axis}_extrapolated_m2"));
        assert!(k.is_finite() && k > 0.0, "{axis}: {k}");
    }
    let profile = std::fs::read_to_string(run.join("results/porosity_profile.csv")).unwrap();
    assert!(profile.lines().count() > 10, "{profile}");
    assert!(profile.contains(",true") && profile.contains(",false"));
}
