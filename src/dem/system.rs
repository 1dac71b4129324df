//! [`System`]: the state of one DEM simulation and its time step, read top to bottom:
//!
//! ```text
//! step():  kick (½Δt)  →  drift (positions, orientations, spheres)
//!          →  rebuild the pair list if a sphere moved more than skin/2
//!          →  forces: pairs, plates, bonds (each in parallel, one result per item)
//!          →  gather per sphere in a fixed order, then per body (+ gravity)
//!          →  kick (½Δt)
//! ```
//!
//! The parallel loops write one result per pair / sphere / bond (no atomics, no
//! shared accumulators) and the gathers sum in a fixed order, so the trajectory is
//! bit-identical for any number of threads (tested with 1 and 2 threads). With one
//! thread the results are added to their spheres as they are computed, in the same
//! per-sphere order as the gather (same bits, no per-step result vectors).

use rayon::prelude::*;

use super::bodies::{Bodies, Template};
use super::bonds::BondSet;
use super::contact::{
    self, BondKinematics, ContactKinematics, PairConstants, PairHistory, PairMaterial,
};
use super::integrator;
use super::neighbours::NeighbourList;
use super::params::DemParams;
use super::periodic::PeriodicBox;
use super::vec3::{add, cross, dot, norm, scale, sub, Quat, V3};
use super::walls::{Plate, Plates};

/// Force on i and torques on i and j of one pair or bond.
#[derive(Debug, Clone, Copy, Default)]
struct Contrib {
    f: V3,
    ti: V3,
    tj: V3,
}

/// Force and torque on one sphere from the plates, and its push on the top plate.
#[derive(Debug, Clone, Copy, Default)]
struct WallContrib {
    f: V3,
    t: V3,
    top_fz: f64,
}

/// One simulation.
#[derive(Debug, Clone)]
pub struct System {
    pub bodies: Bodies,
    pub neighbours: NeighbourList,
    pub bonds: BondSet,
    pub plates: Plates,
    pub pbox: PeriodicBox,
    /// Particle–particle contact.
    pub pair_material: PairMaterial,
    /// Particle density used for new bodies (after density scaling).
    pub density: f64,
    pub dt: f64,
    pub time: f64,
    pub steps: u64,
    /// Gravitational acceleration (downwards), m/s².
    pub gravity: f64,
    /// Force the particles exert on the top plate (positive = upwards), last step.
    pub top_force: f64,
    wall_history: Vec<[PairHistory; 2]>,
    parallel_min_atoms: usize,
    forces_valid: bool,
    kick: integrator::KickFactors,
    /// [`PairConstants`] of every listed pair, valid for the neighbour-list build and
    /// the material in `pair_consts_for`.
    pair_consts: Vec<PairConstants>,
    pair_consts_for: Option<(u64, PairMaterial)>,
    /// [`PairConstants`] of every sphere against the bottom and the top plate, valid for
    /// the number of spheres and the plate materials in `wall_consts_for`.
    wall_consts: Vec<[PairConstants; 2]>,
    wall_consts_for: Option<(usize, PairMaterial, PairMaterial)>,
    // Buffers reused from step to step (one result per pair / sphere / bond).
    pair_out: Vec<Contrib>,
    wall_out: Vec<WallContrib>,
    bond_out: Vec<Contrib>,
    atom_ft: Vec<(V3, V3)>,
}

