//! Contact between bodies in different velocity fields: particle-pair penalty contact
//! ("pinball" contact; design note `CONTACT_NOTES.md` §6, after the pair penalty of Karamelo
//! and the pinball contact of Su et al. 2025).
//!
//! Bodies that share a velocity field are bonded through the grid. Bodies in different fields
//! never exchange anything on the grid; they interact only through forces between particle
//! pairs whose contact balls overlap, so contact starts when the particle domains actually
//! touch (not a cell early, as a grid contact does once the stencils overlap) and stores the
//! energy of the approach as an elastic potential that the rebound returns.
//!
//! Per pair (p, q) of particles in different fields, with current positions x and velocities v:
//! - contact radius r_p = ½ V0_p^{1/3} (half the initial particle spacing, fixed in time, so
//!   that the potential is a function of the positions alone);
//! - gap g = |x_q − x_p| − (r_p + r_q), normal n = (x_q − x_p)/|x_q − x_p|; active when g < 0;
//! - stiffness k = β (r_p + r_q) M_pq with M_pq = 2 M_p M_q/(M_p + M_q) the series (harmonic)
//!   mean of the reference P-wave moduli M = K0 + 4/3 G0 = ρ0 c_L² (the two half-balls
//!   compressed in series; β = `contact.penalty`, default 1);
//! - normal force on p: −k (−g) n, on q the opposite (equal and opposite: momentum is exact);
//!   stored potential U = ½ k g²;
//! - Coulomb friction with coefficient μ (`contact.friction`; μ = ∞ for `kind = "no-slip"`):
//!   relative tangential velocity v_t = (I − n n)(v_q − v_p), impulse over the coming step
//!   J_t = min(μ f_n Δt, m_red |v_t|) (capped at stick), force J_t/Δt along v̂_t on p and
//!   against it on q. The friction work is booked from what the particles do: after the step
//!   that applied them, the dissipation is −Σ_p F_f,p · Δx_p over the particles' friction
//!   forces and their actual displacements in that step (the particles move with the grid
//!   velocity, not with their own, so a pair estimate such as J_t (|v_t| − J_t/(2 m_red))
//!   would over-book a sticking pair step after step);
//! - deep-penetration guard: when g < −`guard_depth` (r_p + r_q) and the pair still approaches,
//!   its normal relative velocity is removed at once by equal and opposite velocity changes
//!   (a perfectly inelastic pair impulse); the kinetic energy this removes is booked exactly
//!   from the particles' velocity changes. A healthy run never fires it; the summary counts it.
//!
//! The pair forces are computed at the end of a step from the positions the step produced and
//! applied in the next step as external particle forces, scattered to the particle's own field
//! through its shape functions after P2G (Σ_i S_ip = 1: the grid receives their sum, zero).
//! The potential at those positions is part of the energy balance at the end of the step.
//!
//! Symmetric faces: the half model is the mirrored full model, so a particle near a symmetric
//! face also meets the mirror images of the other fields' particles (images feel nothing; their
//! originals meet the images of the first).
//!
//! Time step: a pair is a spring of frequency ω = √(k/m_red); explicit integration is stable
//! for ωΔt < 2, and Δt ≤ `contact.max_omega_dt`/ω_max (default 0.08) keeps the contact
//! resolved. ω_max is computed once from the bodies' smallest particles. The limit applies
//! while some pair is in contact, or closing in fast enough to touch within two free (CFL)
//! steps (the candidates are gathered in a band of the contact reach plus one cell, so the
//! limit engages a pass before a pair touches); bodies apart, resting, separating or closing
//! slowly take their own (CFL) step. The contact's energy error is first order in ω_max Δt: the contact
//! impulse reaches the particles through the grid, and the FLIP velocity increments they
//! receive carry less kinetic energy than the nodal increments (the projection defect
//! ½ Σ_i m_i |Δv_i|² − ½ Σ_p m_p |Δv_p|² ≥ 0 per step), so the loss over an impact scales
//! with Δt; the default is chosen from the measured loss (host/README.md).
//!
//! Energy: the work the normal forces take from the particles is booked on their actual
//! displacements with the trapezoidal rule over each step's two end forces (the kinetic
//! energy of the step's velocities changes by exactly that in a leapfrog step); its
//! difference from the potential ½ k g² is the contact's integration error, booked as the
//! contact's numerical loss.
//!
//! Cost: the candidates are the particles inside another field's bounding box (dilated by the
//! contact reach, mirrored across symmetric faces); they are sorted by cell and each looks at
//! the candidates of its 27 neighbour cells. Scenes with one velocity field skip all of it.

use rayon::prelude::*;

use crate::solver::grid::{Face, Grid, Nodes, M};
use crate::solver::particles::{Particles, Status};

/// The contact law of a scene (`[contact]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Coulomb coefficient μ (∞: no slip).
    pub friction: f64,
    /// Penalty factor β of the stiffness k = β (r_p + r_q) M_pq.
    pub penalty: f64,
    /// Overlap, in units of r_p + r_q, beyond which an approaching pair is stopped inelastically.
    pub guard_depth: f64,
    /// Largest ω_max Δt of the time step.
    pub max_omega_dt: f64,
}

