//! Particle storage, structure-of-arrays. Particles are grouped by velocity field and, inside a
//! field, by material, so that each material's particles form one contiguous range whose
//! library state lives in one flat `Vec<f64>` of `state_len` values per particle. The order
//! never changes during a run; particles that leave the grid or are eroded are flagged
//! inactive and skipped.

use tonge_ramesh::StepInfo;

/// Particle status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    /// Takes part in the computation.
    Active = 0,
    /// Left the grid (through a free face); its mass and momentum are booked as outflow.
    Left = 1,
    /// Removed after a material update that could not be performed (erode policy).
    Eroded = 2,
}

/// One material's contiguous particle range and its flat state.
#[derive(Clone, Debug)]
pub struct MaterialBlock {
    /// First particle.
    pub start: usize,
    /// One past the last particle.
    pub end: usize,
    /// Velocity field of these particles.
    pub field: usize,
    /// Material index (into the scene's materials).
    pub material: usize,
    /// State, `state_len` values per particle, point-major.
    pub state: Vec<f64>,
    /// Values per particle.
    pub state_len: usize,
}

/// Which of the optional per-particle arrays a scene needs; the others stay empty (length 0)
/// and the work on them is skipped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs {
    /// Artificial viscosity on: `q` and `q_work`.
    pub viscosity: bool,
    /// MUSL: `dx`, the step's displacement kept between the two G2P passes.
    pub step_displacement: bool,
    /// XPIC(2) blend (`solver.xpic` with a PIC fraction > 0): `u`.
    pub xpic: bool,
}

impl Needs {
    /// What a run of configuration `c` needs.
    pub fn of(c: &crate::solver::config::SolverConfig) -> Needs {
        Needs {
            viscosity: c.viscosity.is_some(),
            step_displacement: c.scheme == crate::solver::config::Scheme::Musl,
            xpic: c.xpic && c.pic_fraction > 0.0,
        }
    }
}

/// All particles. `q`, `q_work`, `dx` and `u` are allocated only when [`Needs`] says so and
/// are empty otherwise; read `q` through [`Particles::viscosity`].
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Position \[m\].
    pub x: Vec<[f64; 3]>,
    /// Velocity \[m/s\].
    pub v: Vec<[f64; 3]>,
    /// Deformation gradient at the end of the step, row-major.
    pub f: Vec<[f64; 9]>,
    /// Deformation gradient at the start of the step (input of the material update).
    pub f_prev: Vec<[f64; 9]>,
    /// Cauchy stress from the material, Voigt 11, 22, 33, 12, 13, 23 \[Pa\], tension positive.
    pub stress: Vec<[f64; 6]>,
    /// Artificial bulk viscosity q \[Pa\] (compression positive, added to the pressure); empty
    /// when the viscosity is off.
    pub q: Vec<f64>,
    /// Viscous work of this step per current volume \[J/m^3\] (set in G2P, used for heating);
    /// empty when the viscosity is off.
    pub q_work: Vec<f64>,
    /// Displacement of this step (MUSL keeps it between its two G2P passes) \[m\]; empty with
    /// USL.
    pub dx: Vec<[f64; 3]>,
    /// XPIC: the grid velocity projected to the particle, S+ v \[m/s\]; empty without XPIC.
    pub u: Vec<[f64; 3]>,
    /// Mass \[kg\].
    pub mass: Vec<f64>,
    /// Initial volume \[m^3\].
    pub vol0: Vec<f64>,
    /// GIMP half-width per axis, cell units (cpGIMP; uGIMP keeps its initial value).
    pub lp: Vec<[f64; 3]>,
    /// Body index.
    pub body: Vec<u16>,
    /// Material index (into the scene's material list).
    pub material: Vec<u16>,
    /// Status.
    pub status: Vec<Status>,
    /// Last material step report (wave speed, stored energy, pnewdt, ...).
    pub info: Vec<StepInfo>,
    /// Material blocks in particle order.
    pub blocks: Vec<MaterialBlock>,
    /// The optional arrays allocated.
    pub needs: Needs,
}

impl Particles {
    /// Number of particles (active or not).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Number of active particles.
    pub fn active(&self) -> usize {
        self.status.iter().filter(|s| **s == Status::Active).count()
    }

