//! Batch update over n points with caller-owned flat arrays and explicit strides, so that
//! point-major (MGIS-like) and component-major (VUMAT-like) layouts both work without copies.
//! The C entry point `tr_material_update_batch` and the bundled host both call
//! [`update_batch`].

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

    #[inline]
    fn at(&self, p: usize, c: usize) -> usize {
        p * self.point + c * self.component
    }

    /// The `N` components of point `p`: a view into `v` when they are contiguous, else
    /// gathered into `buf`.
    #[inline]
    fn view<'a, const N: usize>(
        &self,
        v: &'a [f64],
        p: usize,
        buf: &'a mut [f64; N],
    ) -> &'a [f64; N] {
        if self.component == 1 {
            let start = p * self.point;
            if let Ok(a) = <&[f64; N]>::try_from(&v[start..start + N]) {
                return a;
            }
        }
        for (c, x) in buf.iter_mut().enumerate() {
            *x = v[self.at(p, c)];
        }
        buf
    }

    fn check(&self, name: &str, n: usize, ncomp: usize, len: usize) -> Result<(), UpdateError> {
        if n == 0 || ncomp == 0 {
            return Ok(());
        }
        let last = (n - 1).checked_mul(self.point).and_then(|a| {
            (ncomp - 1)
                .checked_mul(self.component)
                .and_then(|b| a.checked_add(b))
        });
        match last {
            Some(i) if i < len => Ok(()),
            _ => Err(UpdateError {
                kind: UpdateErrorKind::InvalidArgument,
                message: format!(
                    "{name}: {n} points x {ncomp} components with strides ({}, {}) do not fit in {len} values",
                    self.point, self.component
                ),
                pnewdt: 1.0,
            }),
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
    /// Largest longitudinal wave speed over the updated points [m/s].
    pub max_wave_speed: f64,
    /// First point that could not be updated, with its error; that point's stress and state
    /// are untouched (the other points are updated).
    pub first_error: Option<(usize, UpdateError)>,
}

/// Updates `n` points over one increment `dt`. F arrays hold 9 row-major components per
/// point, stress 6 (Voigt 11, 22, 33, 12, 13, 23), state `m.state_len()`. `infos`, when
/// given, receives each point's report (left unchanged for a failed point).
#[allow(clippy::too_many_arguments)]
pub fn update_batch(
    m: &Material,
    dt: f64,
    n: usize,
    f0: &[f64],
    f0_strides: Strides,
    f1: &[f64],
    f1_strides: Strides,
    stress: &mut [f64],
    stress_strides: Strides,
    state: &mut [f64],
    state_strides: Strides,
    mut infos: Option<&mut [StepInfo]>,
) -> Result<BatchReport, UpdateError> {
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
    let contiguous_state = state_strides.component == 1 || ns <= 1;
    let mut scratch = if contiguous_state {
        Vec::new()
    } else {
        vec![0.0; ns]
    };
    let (mut buf0, mut buf1, mut sig) = ([0.0; 9], [0.0; 9], [0.0; 6]);
    // Contiguous stress: the update writes it in place (only on success, §22.6).
    let in_place = stress_strides.component == 1;
    for p in 0..n {
        let a = f0_strides.view(f0, p, &mut buf0);
        let b = f1_strides.view(f1, p, &mut buf1);
        let result = {
            let sig_out: &mut [f64; 6] = if in_place {
                let start = p * stress_strides.point;
                (&mut stress[start..start + 6])
                    .try_into()
                    .unwrap_or(&mut sig)
            } else {
                &mut sig
            };
            if contiguous_state {
                let start = if ns == 0 { 0 } else { state_strides.at(p, 0) };
                m.update(dt, a, b, sig_out, &mut state[start..start + ns])
            } else {
                for (c, s) in scratch.iter_mut().enumerate() {
                    *s = state[state_strides.at(p, c)];
                }
                let r = m.update(dt, a, b, sig_out, &mut scratch);
                if r.is_ok() {
                    for (c, s) in scratch.iter().enumerate() {
                        state[state_strides.at(p, c)] = *s;
                    }
                }
                r
            }
        };
        match result {
            Ok(info) => {
                if !in_place {
                    for (c, s) in sig.iter().enumerate() {
                        stress[stress_strides.at(p, c)] = *s;
                    }
                }
                report.updated += 1;
                if info.reliability == Reliability::Unreliable {
                    report.unreliable += 1;
                }
                // pnewdt and the wave speed are finite (H-22): plain comparisons suffice.
                if info.pnewdt < report.min_pnewdt {
                    report.min_pnewdt = info.pnewdt;
                }
                if info.wave_speed > report.max_wave_speed {
                    report.max_wave_speed = info.wave_speed;
                }
                if let Some(inf) = infos.as_deref_mut() {
                    inf[p] = info;
                }
            }
            Err(e) => {
                report.min_pnewdt = report.min_pnewdt.min(e.pnewdt);
                if report.first_error.is_none() {
                    report.first_error = Some((p, e));
                }
            }
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::IDENTITY;

    /// Point-major, component-major and padded strides give the single-call results bit for
    /// bit over 37 points (two full blocks and a partial one), and the one point with a bad
    /// F (det F < 0) keeps its stress and state as they were in every layout.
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
        let layouts = [
            ("point-major", point_major),
            ("component-major", component_major),
            ("padded", padded),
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
            let rep = update_batch(
                &m, dt, n, &a, sf, &b, sf, &mut sig, ss, &mut state, sx, None,
            )
            .unwrap();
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
}