impl Default for ContactLaw {
    fn default() -> Self {
        ContactLaw {
            friction: 0.0,
            penalty: 1.0,
            guard_depth: 0.5,
            max_omega_dt: 0.08,
        }
    }
}

/// What one contact pass found and booked.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSums {
    /// Stored contact potential Σ ½ k g² at the current positions \[J\].
    pub potential: f64,
    /// Friction work done in the step that ended, booked from the friction forces of the
    /// previous pass and the particles' displacements \[J\].
    pub friction: f64,
    /// Work the normal (penalty) forces took from the particles in the step that ended: the
    /// trapezoidal −Σ Δx · (F_before + F_after)/2 on the particles' actual displacements
    /// \[J\]; what the contact stored, to be compared with the change of the potential.
    pub normal_work: f64,
    /// Change of the particles' kinetic energy made by the deep-penetration guard \[J\]
    /// (≤ 0: its negative is the energy the guard removes).
    pub guard_kinetic: f64,
    /// Active pairs (a pair with a mirror image counts once per image).
    pub pairs: usize,
    /// Pairs stopped by the guard.
    pub guard_firings: usize,
    /// Largest overlap −g/(r_p + r_q) of an active pair.
    pub max_overlap: f64,
    /// Some pair is in contact or within one cell h of touching: the contact's time-step
    /// limit applies to the coming step.
    pub engaged: bool,
    /// Candidate particles examined.
    pub candidates: usize,
}

/// A candidate of the pair search: a particle or the mirror image of one.
#[derive(Clone, Copy, Debug)]
struct Entry {
    /// Cell key of the search lattice ([`cell_key`]).
    key: u64,
    /// Position \[m\] and velocity \[m/s\] (mirrored for an image).
    x: [f64; 3],
    v: [f64; 3],
    /// Contact radius r = ½ V0^{1/3} \[m\] and mass \[kg\].
    r: f64,
    m: f64,
    /// Reference P-wave modulus M of its material \[Pa\].
    modulus: f64,
    /// Outward unit normal of its own body at x, −∇m/|∇m| of its field's nodal mass (zero
    /// where the grid holds no gradient; mirrored for an image).
    n: [f64; 3],
    /// Velocity field and particle index.
    field: u32,
    particle: u32,
    /// 0 for the particle itself, else 1 + the index of the mirroring face.
    image: u8,
}

/// Result of one real candidate's pair loop.
#[derive(Clone, Copy, Debug, Default)]
struct Own {
    /// Total pair force on the particle for the coming step \[N\], and its friction part.
    force: [f64; 3],
    friction_force: [f64; 3],
    /// Velocity change of the deep-penetration guard \[m/s\].
    dv: [f64; 3],
    /// Pair potential ½ k g², counted from this side \[J\].
    potential: f64,
    /// Active pairs and guard firings, counted from this side.
    pairs: usize,
    firings: usize,
    /// Largest overlap −g/(r_p + r_q).
    overlap: f64,
    /// A particle of another field is within one cell of touching.
    near: bool,
}

/// Pair contact between the velocity fields of a run.
#[derive(Clone, Debug)]
pub struct PairContact {
    law: ContactLaw,
    /// Reference P-wave modulus M = K0 + 4/3 G0 of each material \[Pa\].
    modulus: Vec<f64>,
    /// Largest contact reach 2 max r_p \[m\].
    reach: f64,
    /// Largest pair frequency ω = √(k/m_red) over the bodies' smallest particles \[1/s\].
    pub omega_max: f64,
    /// The last pass found pairs in contact or within one cell of touching.
    engaged: bool,
    /// Mirror planes of the symmetric faces: (axis, coordinate).
    mirrors: Vec<(usize, f64)>,
    entries: Vec<Entry>,
    /// Forces of the last pass on their particles (particle, force \[N\]), in particle order.
    pub forces: Vec<(u32, [f64; 3])>,
    /// Their normal (penalty) parts (particle, force \[N\]).
    normals: Vec<(u32, [f64; 3])>,
    /// Positions of all particles at the last pass \[m\] (empty before the first).
    x_last: Vec<[f64; 3]>,
    /// Friction parts of those forces with the particles' positions when they were found
    /// (particle, force \[N\], position \[m\]).
    frictions: Vec<(u32, [f64; 3], [f64; 3])>,
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Series mean 2 a b/(a + b) of two moduli.
fn series(a: f64, b: f64) -> f64 {
    2.0 * a * b / (a + b)
}

impl PairContact {
    /// Contact for a run whose particles are seeded; `modulus[m]` is material m's reference
    /// P-wave modulus \[Pa\]. None with fewer than two velocity fields.
    pub fn new(
        law: ContactLaw,
        grid: &Grid,
        particles: &Particles,
        nfields: usize,
        modulus: Vec<f64>,
    ) -> Option<PairContact> {
        if nfields < 2 {
            return None;
        }
        // smallest particle of each field and material: (mass, radius)
        let mut smallest: Vec<(usize, usize, f64, f64)> = Vec::new();
        let mut rmax = 0.0f64;
        for b in &particles.blocks {
            let mut best: Option<(f64, f64)> = None;
            for i in b.start..b.end {
                let r = 0.5 * particles.vol0[i].cbrt();
                rmax = rmax.max(r);
                if best.is_none_or(|(m, _)| particles.mass[i] < m) {
                    best = Some((particles.mass[i], r));
                }
            }
            if let Some((m, r)) = best {
                smallest.push((b.field, b.material, m, r));
            }
        }
        let mut omega2 = 0.0f64;
        for &(fa, ma, mass_a, ra) in &smallest {
            for &(fb, mb, mass_b, rb) in &smallest {
                if fa == fb {
                    continue;
                }
                let k = law.penalty * (ra + rb) * series(modulus[ma], modulus[mb]);
                let m_red = mass_a * mass_b / (mass_a + mass_b);
                omega2 = omega2.max(k / m_red);
            }
        }
        let mut mirrors = Vec::new();
        let top = grid.max_corner();
        for axis in 0..3 {
            for (side, at) in [(0, grid.origin[axis]), (1, top[axis])] {
                if grid.faces[axis][side] == Face::Symmetric {
                    mirrors.push((axis, at));
                }
            }
        }
        Some(PairContact {
            law,
            modulus,
            reach: 2.0 * rmax,
            omega_max: omega2.sqrt(),
            engaged: false,
            mirrors,
            entries: Vec::new(),
            forces: Vec::new(),
            normals: Vec::new(),
            x_last: Vec::new(),
            frictions: Vec::new(),
        })
    }

