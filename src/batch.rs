//! Batch update over n points with caller-owned flat arrays and explicit strides, so that
//! point-major (MGIS-like) and component-major (VUMAT-like) layouts both work. Arrays with
//! contiguous components are updated in place; strided ones pass through point-major
//! scratch rows a block of points at a time. The C entry point `tr_material_update_batch`
//! and the bundled host both call [`update_batch`].
#![forbid(unsafe_code)]

use crate::material::{Material, Reliability, StepInfo, UpdateError, UpdateErrorKind};

/// Where component `c` of point `p` lives: `p * point + c * component`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strides {
    /// Distance between consecutive points.
    pub point: usize,
    /// Distance between consecutive components of one point.
    pub component: usize,
}

impl Strides {
    /// Point stride `point`, component stride `component`.
    pub const fn new(point: usize, component: usize) -> Strides {
        Strides { point, component }
    }

    /// Point-major: the `ncomp` components of a point are contiguous.
    pub fn point_major(ncomp: usize) -> Strides {
        Strides {
            point: ncomp,
            component: 1,
        }
    }

    /// Component-major: component `c` of all `n` points is contiguous.
    pub fn component_major(n: usize) -> Strides {
        Strides {
            point: 1,
            component: n,
        }
    }

    #[cfg(test)]
    fn at(&self, p: usize, c: usize) -> usize {
        p * self.point + c * self.component
    }

    /// True when the last element of `n` points x `ncomp` components lies inside `len`
    /// values (always, when nothing is addressed).
    pub fn fits(&self, n: usize, ncomp: usize, len: usize) -> bool {
        if n == 0 || ncomp == 0 {
            return true;
        }
        let last = (n - 1).checked_mul(self.point).and_then(|a| {
            (ncomp - 1)
                .checked_mul(self.component)
                .and_then(|b| a.checked_add(b))
        });
        matches!(last, Some(i) if i < len)
    }

    /// True when every (point, component) of `n` points x `ncomp` components has its own
    /// element: the points are blocks of components (point stride >= ncomp x component
    /// stride) or the components are blocks of points (component stride >= n x point
    /// stride). Other layouts are refused for writable arrays.
    pub fn distinct(&self, n: usize, ncomp: usize) -> bool {
        let (p, c) = (self.point, self.component);
        match (n, ncomp) {
            (0, _) | (_, 0) | (1, 1) => true,
            (1, _) => c >= 1,
            (_, 1) => p >= 1,
            _ => (c >= 1 && p >= ncomp.saturating_mul(c)) || (p >= 1 && c >= n.saturating_mul(p)),
        }
    }

    fn check(&self, name: &str, n: usize, ncomp: usize, len: usize) -> Result<(), UpdateError> {
        if self.fits(n, ncomp, len) {
            return Ok(());
        }
        Err(UpdateError {
                kind: UpdateErrorKind::InvalidArgument,
                message: format!(
                    "{name}: {n} points x {ncomp} components with strides ({}, {}) do not fit in {len} values",
                    self.point, self.component
                ),
                pnewdt: 1.0,
            })
    }
}

/// A read-only strided array: component `c` of point `p` is `data[p * strides.point + c *
/// strides.component]`.
#[derive(Clone, Copy, Debug)]
pub struct Strided<'a> {
    /// The values.
    pub data: &'a [f64],
    /// Where each point and component lives in `data`.
    pub strides: Strides,
}

/// A writable strided array (same addressing as [`Strided`]).
#[derive(Debug)]
pub struct StridedMut<'a> {
    /// The values.
    pub data: &'a mut [f64],
    /// Where each point and component lives in `data`.
    pub strides: Strides,
}

impl<'a> Strided<'a> {
    /// `data` with the given strides.
    pub fn new(data: &'a [f64], strides: Strides) -> Self {
        Strided { data, strides }
    }

    /// `data` point-major, `ncomp` components per point.
    pub fn point_major(data: &'a [f64], ncomp: usize) -> Self {
        Strided::new(data, Strides::point_major(ncomp))
    }
}

