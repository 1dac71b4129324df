//! End to end on a small voxelised packing: x and y periodic, z inlet-outlet
//! between the plates, through `transport_image` with the OpenFOAM engine —
//! what `calsim run --flow openfoam` does per degree and direction.

use calsim::engine::openfoam::OpenFoamSolver;
use calsim::engine::tools;
use calsim::metrics::transport::{transport_image, TransportOptions};
use calsim::model::{Axis, BoundaryKind, Packing, Sphere};
use calsim::pore::summarise;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn packing() -> Packing {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (side, height, d) = (24e-6, 20e-6, 8e-6);
    let spheres = (0..14)
        .map(|i| Sphere {
            id: i,
            body: None,
            radius_m: 0.5 * d,
            position_m: [
                rng.random_range(0.0..side),
                rng.random_range(0.0..side),
                rng.random_range(0.0..height),
            ],
            velocity_m_s: [0.0; 3],
        })
        .collect();
    Packing::of_spheres("test", [side, side, 2.0 * height], height, spheres)
}

#[test]
fn packing_in_three_directions() {
    if tools::require_or_skip("openfoam", "packing_in_three_directions").is_none() {
        return;
    }
    let (summary, grid) = summarise(&packing(), 1e-6).unwrap();
    assert_eq!(grid.shape, [24, 24, 20]);
    let d = tempfile::tempdir().unwrap();
    let opts = TransportOptions {
        boundary: [
            BoundaryKind::Periodic,
            BoundaryKind::Periodic,
            BoundaryKind::InletOutlet,
        ],
        reservoir_voxels: 3,
        workdir: Some(d.path().to_path_buf()),
        ..TransportOptions::default()
    };
    let r = transport_image(&grid, &opts, &OpenFoamSolver::default(), None).unwrap();
    eprintln!("{}", serde_json::to_string_pretty(&r).unwrap());
    for axis in Axis::ALL {
        let t = &r.directions[axis.name()];
        assert!(t.converged, "{axis}");
        assert!(t.permeability_m2 > 0.0, "{axis}");
        assert!((t.connected_porosity - summary.connected_porosity[axis.name()]).abs() < 1e-12);
        let ts = t.tortuosity_streamline.unwrap();
        let th = t.tortuosity_hydraulic.unwrap();
        assert!(ts > 1.0 && ts < 2.0, "{axis}: {ts}");
        assert!(
            (ts / th - 1.0).abs() < 0.05,
            "{axis}: streamline {ts} vs hydraulic {th}"
        );
        assert!(d.path().join(axis.name()).join("openfoam/Allrun").is_file());
    }
    assert_eq!(r.directions["z"].extra["boundary"], "inlet-outlet");
}