    /// The law in use.
    pub fn law(&self) -> &ContactLaw {
        &self.law
    }

    /// Largest time step the contact allows \[s\]: ∞ when no pair can form, or when the last
    /// pass found no pair in contact or within one cell of touching. Two bodies approach by
    /// less than a cell in a step (the CFL number bounds each one's speed times the step by
    /// half a cell), so a pair cannot close that gap unseen; away from contact the step is the
    /// bodies' own.
    pub fn max_dt(&self) -> f64 {
        if self.omega_max > 0.0 && self.engaged {
            self.law.max_omega_dt / self.omega_max
        } else {
            f64::INFINITY
        }
    }

    /// Finds the overlapping pairs at the current positions, stores their forces for the next
    /// step of length `dt`, applies the guard's velocity changes to `particles`, and returns
    /// what it booked.
    pub fn update(
        &mut self,
        grid: &Grid,
        nodes: &Nodes,
        particles: &mut Particles,
        dt: f64,
        free_dt: f64,
    ) -> ContactSums {
        // friction work of the step that just ended on the actual displacements: −Σ F_f · Δx
        let active = |p: u32| particles.status[p as usize] == Status::Active;
        let friction: f64 = self
            .frictions
            .iter()
            .filter(|(p, _, _)| active(*p))
            .map(|(p, f, x0)| -dot(f, &sub(&particles.x[*p as usize], x0)))
            .sum();
        self.frictions.clear();
        self.collect(grid, nodes, particles);
        let mut sums = ContactSums {
            candidates: self.entries.iter().filter(|e| e.image == 0).count(),
            friction,
            ..ContactSums::default()
        };
        // normal work of the step that ended, first half: the forces that acted in it
        let old_normal = self.normal_work_on_last_step(particles, &self.normals);
        self.forces.clear();
        self.normals.clear();
        if !self.entries.is_empty() {
            let entries = &self.entries;
            let law = self.law;
            let h = grid.h;
            let dims = key_dims(grid);
            let own: Vec<(u32, Own)> = entries
                .par_iter()
                .with_min_len(256)
                .filter(|e| e.image == 0)
                .map(|e| {
                    let o = pair_loop(entries, e, &law, dt, 2.0 * free_dt, h, grid, dims);
                    (e.particle, o)
                })
                .collect();
            for (p, o) in own {
                sums.potential += o.potential;
                if o.friction_force != [0.0; 3] {
                    self.frictions
                        .push((p, o.friction_force, particles.x[p as usize]));
                }
                sums.pairs += o.pairs;
                sums.guard_firings += o.firings;
                sums.max_overlap = sums.max_overlap.max(o.overlap);
                sums.engaged |= o.near;
                if o.dv != [0.0; 3] {
                    let (m, v) = (particles.mass[p as usize], &mut particles.v[p as usize]);
                    let mut dk = 0.0;
                    for d in 0..3 {
                        dk += m * (v[d] * o.dv[d] + 0.5 * o.dv[d] * o.dv[d]);
                        v[d] += o.dv[d];
                    }
                    sums.guard_kinetic += dk;
                }
                if o.force != [0.0; 3] {
                    self.forces.push((p, o.force));
                    self.normals.push((p, sub(&o.force, &o.friction_force)));
                }
            }
        }
        // second half: the forces found now, on the same displacements
        let new_normal = self.normal_work_on_last_step(particles, &self.normals);
        sums.normal_work = 0.5 * (old_normal + new_normal);
        self.engaged = sums.engaged;
        self.x_last.clear();
        self.x_last.extend_from_slice(&particles.x);
        // every pair is seen from both sides: halve the pair energies and counts
        sums.potential *= 0.5;
        sums.pairs /= 2;
        sums.guard_firings /= 2;
        sums
    }