impl System {
    /// An empty system with the materials, box and plates of `params`, time step `dt`.
    /// The plates start at z = 0 and z = `top_z`.
    pub fn new(params: &DemParams, dt: f64, top_z: f64) -> System {
        let c = &params.contact;
        let compat = params.liggghts_compat;
        let mut particle = params.particle;
        particle.density_kg_m3 = params.effective_density_kg_m3();
        System {
            bodies: Bodies::default(),
            neighbours: NeighbourList::new(1.0),
            bonds: BondSet::new(&params.bonds),
            plates: Plates {
                bottom_z: 0.0,
                top_z,
                top_vz: 0.0,
                bottom_material: PairMaterial::new(
                    &particle,
                    &params.bottom_plate,
                    &c.with(&params.bottom_plate_interaction),
                    compat,
                ),
                top_material: PairMaterial::new(
                    &particle,
                    &params.top_plate,
                    &c.with(&params.top_plate_interaction),
                    compat,
                ),
            },
            pbox: PeriodicBox {
                side: params.box_side_m,
            },
            pair_material: PairMaterial::new(&particle, &particle, c, compat),
            density: particle.density_kg_m3,
            dt,
            time: 0.0,
            steps: 0,
            gravity: params.gravity_m_s2,
            top_force: 0.0,
            wall_history: Vec::new(),
            parallel_min_atoms: params.parallel_min_atoms,
            forces_valid: false,
            kick: integrator::KickFactors::default(),
            pair_consts: Vec::new(),
            pair_consts_for: None,
            wall_consts: Vec::new(),
            wall_consts_for: None,
            pair_out: Vec::new(),
            wall_out: Vec::new(),
            bond_out: Vec::new(),
            atom_ft: Vec::new(),
        }
        .with_skin(params)
    }

    fn with_skin(mut self, params: &DemParams) -> System {
        // Skin relative to the smallest sphere of the set; refined when bodies are added.
        self.neighbours.skin = params.skin_ratio
            * 0.5
            * params
                .particles
                .sizes
                .iter()
                .map(|s| s.0)
                .fold(f64::INFINITY, f64::min);
        self
    }

    /// Add a body; returns its index.
    pub fn add_body(&mut self, t: &Template, pos: V3, quat: Quat, vel: V3, omega: V3) -> usize {
        let b = self
            .bodies
            .push(t, self.density, self.pbox.wrap(pos), quat, vel, omega);
        let (_, n) = self.bodies.atoms[b];
        self.wall_history
            .extend(std::iter::repeat_n([PairHistory::default(); 2], n as usize));
        self.forces_valid = false;
        b
    }

    /// Set the Verlet skin (metres).
    pub fn set_skin(&mut self, skin: f64) {
        self.neighbours.skin = skin;
        self.forces_valid = false;
    }

    /// Mark the forces stale (after changing positions, plates or gravity by hand).
    pub fn invalidate(&mut self) {
        self.forces_valid = false;
    }

    /// Compute the forces at the current state if they are stale. [`System::step`] does
    /// this itself; call it before moving a plate by hand so that the first half kick
    /// uses F(t) with the plate where it is at t (velocity Verlet), not where it will be.
    pub fn ensure_forces(&mut self) {
        if !self.forces_valid {
            integrator::refresh_atoms(&mut self.bodies, &self.pbox);
            self.compute_forces();
        }
    }

    /// The forces of the first half kick of LIGGGHTS' calendering (`liggghts_compat`;
    /// [`super::calender`] calls it before the first calendering step). In LIGGGHTS the
    /// first half kick of the calendering `run` moves every `fix multisphere` body
    /// without its plate contacts: `Verlet::setup` recomputes the forces, and `fix
    /// multisphere` sums its bodies' forces and torques in its `setup`, which comes
    /// before the new wall fix's `setup` (the decks define `fix ms` before the
    /// calendering walls). Measured on the 6c bed (docs/dem.md): with this the native
    /// body velocities after the first step match LIGGGHTS' to 2e-7 m/s, with the full
    /// F(t) to 1.3e-3 m/s, and the plate force up to 10 % follows LIGGGHTS' to 1 %. (At
    /// the later `run` starts the same emulation did not reproduce LIGGGHTS' plate
    /// force, so it is applied at the first only.) The setup does not advance contact
    /// histories (`shearupdate` off), so neither does this: the forces come from copies
    /// of the system. Bodies that are not clumps get the full F(t), as `fix nve/sphere`
    /// does. Without clumps this is [`System::ensure_forces`].
    pub fn liggghts_run_start(&mut self) {
        if !self.bodies.clump.iter().any(|&c| c) {
            self.ensure_forces();
            return;
        }
        let mut with = self.clone();
        with.invalidate();
        with.ensure_forces();
        let mut without = self.clone();
        without.plates.bottom_z = f64::NEG_INFINITY;
        without.plates.top_z = f64::INFINITY;
        without.invalidate();
        without.ensure_forces();
        for k in 0..self.bodies.n_bodies() {
            let src = if self.bodies.clump[k] {
                &without
            } else {
                &with
            };
            self.bodies.force[k] = src.bodies.force[k];
            self.bodies.torque[k] = src.bodies.torque[k];
        }
        self.bodies.aarm.clone_from(&with.bodies.aarm);
        self.bodies.apos.clone_from(&with.bodies.apos);
        self.bodies.avel.clone_from(&with.bodies.avel);
        self.forces_valid = true;
    }