    /// Block and offset inside its state of particle `p`.
    pub fn block_of(&self, p: usize) -> (usize, usize) {
        let b = self
            .blocks
            .iter()
            .position(|b| p >= b.start && p < b.end)
            .expect("particle belongs to a block");
        (b, p - self.blocks[b].start)
    }

    /// The state of particle `p`.
    pub fn state(&self, p: usize) -> &[f64] {
        let (b, i) = self.block_of(p);
        let blk = &self.blocks[b];
        &blk.state[i * blk.state_len..(i + 1) * blk.state_len]
    }

    /// Artificial viscosity q of particle `p` \[Pa\]; 0 when the viscosity is off.
    #[inline(always)]
    pub fn viscosity(&self, p: usize) -> f64 {
        self.q.get(p).copied().unwrap_or(0.0)
    }

    /// Bytes per particle of the host's per-particle arrays as allocated (the library state
    /// and the material phase's retry copy are not included).
    pub fn host_bytes_per_particle(&self) -> usize {
        use std::mem::size_of_val;
        let n = self.len();
        if n == 0 {
            return 0;
        }
        let total = size_of_val(&self.x[..])
            + size_of_val(&self.v[..])
            + size_of_val(&self.f[..])
            + size_of_val(&self.f_prev[..])
            + size_of_val(&self.stress[..])
            + size_of_val(&self.q[..])
            + size_of_val(&self.q_work[..])
            + size_of_val(&self.dx[..])
            + size_of_val(&self.u[..])
            + size_of_val(&self.mass[..])
            + size_of_val(&self.vol0[..])
            + size_of_val(&self.lp[..])
            + size_of_val(&self.body[..])
            + size_of_val(&self.material[..])
            + size_of_val(&self.status[..])
            + size_of_val(&self.info[..]);
        total / n
    }

    /// Names of the optional arrays allocated, for `--explain`.
    pub fn optional_arrays(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if !self.q.is_empty() {
            v.push("q, q_work (artificial viscosity)");
        }
        if !self.dx.is_empty() {
            v.push("dx (MUSL)");
        }
        if !self.u.is_empty() {
            v.push("u (XPIC)");
        }
        v
    }
}

/// Determinant of a row-major 3×3 matrix.
#[inline(always)]
pub fn det3(m: &[f64; 9]) -> f64 {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6])
}

/// Mutable view of one chunk of particles (for the parallel per-chunk phases).
pub struct View<'a> {
    /// Index of the first particle.
    pub start: usize,
    /// Positions.
    pub x: &'a mut [[f64; 3]],
    /// Velocities.
    pub v: &'a mut [[f64; 3]],
    /// Deformation gradients (end of step).
    pub f: &'a mut [[f64; 9]],
    /// Deformation gradients (start of step).
    pub f_prev: &'a mut [[f64; 9]],
    /// Stresses.
    pub stress: &'a mut [[f64; 6]],
    /// Artificial viscosity (empty when off).
    pub q: &'a mut [f64],
    /// Viscous work per volume this step (empty when the viscosity is off).
    pub q_work: &'a mut [f64],
    /// Displacement of this step (empty with USL).
    pub dx: &'a mut [[f64; 3]],
    /// XPIC projected velocity (empty without XPIC).
    pub u: &'a mut [[f64; 3]],
    /// GIMP half-widths.
    pub lp: &'a mut [[f64; 3]],
    /// Status.
    pub status: &'a mut [Status],
    /// Step reports.
    pub info: &'a mut [StepInfo],
    /// Library state of these particles (`state_len` each).
    pub state: &'a mut [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Initial volumes.
    pub vol0: &'a [f64],
}

macro_rules! take_split {
    ($slot:expr, $n:expr) => {{
        let (a, b) = std::mem::take(&mut $slot).split_at_mut($n);
        $slot = b;
        a
    }};
}

/// Splits `s` at `k`, or into two empty slices when `s` is an unallocated optional array.
fn split_opt<T>(s: &mut [T], k: usize) -> (&mut [T], &mut [T]) {
    let k = if s.is_empty() { 0 } else { k };
    s.split_at_mut(k)
}

macro_rules! take_split_opt {
    ($slot:expr, $n:expr) => {{
        let (a, b) = split_opt(std::mem::take(&mut $slot), $n);
        $slot = b;
        a
    }};
}