impl<'a> StridedMut<'a> {
    /// `data` with the given strides.
    pub fn new(data: &'a mut [f64], strides: Strides) -> Self {
        StridedMut { data, strides }
    }

    /// `data` point-major, `ncomp` components per point.
    pub fn point_major(data: &'a mut [f64], ncomp: usize) -> Self {
        StridedMut::new(data, Strides::point_major(ncomp))
    }
}

/// The caller-owned arrays of one batch: deformation gradients at the start and end of the
/// increment (9 row-major components per point), the stress out (6, Voigt 11, 22, 33, 12,
/// 13, 23) and the state (`Material::state_len` per point), each with its own strides.
#[derive(Debug)]
pub struct BatchArrays<'a> {
    /// F at the start of the increment.
    pub f0: Strided<'a>,
    /// F at the end of the increment.
    pub f1: Strided<'a>,
    /// Cauchy stress, written for every updated point.
    pub stress: StridedMut<'a>,
    /// Per-point state, updated in place.
    pub state: StridedMut<'a>,
}

impl<'a> BatchArrays<'a> {
    /// The arrays from point `start` on (a reborrow: point 0 of the result is point `start`).
    pub fn from_point(&mut self, start: usize) -> BatchArrays<'_> {
        let at = |s: Strides| start * s.point;
        BatchArrays {
            f0: Strided::new(&self.f0.data[at(self.f0.strides)..], self.f0.strides),
            f1: Strided::new(&self.f1.data[at(self.f1.strides)..], self.f1.strides),
            stress: StridedMut::new(
                &mut self.stress.data[at(self.stress.strides)..],
                self.stress.strides,
            ),
            state: StridedMut::new(
                &mut self.state.data[at(self.state.strides)..],
                self.state.strides,
            ),
        }
    }

    /// Every array point-major (`ns` = the material's state length).
    pub fn point_major(
        f0: &'a [f64],
        f1: &'a [f64],
        stress: &'a mut [f64],
        state: &'a mut [f64],
        ns: usize,
    ) -> Self {
        BatchArrays {
            f0: Strided::point_major(f0, 9),
            f1: Strided::point_major(f1, 9),
            stress: StridedMut::point_major(stress, 6),
            state: StridedMut::point_major(state, ns),
        }
    }
}

/// Outcome of a batch: the worst status, the smallest step-cut factor and the first failure.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchReport {
    /// Number of points updated successfully (reliable or unreliable).
    pub updated: usize,
    /// Number of points that returned unreliable.
    pub unreliable: usize,
    /// Smallest PNEWDT over all points (1 when every point was reliable).
    pub min_pnewdt: f64,
    /// Largest longitudinal wave speed over the updated points \[m/s\].
    pub max_wave_speed: f64,
    /// First point that could not be updated, with its error; that point's stress and state
    /// are untouched (the other points are updated).
    pub first_error: Option<(usize, UpdateError)>,
}

/// Points per block when an array is strided (component stride ≠ 1): its components are
/// copied a block at a time into point-major scratch rows, so that each component column
/// is read and written as one contiguous run of `BLOCK` values rather than one scattered
/// value per point and update. 32 points of a 20-bin state, F0, F1 and the stress are
/// 12.5 KiB, well inside L1.
const BLOCK: usize = 32;

