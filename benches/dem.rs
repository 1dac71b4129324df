//! Native DEM throughput: sphere-steps per second on a settled-density bed.
//! `cargo bench --bench dem` (criterion). Each iteration advances 100 steps of a
//! bed of 137 spheres of 10 µm (the seed's `sphere-10um` set) after insertion
//! and 20 000 settling steps, bonds on; or of 102 nine-sphere ellipsoids.

use calsim::dem::params::Shape;
use calsim::dem::system::System;
use calsim::dem::{settle, DemParams};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn bed(p: &DemParams) -> System {
    let (ts, counts, _) = settle::templates(p).unwrap();
    let mut sys = calsim::dem::new_system(p, &ts);
    let top = settle::insert(&mut sys, p, &ts, &counts).unwrap();
    sys.gravity = p.gravity_m_s2 * p.settle_gravity_scale;
    sys.plates.top_z = top + 20e-6;
    sys.invalidate();
    for _ in 0..20_000 {
        sys.step();
    }
    sys
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dem_step");
    g.sample_size(10);
    let spheres = DemParams::default();
    let mut ellipsoids = DemParams::default();
    ellipsoids.particles.count = 102;
    ellipsoids.particles.shape = Shape::Ellipsoid {
        aspect_ratio: 1.5,
        spheres: 9,
    };
    for (name, p) in [("sphere-10um", spheres), ("ellipsoid-10um", ellipsoids)] {
        let mut sys = bed(&p);
        g.throughput(Throughput::Elements(100 * sys.bodies.n_atoms() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                for _ in 0..100 {
                    sys.step();
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