    /// Forget the plate contacts' histories (tangential springs, plastic overlap).
    pub fn reset_plate_history(&mut self) {
        for h in &mut self.wall_history {
            *h = [PairHistory::default(); 2];
        }
    }

    /// Advance one velocity-Verlet step.
    pub fn step(&mut self) {
        self.ensure_forces();
        self.kick.update(&self.bodies, 0.5 * self.dt);
        integrator::kick_with(&mut self.bodies, &self.kick);
        integrator::drift(&mut self.bodies, self.dt, &self.pbox);
        self.compute_forces();
        integrator::kick_with(&mut self.bodies, &self.kick);
        self.time += self.dt;
        self.steps += 1;
    }

    /// Forces and torques on all bodies at the current positions and velocities.
    ///
    /// With one thread the pair and bond results are added to their two spheres as they
    /// are computed, walls first, then pairs, then bonds, each in list order: per sphere
    /// the same additions in the same order as the parallel path's gather over the
    /// incidence lists, so the sums are bit-identical. (Non-touching pairs and broken bonds
    /// are skipped; the gather adds their +0.0, which leaves a sum that started at +0.0
    /// unchanged.)
    pub fn compute_forces(&mut self) {
        let b = &self.bodies;
        if self.neighbours.needs_rebuild(&b.apos, &self.pbox) {
            self.neighbours
                .rebuild(&b.apos, &b.arad, &b.abody, &self.pbox);
        }
        let pm = self.pair_material;
        let nl = &mut self.neighbours;
        if self.pair_consts_for != Some((nl.builds, pm)) {
            self.pair_consts.clear();
            self.pair_consts.extend(nl.pairs.iter().map(|p| {
                let (i, j) = (p[0] as usize, p[1] as usize);
                let rs = b.arad[i] + b.arad[j];
                let (mi, mj) = (b.mass[b.abody[i] as usize], b.mass[b.abody[j] as usize]);
                PairConstants::new(&pm, b.arad[i] * b.arad[j] / rs, mi * mj / (mi + mj))
            }));
            self.pair_consts_for = Some((nl.builds, pm));
        }
        // A one-thread pool only adds hand-off latency (results are identical either way).
        let par = b.n_atoms() >= self.parallel_min_atoms && rayon::current_num_threads() > 1;
        let pbox = self.pbox;
        let dt = self.dt;

        // --- plates: one result per sphere ---
        let plates = self.plates;
        let wall_key = Some((b.n_atoms(), plates.bottom_material, plates.top_material));
        if self.wall_consts_for != wall_key {
            self.wall_consts.clear();
            self.wall_consts.extend((0..b.n_atoms()).map(|a| {
                let (r, m) = (b.arad[a], b.mass[b.abody[a] as usize]);
                [
                    PairConstants::new(&plates.bottom_material, r, m),
                    PairConstants::new(&plates.top_material, r, m),
                ]
            }));
            self.wall_consts_for = wall_key;
        }
        let wall_consts = &self.wall_consts;
        let wall_fn = |(a, h): (usize, &mut [PairHistory; 2])| -> WallContrib {
            let r = b.arad[a];
            let z = b.apos[a][2];
            let mut out = WallContrib::default();
            if z - r >= plates.bottom_z && z + r <= plates.top_z {
                h[0] = PairHistory::default();
                h[1] = PairHistory::default();
                return out;
            }
            let k = b.abody[a] as usize;
            for (side, plate) in [(0, Plate::Bottom), (1, Plate::Top)] {
                if let Some(f) = plates.contact_with(
                    plate,
                    b.apos[a],
                    r,
                    b.avel[a],
                    b.omega[k],
                    dt,
                    &wall_consts[a][side],
                    &mut h[side],
                ) {
                    out.f = add(out.f, f.force_i);
                    out.t = add(out.t, f.torque_i);
                    if side == 1 {
                        out.top_fz = -f.force_i[2];
                    }
                }
            }
            out
        };
        if par {
            self.wall_history
                .par_iter_mut()
                .enumerate()
                .with_min_len(64)
                .map(wall_fn)
                .collect_into_vec(&mut self.wall_out);
            self.top_force = self.wall_out.iter().map(|w| w.top_fz).sum();
        }

        // --- pairs: one result per pair ---
        let consts = &self.pair_consts;
        let pair_fn = |h: &mut PairHistory, p: &[u32; 2], c: &PairConstants| -> Option<Contrib> {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = pbox.separation(b.apos[i], b.apos[j]);
            let rs = b.arad[i] + b.arad[j];
            let dist2 = dot(d, d);
            if dist2 >= rs * rs {
                *h = PairHistory::default();
                return None;
            }
            let dist = dist2.sqrt();
            let n = scale(d, 1.0 / dist);
            let overlap = rs - dist;
            let (li, lj) = (b.arad[i] - 0.5 * overlap, b.arad[j] - 0.5 * overlap);
            let (bi, bj) = (b.abody[i] as usize, b.abody[j] as usize);
            let (wi, wj) = (b.omega[bi], b.omega[bj]);
            let vci = add(b.avel[i], cross(wi, scale(n, -li)));
            let vcj = add(b.avel[j], cross(wj, scale(n, lj)));
            let k = ContactKinematics {
                overlap,
                normal: n,
                r_eff: c.r_eff,
                m_eff: c.m_eff,
                lever_i: li,
                lever_j: lj,
                v_rel: sub(vci, vcj),
                omega_rel: sub(wi, wj),
                dt,
            };
            let f = contact::evaluate_with(&pm, &k, c, h);
            Some(Contrib {
                f: f.force_i,
                ti: f.torque_i,
                tj: f.torque_j,
            })
        };

        // --- bonds: one result per bond ---
        let unit = self.bonds.unit;
        let bond_fn = |s: &mut contact::BondState,
                       g: &contact::BondGeometry,
                       p: &[u32; 2]|
         -> Option<Contrib> {
            if s.broken {
                return None;
            }
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = pbox.separation(b.apos[i], b.apos[j]);
            let dist = norm(d);
            let n = scale(d, 1.0 / dist);
            let li = dist * b.arad[i] / (b.arad[i] + b.arad[j]);
            let lj = dist - li;
            let (bi, bj) = (b.abody[i] as usize, b.abody[j] as usize);
            let (wi, wj) = (b.omega[bi], b.omega[bj]);
            let vci = add(b.avel[i], cross(wi, scale(n, -li)));
            let vcj = add(b.avel[j], cross(wj, scale(n, lj)));
            let load = unit.step(
                g,
                s,
                &BondKinematics {
                    normal: n,
                    lever_i: li,
                    lever_j: lj,
                    v_rel: sub(vci, vcj),
                    omega_rel: sub(wi, wj),
                    dt,
                },
            );
            Some(Contrib {
                f: load.force_i,
                ti: load.torque_i,
                tj: load.torque_j,
            })
        };

        let bs = &mut self.bonds;
        let atom_ft = &mut self.atom_ft;
        if par {
            nl.history
                .par_iter_mut()
                .zip(nl.pairs.par_iter())
                .zip(consts.par_iter())
                .with_min_len(64)
                .map(|((h, p), c)| pair_fn(h, p, c).unwrap_or_default())
                .collect_into_vec(&mut self.pair_out);
            bs.state
                .par_iter_mut()
                .zip(bs.geometry.par_iter())
                .zip(bs.pairs.par_iter())
                .with_min_len(64)
                .map(|((s, g), p)| bond_fn(s, g, p).unwrap_or_default())
                .collect_into_vec(&mut self.bond_out);

            // --- gather per sphere, fixed order ---
            let (pair_out, bond_out, wall_out) = (&self.pair_out, &self.bond_out, &self.wall_out);
            let (nl, bs) = (&*nl, &*bs);
            let gather = |a: usize| -> (V3, V3) {
                let mut f = wall_out[a].f;
                let mut t = wall_out[a].t;
                let rows =
                    |start: &[u32], entries: &[u32], out: &[Contrib], f: &mut V3, t: &mut V3| {
                        if start.len() <= a + 1 {
                            return;
                        }
                        for &e in &entries[start[a] as usize..start[a + 1] as usize] {
                            let c = &out[(e >> 1) as usize];
                            if e & 1 == 0 {
                                *f = add(*f, c.f);
                                *t = add(*t, c.ti);
                            } else {
                                *f = sub(*f, c.f);
                                *t = add(*t, c.tj);
                            }
                        }
                    };
                rows(&nl.start, &nl.entries, pair_out, &mut f, &mut t);
                rows(&bs.start, &bs.entries, bond_out, &mut f, &mut t);
                (f, t)
            };
            (0..b.n_atoms())
                .into_par_iter()
                .with_min_len(64)
                .map(gather)
                .collect_into_vec(atom_ft);
        } else {
            // Plates straight into the per-sphere sums (their first terms). The top-plate
            // force is summed as `Iterator::sum` would (its start value, every sphere's
            // term in order), so it has the parallel path's bits. A sphere clear of both
            // plates is handled here: through `wall_fn` its zero result went through the
            // stack (a quarter of a multi-sphere step, most spheres being clear).
            let zero = ([0.0; 3], [0.0; 3]);
            atom_ft.clear();
            atom_ft.resize(b.n_atoms(), zero);
            let mut top: f64 = std::iter::empty::<f64>().sum();
            for (a, (h, ft)) in self
                .wall_history
                .iter_mut()
                .zip(atom_ft.iter_mut())
                .enumerate()
            {
                let (r, z) = (b.arad[a], b.apos[a][2]);
                if z - r >= plates.bottom_z && z + r <= plates.top_z {
                    *h = [PairHistory::default(); 2];
                    top += 0.0;
                    continue;
                }
                let w = wall_fn((a, h));
                *ft = (w.f, w.t);
                top += w.top_fz;
            }
            self.top_force = top;
            // The pair list is sorted by its first sphere: the run of pairs of sphere i
            // sums into locals, stored once (i is not the second sphere of any pair in
            // its run, so no addition is reordered).
            let mut run: Option<(usize, V3, V3)> = None;
            for ((h, p), c) in nl.history.iter_mut().zip(&nl.pairs).zip(consts) {
                let Some(out) = pair_fn(h, p, c) else {
                    continue;
                };
                let (i, j) = (p[0] as usize, p[1] as usize);
                let (mut fi, mut ti) = match run {
                    Some((r, f, t)) if r == i => (f, t),
                    _ => {
                        if let Some((r, f, t)) = run {
                            atom_ft[r] = (f, t);
                        }
                        atom_ft[i]
                    }
                };
                fi = add(fi, out.f);
                ti = add(ti, out.ti);
                run = Some((i, fi, ti));
                let (fj, tj) = &mut atom_ft[j];
                *fj = sub(*fj, out.f);
                *tj = add(*tj, out.tj);
            }
            if let Some((r, f, t)) = run {
                atom_ft[r] = (f, t);
            }
            for ((s, g), p) in bs.state.iter_mut().zip(&bs.geometry).zip(&bs.pairs) {
                if let Some(c) = bond_fn(s, g, p) {
                    let (i, j) = (p[0] as usize, p[1] as usize);
                    let (fi, ti) = &mut atom_ft[i];
                    *fi = add(*fi, c.f);
                    *ti = add(*ti, c.ti);
                    let (fj, tj) = &mut atom_ft[j];
                    *fj = sub(*fj, c.f);
                    *tj = add(*tj, c.tj);
                }
            }
        }

        // --- per body ---
        let g = self.gravity;
        let b = &mut self.bodies;
        for k in 0..b.n_bodies() {
            let (s, n) = b.atoms[k];
            let mut f = [0.0, 0.0, -g * b.mass[k]];
            let mut t = [0.0; 3];
            for (a, &(fa, ta)) in self
                .atom_ft
                .iter()
                .enumerate()
                .skip(s as usize)
                .take(n as usize)
            {
                f = add(f, fa);
                t = add(add(t, ta), cross(b.aarm[a], fa));
            }
            b.force[k] = f;
            b.torque[k] = t;
        }
        self.forces_valid = true;
    }