/// Updates `n` points over one increment `dt`. F arrays hold 9 row-major components per
/// point, stress 6 (Voigt 11, 22, 33, 12, 13, 23), state `m.state_len()`. `infos`, when
/// given, receives each point's report (left unchanged for a failed point).
///
/// Arrays whose components are contiguous (component stride 1, any point stride) are
/// updated in place; the others are copied through point-major scratch `BLOCK` points at
/// a time. Either way each point gets the computation of [`Material::update`] (dt and the
/// state length checked once for the batch), with the same result to the bit.
pub fn update_batch(
    m: &Material,
    dt: f64,
    n: usize,
    arrays: BatchArrays<'_>,
    mut infos: Option<&mut [StepInfo]>,
) -> Result<BatchReport, UpdateError> {
    let BatchArrays {
        f0,
        f1,
        stress,
        state,
    } = arrays;
    let (f0_strides, f1_strides) = (f0.strides, f1.strides);
    let (stress_strides, state_strides) = (stress.strides, state.strides);
    let (f0, f1, stress, state) = (f0.data, f1.data, stress.data, state.data);
    let ns = m.state_len();
    f0_strides.check("f0", n, 9, f0.len())?;
    f1_strides.check("f1", n, 9, f1.len())?;
    stress_strides.check("stress", n, 6, stress.len())?;
    state_strides.check("state", n, ns, state.len())?;
    if let Some(inf) = infos.as_deref() {
        if inf.len() < n {
            return Err(UpdateError {
                kind: UpdateErrorKind::InvalidArgument,
                message: format!("infos must hold {n} entries, got {}", inf.len()),
                pnewdt: 1.0,
            });
        }
    }
    let mut report = BatchReport {
        updated: 0,
        unreliable: 0,
        min_pnewdt: 1.0,
        max_wave_speed: 0.0,
        first_error: None,
    };
    if n == 0 {
        return Ok(report);
    }
    // dt is the same for every point: checked once here, as is each point's state length
    // (the row slices below have exactly `ns` values). A bad dt fails every point, with
    // the error a single call would give.
    if let Err(e) = m.check_call(dt, ns) {
        report.min_pnewdt = report.min_pnewdt.min(e.pnewdt);
        report.first_error = Some((0, e));
        return Ok(report);
    }
    // An empty state is the empty slice at 0 for every point.
    let state_strides = if ns == 0 {
        Strides {
            point: 0,
            component: 1,
        }
    } else {
        state_strides
    };
    let strided = |s: Strides, ncomp: usize| s.component != 1 && ncomp > 1;
    let (g0, g1, gs, gx) = (
        strided(f0_strides, 9),
        strided(f1_strides, 9),
        strided(stress_strides, 6),
        strided(state_strides, ns),
    );
    if !(g0 || g1 || gs || gx) {
        update_rows(
            m,
            dt,
            n,
            Rows::new(f0, f0_strides.point),
            Rows::new(f1, f1_strides.point),
            RowsMut::new(stress, stress_strides.point),
            RowsMut::new(state, state_strides.point),
            infos,
            0,
            &mut report,
        );
        return Ok(report);
    }

    // Scratch rows for the strided arrays only (one allocation per batch, none per point).
    let width = |g: bool, ncomp: usize| if g { BLOCK * ncomp } else { 0 };
    let mut scratch = vec![0.0; width(g0, 9) + width(g1, 9) + width(gs, 6) + width(gx, ns)];
    let (b0, rest) = scratch.split_at_mut(width(g0, 9));
    let (b1, rest) = rest.split_at_mut(width(g1, 9));
    let (bs, bx) = rest.split_at_mut(width(gs, 6));
    let mut start = 0;
    while start < n {
        let k = BLOCK.min(n - start);
        if g0 {
            gather(f0, f0_strides, start, k, 9, b0);
        }
        if g1 {
            gather(f1, f1_strides, start, k, 9, b1);
        }
        if gs {
            gather(stress, stress_strides, start, k, 6, bs);
        }
        if gx {
            gather(state, state_strides, start, k, ns, bx);
        }
        // Row strides: packed in the scratch, the caller's point stride in place.
        let row = |s: Strides, g: bool, ncomp: usize| if g { ncomp } else { s.point };
        let at = |s: Strides| start * s.point;
        let v0 = if g0 { &*b0 } else { &f0[at(f0_strides)..] };
        let v1 = if g1 { &*b1 } else { &f1[at(f1_strides)..] };
        let vs = if gs {
            &mut *bs
        } else {
            &mut stress[at(stress_strides)..]
        };
        let vx = if gx {
            &mut *bx
        } else {
            &mut state[at(state_strides)..]
        };
        update_rows(
            m,
            dt,
            k,
            Rows::new(v0, row(f0_strides, g0, 9)),
            Rows::new(v1, row(f1_strides, g1, 9)),
            RowsMut::new(vs, row(stress_strides, gs, 6)),
            RowsMut::new(vx, row(state_strides, gx, ns)),
            infos.as_deref_mut().map(|i| &mut i[start..start + k]),
            start,
            &mut report,
        );
        // A failed point's rows still hold what was gathered, so writing every row back
        // leaves its stress and state as they were.
        if gs {
            scatter(bs, stress, stress_strides, start, k, 6);
        }
        if gx {
            scatter(bx, state, state_strides, start, k, ns);
        }
        start += k;
    }
    Ok(report)
}