    /// −Σ F · Δx of normal forces on the displacements Δx since the last pass (0 on the first).
    ///
    /// The step is leapfrog-like: the forces found at positions x_n change the velocities
    /// of the step that takes x_n to x_n+1, and the kinetic energy of those (half-step)
    /// velocities changes by F_n · (Δx_n−1 + Δx_n)/2. The trapezoidal sum over the step's
    /// displacement Δx_n of its two end forces, Δx_n · (F_n + F_n+1)/2, is that work summed
    /// over the steps; over a contact that closes and opens again it equals the kinetic
    /// energy the contact took, and its difference from the potential ½ k g² is the contact's
    /// integration error.
    fn normal_work_on_last_step(&self, particles: &Particles, normals: &[(u32, [f64; 3])]) -> f64 {
        if self.x_last.len() != particles.x.len() {
            return 0.0;
        }
        normals
            .iter()
            .filter(|(p, _)| particles.status[*p as usize] == Status::Active)
            .map(|(p, f)| {
                let p = *p as usize;
                -dot(f, &sub(&particles.x[p], &self.x_last[p]))
            })
            .sum()
    }

    /// Gathers the candidates (and their mirror images) sorted by cell.
    fn collect(&mut self, grid: &Grid, nodes: &Nodes, p: &Particles) {
        self.entries.clear();
        // the reach plus one cell: pairs within a cell of touching are seen too, so that the
        // time-step limit applies before a pair closes (`ContactSums::engaged`)
        let reach = self.reach + grid.h;
        // bounding boxes of the active particles of each field, dilated by that band
        let nf = p.blocks.iter().map(|b| b.field + 1).max().unwrap_or(0);
        let mut boxes = vec![([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]); nf];
        for b in &p.blocks {
            let (lo, hi) = (b.start..b.end)
                .into_par_iter()
                .with_min_len(4096)
                .filter(|&i| p.status[i] == Status::Active)
                .map(|i| (p.x[i], p.x[i]))
                .reduce(
                    || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                    |a, c| {
                        (
                            [0, 1, 2].map(|d| a.0[d].min(c.0[d])),
                            [0, 1, 2].map(|d| a.1[d].max(c.1[d])),
                        )
                    },
                );
            let bx = &mut boxes[b.field];
            for d in 0..3 {
                bx.0[d] = bx.0[d].min(lo[d] - reach);
                bx.1[d] = bx.1[d].max(hi[d] + reach);
            }
        }
        // each field's boxes of the others, with their mirror images
        let mut near: Vec<Vec<([f64; 3], [f64; 3])>> = vec![Vec::new(); nf];
        for (f, list) in near.iter_mut().enumerate() {
            for (g, bx) in boxes.iter().enumerate() {
                if g == f || !(bx.0[0] <= bx.1[0]) {
                    continue;
                }
                list.push(*bx);
                for &(axis, at) in &self.mirrors {
                    let mut m = *bx;
                    m.0[axis] = 2.0 * at - bx.1[axis];
                    m.1[axis] = 2.0 * at - bx.0[axis];
                    list.push(m);
                }
            }
        }
        let inside = |x: &[f64; 3], b: &([f64; 3], [f64; 3])| {
            (0..3).all(|d| x[d] >= b.0[d] && x[d] <= b.1[d])
        };
        let dims = key_dims(grid);
        for b in &p.blocks {
            let boxes = &near[b.field];
            if boxes.is_empty() {
                continue;
            }
            let modulus = self.modulus[b.material];
            let mirrors = &self.mirrors;
            let found: Vec<Entry> = (b.start..b.end)
                .into_par_iter()
                .with_min_len(4096)
                .filter(|&i| {
                    p.status[i] == Status::Active && boxes.iter().any(|bx| inside(&p.x[i], bx))
                })
                .flat_map_iter(|i| {
                    let e = Entry {
                        key: 0,
                        x: p.x[i],
                        v: p.v[i],
                        r: 0.5 * p.vol0[i].cbrt(),
                        m: p.mass[i],
                        modulus,
                        n: outward_normal(grid, nodes, b.field, &p.x[i]),
                        field: b.field as u32,
                        particle: i as u32,
                        image: 0,
                    };
                    let images = mirrors
                        .iter()
                        .enumerate()
                        .filter(move |(_, &(axis, at))| (e.x[axis] - at).abs() < reach)
                        .map(move |(k, &(axis, at))| {
                            let mut m = e;
                            m.x[axis] = 2.0 * at - e.x[axis];
                            m.v[axis] = -e.v[axis];
                            m.n[axis] = -e.n[axis];
                            m.image = k as u8 + 1;
                            m
                        });
                    std::iter::once(e).chain(images)
                })
                .collect();
            self.entries.extend(found);
        }
        for e in &mut self.entries {
            e.key = cell_key(grid, dims, &e.x);
        }
        self.entries
            .par_sort_unstable_by_key(|e| (e.key, e.particle, e.image));
    }
}

/// Dimensions of the cell-key lattice: the grid's cells plus two on each side (room for
/// mirror images and particles at the grid's edge).
fn key_dims(grid: &Grid) -> [u64; 3] {
    [0, 1, 2].map(|d| grid.ncell[d] as u64 + 4)
}

/// Cell coordinates (offset by 2) of a position, clamped to the key lattice.
fn cell_of(grid: &Grid, dims: [u64; 3], x: &[f64; 3]) -> [u64; 3] {
    [0, 1, 2].map(|d| {
        let c = ((x[d] - grid.origin[d]) / grid.h).floor() + 2.0;
        c.clamp(0.0, (dims[d] - 1) as f64) as u64
    })
}

fn cell_key(grid: &Grid, dims: [u64; 3], x: &[f64; 3]) -> u64 {
    let c = cell_of(grid, dims, x);
    c[0] + dims[0] * (c[1] + dims[1] * c[2])
}

/// Outward unit normal of field `field`'s body at `x`: −∇m/|∇m| of the field's nodal mass
/// m_i, with the gradient of the trilinear interpolant over the 8 nodes of the cell holding x
/// (Bardenhagen et al. 2000: the mass gradient of each body on the grid). The nodal masses
/// are those of the step that ended (positions one step old); their ghost layers hold the
/// faces' images. Zero when the grid holds no mass gradient there (before the first step).
fn outward_normal(grid: &Grid, nodes: &Nodes, field: usize, x: &[f64; 3]) -> [f64; 3] {
    let nf = nodes.nfields;
    if nodes.rec.is_empty() {
        return [0.0; 3];
    }
    let mut base = [0usize; 3];
    let mut w = [0.0f64; 3];
    for d in 0..3 {
        let xi = (x[d] - grid.origin[d]) / grid.h;
        // storage index of the cell's lower node (node i is storage i + 1), kept inside
        let c = xi.floor().clamp(-1.0, (grid.dims[d] - 2) as f64 - 1.0);
        base[d] = (c + 1.0) as usize;
        w[d] = (xi - c).clamp(0.0, 1.0);
    }
    let mut grad = [0.0f64; 3];
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..2 {
                let node = grid.index([base[0] + i, base[1] + j, base[2] + k]);
                let m = nodes.rec[node * nf + field][M];
                let f = [i, j, k].map(|a| a as f64);
                let s = [0, 1, 2].map(|d| f[d] * w[d] + (1.0 - f[d]) * (1.0 - w[d]));
                let ds = [0, 1, 2].map(|d| 2.0 * f[d] - 1.0);
                grad[0] += m * ds[0] * s[1] * s[2];
                grad[1] += m * s[0] * ds[1] * s[2];
                grad[2] += m * s[0] * s[1] * ds[2];
            }
        }
    }
    let len = dot(&grad, &grad).sqrt();
    if len > 0.0 {
        grad.map(|g| -g / len)
    } else {
        [0.0; 3]
    }
}