impl Particles {
    /// Splits the particle arrays into disjoint views over `bounds` = (start, end, block),
    /// which must cover the particles in order with each range inside its block.
    pub fn views(&mut self, bounds: &[(usize, usize, usize)]) -> Vec<View<'_>> {
        let lens: Vec<usize> = self.blocks.iter().map(|b| b.state_len).collect();
        let mut states: Vec<&mut [f64]> =
            self.blocks.iter_mut().map(|b| &mut b.state[..]).collect();
        let (mut x, mut v, mut f, mut f_prev) = (
            &mut self.x[..],
            &mut self.v[..],
            &mut self.f[..],
            &mut self.f_prev[..],
        );
        let (mut stress, mut q, mut q_work, mut lp) = (
            &mut self.stress[..],
            &mut self.q[..],
            &mut self.q_work[..],
            &mut self.lp[..],
        );
        let mut dx = &mut self.dx[..];
        let mut u = &mut self.u[..];
        let (mut status, mut info) = (&mut self.status[..], &mut self.info[..]);
        let (mut mass, mut vol0) = (&self.mass[..], &self.vol0[..]);
        let mut out = Vec::with_capacity(bounds.len());
        let mut pos = 0;
        for &(s, e, b) in bounds {
            assert_eq!(s, pos, "views must cover the particles in order");
            let n = e - s;
            let (ma, mr) = mass.split_at(n);
            mass = mr;
            let (va, vr) = vol0.split_at(n);
            vol0 = vr;
            out.push(View {
                start: s,
                x: take_split!(x, n),
                v: take_split!(v, n),
                f: take_split!(f, n),
                f_prev: take_split!(f_prev, n),
                stress: take_split!(stress, n),
                q: take_split_opt!(q, n),
                q_work: take_split_opt!(q_work, n),
                dx: take_split_opt!(dx, n),
                u: take_split_opt!(u, n),
                lp: take_split!(lp, n),
                status: take_split!(status, n),
                info: take_split!(info, n),
                state: take_split!(states[b], n * lens[b]),
                mass: ma,
                vol0: va,
            });
            pos = e;
        }
        out
    }
}

impl<'a> View<'a> {
    /// Splits the view into consecutive views of at most `size` particles; `ns` is the state
    /// length per particle.
    pub fn split(self, size: usize, ns: usize) -> Vec<View<'a>> {
        let mut out = Vec::with_capacity(self.x.len().div_ceil(size.max(1)));
        let mut rest = self;
        while !rest.x.is_empty() {
            let k = size.min(rest.x.len());
            let (a, b) = rest.split_at(k, ns);
            out.push(a);
            rest = b;
        }
        out
    }

    fn split_at(self, k: usize, ns: usize) -> (View<'a>, View<'a>) {
        let (x0, x1) = self.x.split_at_mut(k);
        let (v0, v1) = self.v.split_at_mut(k);
        let (f0, f1) = self.f.split_at_mut(k);
        let (fp0, fp1) = self.f_prev.split_at_mut(k);
        let (s0, s1) = self.stress.split_at_mut(k);
        let (q0, q1) = split_opt(self.q, k);
        let (w0, w1) = split_opt(self.q_work, k);
        let (d0, d1) = split_opt(self.dx, k);
        let (u0, u1) = split_opt(self.u, k);
        let (l0, l1) = self.lp.split_at_mut(k);
        let (st0, st1) = self.status.split_at_mut(k);
        let (i0, i1) = self.info.split_at_mut(k);
        let (y0, y1) = self.state.split_at_mut(k * ns);
        let (m0, m1) = self.mass.split_at(k);
        let (o0, o1) = self.vol0.split_at(k);
        (
            View {
                start: self.start,
                x: x0,
                v: v0,
                f: f0,
                f_prev: fp0,
                stress: s0,
                q: q0,
                q_work: w0,
                dx: d0,
                u: u0,
                lp: l0,
                status: st0,
                info: i0,
                state: y0,
                mass: m0,
                vol0: o0,
            },
            View {
                start: self.start + k,
                x: x1,
                v: v1,
                f: f1,
                f_prev: fp1,
                stress: s1,
                q: q1,
                q_work: w1,
                dx: d1,
                u: u1,
                lp: l1,
                status: st1,
                info: i1,
                state: y1,
                mass: m1,
                vol0: o1,
            },
        )
    }
}