/// Rows of contiguous values in `v` (a shared or a mutable slice), `stride` apart.
struct Rows<S> {
    v: S,
    stride: usize,
}

impl<S> Rows<S> {
    fn new(v: S, stride: usize) -> Self {
        Rows { v, stride }
    }
}

/// Mutable rows, `stride` apart.
type RowsMut<'a> = Rows<&'a mut [f64]>;

/// The point loop over row-addressed arrays: each point through
/// [`Material::update_checked`] (dt and the state length are checked once by the caller),
/// its outcome folded into `report` (`first` is the batch index of row 0).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_rows(
    m: &Material,
    dt: f64,
    n: usize,
    f0: Rows<&[f64]>,
    f1: Rows<&[f64]>,
    stress: RowsMut,
    state: RowsMut,
    infos: Option<&mut [StepInfo]>,
    first: usize,
    report: &mut BatchReport,
) {
    let ns = m.state_len();
    if ns > 0 && (f0.stride, f1.stride, stress.stride, state.stride) == (9, 9, 6, ns) {
        // Packed rows: exact chunks, no bounds check per point.
        let rows = f0.v[..9 * n]
            .chunks_exact(9)
            .zip(f1.v[..9 * n].chunks_exact(9))
            .zip(stress.v[..6 * n].chunks_exact_mut(6))
            .zip(state.v[..ns * n].chunks_exact_mut(ns));
        let mut infos = infos.map(|i| i.iter_mut());
        for (p, (((a, b), sig), x)) in rows.enumerate() {
            let info = infos.as_mut().and_then(Iterator::next);
            let result = match (a.try_into(), b.try_into(), sig.try_into()) {
                (Ok(a), Ok(b), Ok(sig)) => m.update_checked(dt, [a, b], sig, x),
                _ => Err(outside(first + p)),
            };
            report.record(first + p, result, info);
        }
        return;
    }
    let mut infos = infos.map(|i| i.iter_mut());
    // Row offsets advance by their strides (no multiply per point).
    let (mut o0, mut o1, mut os, mut ox) = (0, 0, 0, 0);
    for p in 0..n {
        let a = f0.v.get(o0..).and_then(<[f64]>::first_chunk::<9>);
        let b = f1.v.get(o1..).and_then(<[f64]>::first_chunk::<9>);
        let sig = stress
            .v
            .get_mut(os..)
            .and_then(<[f64]>::first_chunk_mut::<6>);
        let result = match (a, b, sig, state.v.get_mut(ox..ox + ns)) {
            (Some(a), Some(b), Some(sig), Some(x)) => m.update_checked(dt, [a, b], sig, x),
            _ => Err(outside(first + p)),
        };
        report.record(first + p, result, infos.as_mut().and_then(Iterator::next));
        (o0, o1, os, ox) = (
            o0 + f0.stride,
            o1 + f1.stride,
            os + stress.stride,
            ox + state.stride,
        );
    }
}

/// A point whose rows do not fit its arrays: unreachable after the stride checks, and
/// reported rather than trusted.
#[cold]
fn outside(p: usize) -> UpdateError {
    UpdateError {
        kind: UpdateErrorKind::InvalidArgument,
        message: format!("point {p} lies outside its arrays"),
        pnewdt: 1.0,
    }
}