/// The pair loop of one real candidate `e` over the candidates of its 27 neighbour cells.
#[allow(clippy::too_many_arguments)]
fn pair_loop(
    entries: &[Entry],
    e: &Entry,
    law: &ContactLaw,
    dt: f64,
    horizon: f64,
    h: f64,
    grid: &Grid,
    dims: [u64; 3],
) -> Own {
    debug_assert!(2.0 * e.r <= h * (1.0 + 1e-9));
    let mut o = Own::default();
    let c = cell_of(grid, dims, &e.x);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            let cy = c[1] as i64 + dy;
            let cz = c[2] as i64 + dz;
            if cy < 0 || cz < 0 || cy >= dims[1] as i64 || cz >= dims[2] as i64 {
                continue;
            }
            let row = dims[0] * (cy as u64 + dims[1] * cz as u64);
            let lo = row + c[0].saturating_sub(1);
            let hi = row + (c[0] + 1).min(dims[0] - 1);
            let start = entries.partition_point(|q| q.key < lo);
            for q in entries[start..].iter().take_while(|q| q.key <= hi) {
                if q.field != e.field {
                    pair(e, q, law, dt, horizon, &mut o);
                }
            }
        }
    }
    o
}

/// An active pair: the conservative force on p, its potential, and the normal with the
/// normal force magnitude that Coulomb friction uses.
struct PairForce {
    /// Force on p, −∂U/∂x_p = ∂U/∂d at the step's normal and blend \[N\].
    force: [f64; 3],
    /// Unit normal from p towards q.
    n: [f64; 3],
    /// Potential U \[J\].
    potential: f64,
    /// Deepest gap of the pair's parts \[m\] (< 0).
    gap: f64,
    /// Normal force magnitude −force · n \[N\] (≥ 0).
    normal: f64,
}