    /// Kinetic energy of all bodies.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies.kinetic_energy()
    }

    /// Gravitational potential energy Σ m g z.
    pub fn gravity_energy(&self) -> f64 {
        (0..self.bodies.n_bodies())
            .map(|k| self.bodies.mass[k] * self.gravity * self.bodies.pos[k][2])
            .sum()
    }

    /// Elastic energy of the contacts, Σ k1 δⁿ⁺¹/(n+1): exact for an elastic contact
    /// (λ_p = 0, no adhesion), used by the energy-conservation test.
    pub fn elastic_energy(&self) -> f64 {
        let b = &self.bodies;
        let e = |m: &PairMaterial, r_eff: f64, d: f64| {
            m.k1(r_eff) * d.powf(m.exponent + 1.0) / (m.exponent + 1.0)
        };
        let mut sum = 0.0;
        for p in &self.neighbours.pairs {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = norm(self.pbox.separation(b.apos[i], b.apos[j]));
            let ov = b.arad[i] + b.arad[j] - d;
            if ov > 0.0 {
                sum += e(
                    &self.pair_material,
                    b.arad[i] * b.arad[j] / (b.arad[i] + b.arad[j]),
                    ov,
                );
            }
        }
        for a in 0..b.n_atoms() {
            let r = b.arad[a];
            let z = b.apos[a][2];
            let ob = r - (z - self.plates.bottom_z);
            if ob > 0.0 {
                sum += e(&self.plates.bottom_material, r, ob);
            }
            let ot = r - (self.plates.top_z - z);
            if ot > 0.0 {
                sum += e(&self.plates.top_material, r, ot);
            }
        }
        sum
    }

    /// Total angular momentum about the origin, Σ (x × m v + L) (meaningful without
    /// periodic crossings and plates).
    pub fn angular_momentum(&self) -> V3 {
        let b = &self.bodies;
        let mut l = [0.0; 3];
        for k in 0..b.n_bodies() {
            l = add(
                l,
                add(cross(b.pos[k], scale(b.vel[k], b.mass[k])), b.angmom[k]),
            );
        }
        l
    }

    /// Highest sphere top, z.
    pub fn bed_top(&self) -> f64 {
        let b = &self.bodies;
        (0..b.n_atoms())
            .map(|a| b.apos[a][2] + b.arad[a])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Largest body speed.
    pub fn max_speed(&self) -> f64 {
        self.bodies.vel.iter().map(|v| norm(*v)).fold(0.0, f64::max)
    }
}