impl BatchReport {
    /// Folds one point's outcome into the report, and its step report into `info`.
    #[inline(always)]
    fn record(
        &mut self,
        p: usize,
        result: Result<StepInfo, UpdateError>,
        info: Option<&mut StepInfo>,
    ) {
        match result {
            Ok(step) => {
                self.updated += 1;
                if step.reliability == Reliability::Unreliable {
                    self.unreliable += 1;
                }
                // pnewdt and the wave speed are finite (H-22): plain comparisons suffice.
                if step.pnewdt < self.min_pnewdt {
                    self.min_pnewdt = step.pnewdt;
                }
                if step.wave_speed > self.max_wave_speed {
                    self.max_wave_speed = step.wave_speed;
                }
                if let Some(i) = info {
                    *i = step;
                }
            }
            Err(e) => {
                self.min_pnewdt = self.min_pnewdt.min(e.pnewdt);
                if self.first_error.is_none() {
                    self.first_error = Some((p, e));
                }
            }
        }
    }
}

/// Copies points `start..start + k` of a strided array into point-major rows of `ncomp`,
/// one component column at a time (contiguous reads when the point stride is 1).
fn gather(v: &[f64], s: Strides, start: usize, k: usize, ncomp: usize, rows: &mut [f64]) {
    let rows = &mut rows[..k * ncomp];
    for c in 0..ncomp {
        let base = start * s.point + c * s.component;
        if s.point == 1 {
            for (r, &x) in rows.chunks_exact_mut(ncomp).zip(&v[base..base + k]) {
                r[c] = x;
            }
        } else {
            for (i, r) in rows.chunks_exact_mut(ncomp).enumerate() {
                r[c] = v[base + i * s.point];
            }
        }
    }
}