/// The pair (p, q) with d = x_q − x_p, |d|² = `dist2`, r_p + r_q = `sum_r` and base stiffness
/// `k`; None when it is apart.
///
/// Balls: U = ½ k g² with g = |d| − (r_p + r_q), force along d/|d| (the pair of centres).
/// Where both particles carry an outward body normal and the two face each other
/// (|n_p − n_q| > 1, towards q), the pair is also a patch of two flat faces: n = (n_p − n_q)/
/// |n_p − n_q| (one normal for both sides, so the forces stay equal and opposite), the normal
/// gap g_n = d·n − (r_p + r_q), and U_n = ½ k w g_n² with the lateral weight
/// w = Π_k (1 − |d·t_k|/(r_p + r_q))₊ over two tangents t_1, t_2. For two lattices of spacing
/// r_p + r_q the weights of the particles facing one particle sum to 1 wherever the lattices
/// sit (tent functions, a partition of unity), so a flat face is flat: its stiffness, the
/// overlap it settles at and the direction of its force do not depend on how far one lattice
/// has slid over the other (the balls alone make it corrugated, valleys h/15 deep for 2
/// particles per cell with slopes up to 30°: a slip meets geometric resistance or help and
/// the block bounces in and out of the valleys; CONTACT_NOTES §6.3: use the body normal).
/// Faces parallel within 5° are patches (λ = 1), beyond 20° (a corner on a face, curved
/// faces) balls (λ = 0), blended in between: U = λ U_n + (1 − λ) U_ball. For a corner on a
/// face the patch takes the face's normal (the side's normal more nearly along d: a corner's
/// grid normal is diagonal). The force is −∇U at the step's n and λ (the lateral weight's
/// gradient included: ½ k g_n² ∇w, which sums to zero over a flat lattice), so the work the
/// contact does matches the potential up to the change of n and λ within the step.
#[inline]
fn pair_geometry(
    p: &Entry,
    q: &Entry,
    d: &[f64; 3],
    dist2: f64,
    sum_r: f64,
    k: f64,
) -> Option<PairForce> {
    let ball = (dist2 < sum_r * sum_r && dist2 > 0.0).then(|| {
        let dist = dist2.sqrt();
        (d.map(|x| x / dist), dist - sum_r)
    });
    let b = sub(&p.n, &q.n);
    let len = dot(&b, &b).sqrt();
    if !(len > 1.0 && dot(&b, d) > 0.0) {
        // balls: force on p k g d̂ (g < 0: away from q)
        return ball.map(|(n, g)| PairForce {
            force: n.map(|x| k * g * x),
            potential: 0.5 * k * g * g,
            n,
            gap: g,
            normal: -k * g,
        });
    }
    let cos = -dot(&p.n, &q.n);
    let lambda = ((cos - FACE_COS[1]) / (FACE_COS[0] - FACE_COS[1])).clamp(0.0, 1.0);
    let mut n = b.map(|x| x / len);
    if lambda < 1.0 {
        let (np, nq) = (dot(&p.n, d), -dot(&q.n, d));
        let face = if np > nq {
            p.n
        } else if nq > np {
            q.n.map(|x| -x)
        } else {
            n
        };
        let m = [0, 1, 2].map(|a| lambda * n[a] + (1.0 - lambda) * face[a]);
        let l = dot(&m, &m).sqrt();
        n = m.map(|x| x / l);
    }
    let mut c = PairForce {
        force: [0.0; 3],
        n,
        potential: 0.0,
        gap: 0.0,
        normal: 0.0,
    };
    if let Some((dn, g)) = ball.filter(|_| lambda < 1.0) {
        let kb = (1.0 - lambda) * k;
        for a in 0..3 {
            c.force[a] += kb * g * dn[a];
        }
        c.potential += 0.5 * kb * g * g;
        c.gap = g;
    }
    let g = dot(d, &n) - sum_r;
    if lambda > 0.0 && g < 0.0 {
        let (t1, t2) = tangents(&n);
        let (s1, s2) = (dot(d, &t1), dot(d, &t2));
        let (w1, w2) = (
            (1.0 - s1.abs() / sum_r).max(0.0),
            (1.0 - s2.abs() / sum_r).max(0.0),
        );
        let kp = lambda * k;
        if w1 * w2 > 0.0 {
            // ∂U/∂d = k λ (w g n + ½ g² ∇w), ∇w = −(w_2 sgn s_1 t_1 + w_1 sgn s_2 t_2)/(r_p + r_q)
            let lat = 0.5 * kp * g * g / sum_r;
            for a in 0..3 {
                c.force[a] +=
                    kp * w1 * w2 * g * n[a] - lat * (w2 * sign(s1) * t1[a] + w1 * sign(s2) * t2[a]);
            }
            c.potential += 0.5 * kp * w1 * w2 * g * g;
            c.gap = c.gap.min(g);
        }
    }
    c.normal = (-dot(&c.force, &n)).max(0.0);
    (c.potential > 0.0).then_some(c)
}

/// The sign of x, 0 at 0 (the tent's slope at its peak: its two sides cancel there;
/// `f64::signum` gives ±1 by the sign bit of a zero, which breaks the pair's symmetry).
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Cosines of the angles between two faces below which (5°) a pair is a patch of two flat
/// faces and above which (20°) a pair of balls.
const FACE_COS: [f64; 2] = [0.996_194_698_091_745_5, 0.939_692_620_785_908_4];