/// Writes point-major rows back to points `start..start + k` of a strided array.
fn scatter(rows: &[f64], v: &mut [f64], s: Strides, start: usize, k: usize, ncomp: usize) {
    let rows = &rows[..k * ncomp];
    for c in 0..ncomp {
        let base = start * s.point + c * s.component;
        if s.point == 1 {
            for (r, x) in rows.chunks_exact(ncomp).zip(&mut v[base..base + k]) {
                *x = r[c];
            }
        } else {
            for (i, r) in rows.chunks_exact(ncomp).enumerate() {
                v[base + i * s.point] = r[c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::IDENTITY;

    /// Packed, padded and strided layouts (in place, and through the scratch rows of one
    /// full block of 32 points and a partial one) give the single-call results bit for bit
    /// over 37 points, and the one point with a bad F (det F < 0) keeps its stress and
    /// state as they were in every layout.
    #[test]
    fn every_layout_matches_single_calls_and_leaves_a_failed_point_alone() {
        let m = Material::preset("basalt").unwrap();
        let (n, ns, bad) = (37, m.state_len(), 20);
        let mut one = vec![0.0; ns];
        m.init_state(&mut one).unwrap();
        // A damaging compression with some shear, different for every point.
        let f1 = |p: usize| {
            let e = 2e-3 + 1e-4 * p as f64;
            let mut f = [
                (-e).exp(),
                1e-4 * p as f64,
                0.0,
                0.0,
                (0.3 * e).exp(),
                0.0,
                0.0,
                0.0,
                (0.3 * e).exp(),
            ];
            if p == bad {
                f[0] = -1.0;
            }
            f
        };
        let dt = 1e-7;
        let mut want_sig = vec![[7.0; 6]; n];
        let mut want_state = vec![one.clone(); n];
        for p in 0..n {
            let r = m.update(dt, &IDENTITY, &f1(p), &mut want_sig[p], &mut want_state[p]);
            assert_eq!(r.is_err(), p == bad);
        }
        assert!(want_state
            .iter()
            .any(|s| s[m.layout().damage.unwrap()] > 0.0));
        // (point stride, component stride) per array for each layout.
        let point_major: fn(usize) -> Strides = Strides::point_major;
        let component_major: fn(usize) -> Strides = |_| Strides::component_major(37);
        let padded: fn(usize) -> Strides = |k| Strides {
            point: k + 3,
            component: 1,
        };
        // The VUMAT adapter's case: F packed, stress and state by component.
        let mixed: fn(usize) -> Strides = |k| {
            if k == 9 {
                Strides::point_major(9)
            } else {
                Strides::component_major(37)
            }
        };
        // Neither stride 1: the gather's general branch.
        let spread: fn(usize) -> Strides = |_| Strides {
            point: 2,
            component: 2 * 37 + 1,
        };
        let layouts = [
            ("point-major", point_major),
            ("component-major", component_major),
            ("padded", padded),
            ("mixed", mixed),
            ("spread", spread),
        ];
        for (name, strides) in layouts {
            let (sf, ss, sx) = (strides(9), strides(6), strides(ns));
            let len = |s: Strides, k: usize| (n - 1) * s.point + (k - 1) * s.component + 1;
            let (mut a, mut b) = (vec![0.0; len(sf, 9)], vec![0.0; len(sf, 9)]);
            let mut sig = vec![7.0; len(ss, 6)];
            let mut state = vec![-1.0; len(sx, ns)];
            for p in 0..n {
                for c in 0..9 {
                    a[sf.at(p, c)] = IDENTITY[c];
                    b[sf.at(p, c)] = f1(p)[c];
                }
                for c in 0..ns {
                    state[sx.at(p, c)] = one[c];
                }
            }
            let arrays = BatchArrays {
                f0: Strided::new(&a, sf),
                f1: Strided::new(&b, sf),
                stress: StridedMut::new(&mut sig, ss),
                state: StridedMut::new(&mut state, sx),
            };
            let rep = update_batch(&m, dt, n, arrays, None).unwrap();
            assert_eq!(rep.updated, n - 1, "{name}");
            assert_eq!(rep.first_error.as_ref().map(|e| e.0), Some(bad), "{name}");
            for p in 0..n {
                for c in 0..6 {
                    assert_eq!(sig[ss.at(p, c)], want_sig[p][c], "{name}: stress {p} {c}");
                }
                for c in 0..ns {
                    assert_eq!(
                        state[sx.at(p, c)],
                        want_state[p][c],
                        "{name}: state {p} {c}"
                    );
                }
            }
        }
    }

    #[test]
    fn writable_layouts_must_not_alias() {
        let d = |n, ncomp, p, c| Strides::new(p, c).distinct(n, ncomp);
        assert!(d(5, 6, 6, 1) && d(5, 6, 1, 5) && d(5, 6, 8, 1));
        assert!(!d(5, 6, 3, 1) && !d(5, 6, 0, 1) && !d(5, 6, 1, 4));
        assert!(d(1, 6, 0, 1) && !d(1, 6, 0, 0));
        assert!(d(4, 1, 1, 0) && !d(4, 1, 0, 7));
        assert!(d(0, 6, 0, 0) && d(3, 0, 0, 0));
    }

    /// A bad dt fails every point with the single call's message and writes nothing.
    #[test]
    fn a_bad_dt_fails_the_whole_batch_and_writes_nothing() {
        let m = Material::preset("pyrex").unwrap();
        let (n, ns) = (5, m.state_len());
        let f: Vec<f64> = (0..n).flat_map(|_| IDENTITY).collect();
        let mut sig = vec![3.0; 6 * n];
        let mut state = vec![0.0; ns * n];
        for x in state.chunks_exact_mut(ns) {
            m.init_state(x).unwrap();
        }
        let before = state.clone();
        for dt in [-1e-9, f64::NAN, f64::INFINITY] {
            let arrays = BatchArrays::point_major(&f, &f, &mut sig, &mut state, ns);
            let rep = update_batch(&m, dt, n, arrays, None).unwrap();
            assert_eq!(rep.updated, 0);
            let (p, e) = rep.first_error.unwrap();
            assert_eq!(p, 0);
            assert_eq!(e.kind, UpdateErrorKind::InvalidArgument);
            assert!(e.message.contains("dt must be finite"), "{}", e.message);
            assert!(sig.iter().all(|&v| v == 3.0));
            assert_eq!(state, before);
        }
    }
}