/// Two unit tangents of the unit normal n: t_1 = e × n/|e × n| with e the grid axis most
/// nearly normal to... the least aligned with n, t_2 = n × t_1 (along the grid axes for a
/// grid-aligned face, where the particle lattices are aligned with them too). Exact under
/// n → −n up to the sign of t_1, which the weights do not see.
#[inline]
fn tangents(n: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
    let a = (0..3)
        .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[a] = 1.0;
    let cross = |u: &[f64; 3], v: &[f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let c = cross(&e, n);
    let l = dot(&c, &c).sqrt();
    let t1 = c.map(|x| x / l);
    (t1, cross(n, &t1))
}

/// The force of `q` on `p` (and the pair's energies, counted from p's side) for the coming
/// step `dt`; `horizon` is the time within which a pair that would touch engages the
/// contact's time-step limit (twice the free step).
#[inline]
fn pair(p: &Entry, q: &Entry, law: &ContactLaw, dt: f64, horizon: f64, o: &mut Own) {
    let d = [q.x[0] - p.x[0], q.x[1] - p.x[1], q.x[2] - p.x[2]];
    let sum_r = p.r + q.r;
    let dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if !o.near {
        // in contact, or closing in fast enough to touch within the horizon: gap < speed
        // × horizon with the closing speed −d · (v_q − v_p)/|d|, both sides times |d|
        let closing = -(0..3).map(|a| d[a] * (q.v[a] - p.v[a])).sum::<f64>();
        let dist = dist2.sqrt();
        o.near = dist < sum_r || (closing > 0.0 && (dist - sum_r) * dist < closing * horizon);
    }
    // k = β (r_p + r_q) M_pq
    let k = law.penalty * sum_r * series(p.modulus, q.modulus);
    let Some(c) = pair_geometry(p, q, &d, dist2, sum_r, k) else {
        return;
    };
    o.near = true;
    let (n, gap, fn_) = (c.n, c.gap, c.normal);
    o.potential += c.potential;
    o.pairs += 1;
    o.overlap = o.overlap.max(-gap / sum_r);
    for a in 0..3 {
        o.force[a] += c.force[a];
    }
    let vrel = [q.v[0] - p.v[0], q.v[1] - p.v[1], q.v[2] - p.v[2]];
    let vn = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2];
    let m_red = p.m * q.m / (p.m + q.m);
    if law.friction > 0.0 && dt > 0.0 {
        let vt = [
            vrel[0] - vn * n[0],
            vrel[1] - vn * n[1],
            vrel[2] - vn * n[2],
        ];
        let vt_len = (vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]).sqrt();
        if vt_len > 0.0 {
            let jt = (law.friction * fn_ * dt).min(m_red * vt_len);
            for a in 0..3 {
                let f = jt / dt * vt[a] / vt_len;
                o.force[a] += f;
                o.friction_force[a] += f;
            }
        }
    }
    if gap < -law.guard_depth * sum_r && vn < 0.0 {
        // perfectly inelastic normal impulse m_red vn n on p (towards −n), its opposite on q
        let s = m_red * vn / p.m;
        for a in 0..3 {
            o.dv[a] += s * n[a];
        }
        o.firings += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(x: [f64; 3], v: [f64; 3], field: u32, particle: u32) -> Entry {
        Entry {
            key: 0,
            x,
            v,
            r: 0.5e-3,
            m: 1e-6,
            modulus: 70e9,
            n: [0.0; 3],
            field,
            particle,
            image: 0,
        }
    }

    #[test]
    fn pair_forces_are_equal_and_opposite_and_the_potential_is_half_k_g2() {
        let law = ContactLaw {
            friction: 0.3,
            ..ContactLaw::default()
        };
        let p = entry([0.0, 0.0, 0.0], [1.0, 0.5, 0.0], 0, 0);
        let q = entry([0.9e-3, 0.1e-3, 0.0], [-1.0, 0.0, 0.2], 1, 1);
        let (mut a, mut b) = (Own::default(), Own::default());
        pair(&p, &q, &law, 1e-8, 1e-3, &mut a);
        pair(&q, &p, &law, 1e-8, 1e-3, &mut b);
        for d in 0..3 {
            assert_eq!(a.force[d], -b.force[d], "component {d}");
        }
        let dist = (0.9e-3f64.powi(2) + 0.1e-3f64.powi(2)).sqrt();
        let g = dist - 1e-3;
        let k = 1e-3 * 70e9;
        assert!((a.potential - 0.5 * k * g * g).abs() <= 1e-12 * a.potential);
        assert_eq!(a.potential, b.potential);
        for d in 0..3 {
            assert_eq!(a.friction_force[d], -b.friction_force[d]);
        }
        // the friction force of p points along q's tangential motion relative to p
        let vt_dot =
            a.friction_force[0] * (-2.0) + a.friction_force[1] * (-0.5) + a.friction_force[2] * 0.2;
        assert!(vt_dot > 0.0, "{vt_dot}");
        // normal part of the force: k (−g) against n
        let n = [0.9e-3 / dist, 0.1e-3 / dist, 0.0];
        let fdotn = a.force[0] * n[0] + a.force[1] * n[1] + a.force[2] * n[2];
        assert!((fdotn + k * (-g)).abs() <= 1e-9 * k * (-g), "{fdotn}");
    }

    /// Two flat faces (body normals ±z): a particle over a lattice of spacing r_p + r_q feels
    /// the same normal force and no net tangential force wherever it sits over the lattice.
    #[test]
    fn a_flat_face_is_flat_wherever_the_lattices_sit() {
        let law = ContactLaw::default();
        let a = 1e-3; // r_p + r_q
        let g = -1e-5; // normal overlap
        let mut forces = Vec::new();
        for shift in [0.0, 0.1, 0.25, 0.5, 0.8] {
            let mut top = entry([0.0, shift * a, a + g], [0.0; 3], 1, 0);
            top.n = [0.0, 0.0, -1.0];
            let mut total = [0.0; 3];
            for j in -2i32..=2 {
                let mut below = entry([0.0, j as f64 * a, 0.0], [0.0; 3], 0, 1);
                below.n = [0.0, 0.0, 1.0];
                let mut o = Own::default();
                pair(&top, &below, &law, 1e-8, 1e-3, &mut o);
                let mut back = Own::default();
                pair(&below, &top, &law, 1e-8, 1e-3, &mut back);
                for d in 0..3 {
                    assert_eq!(o.force[d], -back.force[d]);
                    total[d] += o.force[d];
                }
            }
            forces.push(total);
        }
        // k (−g) upwards on the top particle: k = β (r_p + r_q) M
        let k = a * 70e9;
        for f in &forces {
            assert!((f[2] - k * (-g)).abs() <= 1e-9 * k * (-g), "{f:?}");
            assert!(f[1].abs() <= 1e-9 * k * (-g), "tangential {f:?}");
            assert_eq!(f[0], 0.0);
        }
    }

    #[test]
    fn separated_pairs_feel_nothing() {
        let law = ContactLaw::default();
        let p = entry([0.0; 3], [0.0; 3], 0, 0);
        let q = entry([1.0001e-3, 0.0, 0.0], [0.0; 3], 1, 1);
        let mut o = Own::default();
        pair(&p, &q, &law, 1e-8, 1e-3, &mut o);
        assert_eq!(o.pairs, 0);
        assert_eq!(o.force, [0.0; 3]);
    }

    #[test]
    fn a_pair_engages_the_limit_when_it_could_touch_within_the_horizon() {
        let law = ContactLaw::default();
        // gap 0.1 mm, closing at 100 m/s: touches after 1 µs
        let p = entry([0.0; 3], [50.0, 0.0, 0.0], 0, 0);
        let q = entry([1.1e-3, 0.0, 0.0], [-50.0, 0.0, 0.0], 1, 1);
        let near = |p: &Entry, q: &Entry, horizon: f64| {
            let mut o = Own::default();
            pair(p, q, &law, 1e-8, horizon, &mut o);
            o.near
        };
        assert!(near(&p, &q, 1.01e-6));
        assert!(!near(&p, &q, 0.99e-6));
        // the same pair separating never engages it
        let (ps, qs) = (Entry { v: q.v, ..p }, Entry { v: p.v, ..q });
        assert!(!near(&ps, &qs, 1.0));
        // a pair in contact always does, at any speed
        let touching = Entry {
            x: [0.99e-3, 0.0, 0.0],
            ..qs
        };
        assert!(near(&ps, &touching, 0.0));
    }

    #[test]
    fn friction_impulse_stops_at_stick() {
        // a huge μ caps the tangential impulse at m_red |v_t|: the pair would stick
        let law = ContactLaw {
            friction: 1e9,
            ..ContactLaw::default()
        };
        let p = entry([0.0; 3], [0.0; 3], 0, 0);
        let q = entry([0.99e-3, 0.0, 0.0], [0.0, 2.0, 0.0], 1, 1);
        let mut o = Own::default();
        pair(&p, &q, &law, 1e-8, 1e-3, &mut o);
        let m_red = 0.5e-6;
        assert!((o.friction_force[1] * 1e-8 - m_red * 2.0).abs() < 1e-12 * m_red);
        assert_eq!(o.force[1], o.friction_force[1]);
    }

    #[test]
    fn the_guard_stops_an_approaching_deep_pair() {
        let law = ContactLaw::default();
        let p = entry([0.0; 3], [1.0, 0.0, 0.0], 0, 0);
        let q = entry([0.4e-3, 0.0, 0.0], [-1.0, 0.0, 0.0], 1, 1);
        let (mut a, mut b) = (Own::default(), Own::default());
        pair(&p, &q, &law, 1e-8, 1e-3, &mut a);
        pair(&q, &p, &law, 1e-8, 1e-3, &mut b);
        assert_eq!(a.firings, 1);
        // equal masses: each loses its approach speed
        assert!((a.dv[0] + 1.0).abs() < 1e-15 && (b.dv[0] - 1.0).abs() < 1e-15);
    }
}
