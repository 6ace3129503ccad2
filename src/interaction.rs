//! Self-consistent crack interaction (MODEL_SPEC §7.4): the uniform stress σ^e inside the
//! undamaged ellipse around a flaw, embedded in a matrix whose compliance carries the
//! wing-crack damage D. The paper (section 2.3.3) names the method; §7.4 fixes the equations.

use nalgebra::Complex;

type C64 = Complex<f64>;

/// Ellipse constants of (7.5), independent of the flaw density (§17.6).
fn ellipse_constants() -> (f64, f64) {
    let a_e = 1.4416 * 0.5f64.sqrt();
    let b_e = 1.0 / (std::f64::consts::PI * a_e);
    let r = std::f64::consts::PI.sqrt();
    (0.5 * (a_e + b_e) * r, 0.5 * (a_e - b_e) * r)
}

/// Why the self-consistent solve failed (an error of the increment, §22.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InteractionError {
    /// |g_j| ≥ 1 or a non-finite root (hazard H-11, very large D).
    RootOutOfRange(f64),
    /// The linear system had no finite solution.
    Singular,
}

/// In-plane stress (σ11, σ22, σ12) in the (1 = σ_min, 2 = σ_max) frame.
pub type PlaneStress = (f64, f64, f64);

/// σ^e for damage `d` and extreme principal stresses (σ_min, σ_max), with the matrix moduli
/// from the undamaged tangent bulk modulus `k_t` and shear modulus `g0` (§22.3 e item 4).
/// Guarded at the branch change Δ = 0 (hazard H-10) by averaging the solutions at
/// D(1 ∓ 1e-6).
pub fn ellipse_stress(
    d: f64,
    sigma_min: f64,
    sigma_max: f64,
    k_t: f64,
    g0: f64,
    plane_strain: bool,
) -> Result<PlaneStress, InteractionError> {
    if d <= 0.0 {
        return Ok((sigma_min, sigma_max, 0.0));
    }
    let m = Matrix::new(d, k_t, g0, plane_strain);
    let b = m.s1122 + 2.0 * m.s1212;
    let disc = 4.0 * b * b - 4.0 * m.s2222 * m.s1111;
    if disc.abs() <= 1e-12 * (2.0 * b) * (2.0 * b) {
        let lo =
            Matrix::new(d * (1.0 - 1e-6), k_t, g0, plane_strain).solve(sigma_min, sigma_max)?;
        let hi =
            Matrix::new(d * (1.0 + 1e-6), k_t, g0, plane_strain).solve(sigma_min, sigma_max)?;
        return Ok((
            0.5 * (lo.0 + hi.0),
            0.5 * (lo.1 + hi.1),
            0.5 * (lo.2 + hi.2),
        ));
    }
    m.solve(sigma_min, sigma_max)
}

/// Damaged matrix compliance in the crack frame, (7.3)–(7.4), reduced for plane strain.
struct Matrix {
    s1111: f64,
    s2222: f64,
    s1122: f64,
    s1212: f64,
    kolosov: f64,
    g0: f64,
}

impl Matrix {
    fn new(d: f64, k_t: f64, g0: f64, plane_strain: bool) -> Matrix {
        // (5.5): ν and E of the undamaged matrix at the current density.
        let nu = (3.0 * k_t - 2.0 * g0) / (6.0 * k_t + 2.0 * g0);
        let e = 9.0 * k_t * g0 / (3.0 * k_t + g0);
        // (5.6): single-crack compliances.
        let z_n = 16.0 * (1.0 - nu * nu) / (3.0 * e);
        let z_r = z_n / (1.0 - 0.5 * nu);
        let z_c = -z_n / 8.0;
        // (7.3)–(7.4)
        let s1111 = 1.0 / e;
        let s3333 = 1.0 / e;
        let s2222 = 1.0 / e + 0.25 * z_r * d * (4.0 - 2.0 * nu);
        let s1212 = (1.0 + nu) / (2.0 * e) + 0.25 * z_r * d;
        let s1122 = -nu / e + z_c * d;
        let s1133 = -nu / e;
        let s2233 = -nu / e + z_c * d;
        if plane_strain {
            let c = invert_sym3([
                [s1111, s1122, s1133],
                [s1122, s2222, s2233],
                [s1133, s2233, s3333],
            ]);
            let delta = c[0][0] * c[1][1] - c[0][1] * c[0][1];
            Matrix {
                s1111: c[1][1] / delta,
                s2222: c[0][0] / delta,
                s1122: -c[0][1] / delta,
                s1212,
                kolosov: 3.0 - 4.0 * nu,
                g0,
            }
        } else {
            Matrix {
                s1111,
                s2222,
                s1122,
                s1212,
                kolosov: (3.0 - nu) / (1.0 + nu),
                g0,
            }
        }
    }

    /// (7.5)–(7.10) for one compliance.
    fn solve(&self, sigma_min: f64, sigma_max: f64) -> Result<PlaneStress, InteractionError> {
        let (c, dd) = ellipse_constants();
        let b = self.s1122 + 2.0 * self.s1212;
        let disc = 4.0 * b * b - 4.0 * self.s2222 * self.s1111;
        let real_branch = disc > 0.0;
        // (c) material roots x_j and g_j = (√x_j − 1)/(√x_j + 1)   (7.6)
        let (x1, x2) = if real_branch {
            let r = disc.sqrt();
            (
                C64::new((2.0 * b + r) / (2.0 * self.s2222), 0.0),
                C64::new((2.0 * b - r) / (2.0 * self.s2222), 0.0),
            )
        } else {
            let x = C64::new(b / self.s2222, (-disc).sqrt() / (2.0 * self.s2222));
            (x, x.conj())
        };
        let g = |x: C64| -> C64 {
            let r = principal_sqrt(x);
            (r - 1.0) / (r + 1.0)
        };
        // In the complex branch x2 = conj x1, so g2 = conj g1 (the principal root commutes
        // with conjugation off the negative real axis, where x never lies: Re x > 0 there).
        let g1 = g(x1);
        let g2 = if real_branch { g(x2) } else { g1.conj() };
        let gmax2 = g1.norm_sqr().max(g2.norm_sqr());
        if !gmax2.is_finite() || gmax2 >= 1.0 || (real_branch && (x1.re < 0.0 || x2.re < 0.0)) {
            return Err(InteractionError::RootOutOfRange(gmax2.sqrt()));
        }
        // Pass-through: max |g_j| ≤ 1e-6 (both branches: |g2| = |g1| in the complex one).
        if gmax2 <= 1e-12 {
            return Ok((sigma_min, sigma_max, 0.0));
        }
        // (7.7)
        let b1 = C64::new(self.s1122, 0.0) - x1 * self.s2222;
        let b2 = C64::new(self.s1122, 0.0) - x2 * self.s2222;
        let one = C64::new(1.0, 0.0);
        let delta1 = (one + g1) * b2 - (one - g1) * b1;
        let delta2 = (one + g2) * b1 - (one - g2) * b2;
        let rho1 = (one + g1) * b2 + (one - g1) * b1;
        let rho2 = (one + g2) * b1 + (one - g2) * b2;
        // (d) far-field coefficients (7.8)
        let r1 = (sigma_min + sigma_max) / 8.0;
        let r2 = (sigma_max - sigma_min) / 4.0;
        let (beta1, beta2) = if real_branch {
            let (a11, a12, a21, a22) = (g1.re, g2.re, 1.0 + g1.re * g1.re, 1.0 + g2.re * g2.re);
            let det = a11 * a22 - a12 * a21;
            let u = (r1 * a22 - a12 * r2) / det;
            let v = (a11 * r2 - a21 * r1) / det;
            (C64::new(u, 0.0), C64::new(v, 0.0))
        } else {
            // β2 = conj β1 = u − iv: Re[g β] = g_r u − g_i v, doubled.
            let a = one + g1 * g1;
            let (a11, a12, a21, a22) = (2.0 * g1.re, -2.0 * g1.im, 2.0 * a.re, -2.0 * a.im);
            let det = a11 * a22 - a12 * a21;
            let u = (r1 * a22 - a12 * r2) / det;
            let v = (a11 * r2 - a21 * r1) / det;
            (C64::new(u, v), C64::new(u, -v))
        };
        let h1 = beta1 * (g1 * dd + c);
        let h2 = beta2 * (g2 * dd + c);
        // (e) interaction system (7.9). The first two columns and the right-hand side are
        // real (for the complex branch because the pairs (g, b, δ, ρ, H) are conjugates), so
        // the unique solution has A1, A2 real and, in the complex branch, Q2 = conj Q1: (7.9)
        // is a 4×4 *real* system in (A1, A2, Q1, Q2) (real branch) or (A1, A2, Re Q1, Im Q1)
        // (complex branch; then σ^e_12 = −2 Im A2 = 0 exactly). `reference_solve` in the tests
        // keeps the complex 4×4 form and checks that both agree.
        let g0 = self.g0;
        let km1 = self.kolosov - 1.0;
        let mut a = if real_branch {
            let (g1, g2, d1, d2, p1, p2, h1, h2) = (
                g1.re, g2.re, delta1.re, delta2.re, rho1.re, rho2.re, h1.re, h2.re,
            );
            [
                [km1 * c, -dd, -p1 * g0, -p2 * g0, (d1 * h1 + d2 * h2) * g0],
                [km1 * dd, -c, -d1 * g0, -d2 * g0, (p1 * h1 + p2 * h2) * g0],
                [2.0 * c, dd, -1.0, -1.0, g1 * h1 + g2 * h2],
                [2.0 * dd, c, -g1, -g2, h1 + h2],
            ]
        } else {
            // c Q + conj(c) conj(Q) = 2 (Re c Re Q − Im c Im Q); u + conj(u) = 2 Re u.
            let two = 2.0;
            [
                [
                    km1 * c,
                    -dd,
                    -two * g0 * rho1.re,
                    two * g0 * rho1.im,
                    two * g0 * (delta1 * h1).re,
                ],
                [
                    km1 * dd,
                    -c,
                    -two * g0 * delta1.re,
                    two * g0 * delta1.im,
                    two * g0 * (rho1 * h1).re,
                ],
                [2.0 * c, dd, -two, 0.0, two * (g1 * h1).re],
                [2.0 * dd, c, -two * g1.re, two * g1.im, two * h1.re],
            ]
        };
        let z = solve4(&mut a).ok_or(InteractionError::Singular)?;
        // (7.10)
        let (a1, a2) = (z[0], z[1]);
        let out = (4.0 * a1 - 2.0 * a2, 4.0 * a1 + 2.0 * a2, 0.0);
        if out.0.is_finite() && out.1.is_finite() {
            Ok(out)
        } else {
            Err(InteractionError::Singular)
        }
    }
}

/// Principal square root by the algebraic formula (no atan2/hypot; |z| ~ 1 here).
#[inline]
fn principal_sqrt(z: C64) -> C64 {
    let m = (z.re * z.re + z.im * z.im).sqrt();
    let re = (0.5 * (m + z.re)).max(0.0).sqrt();
    let im = (0.5 * (m - z.re)).max(0.0).sqrt();
    C64::new(re, if z.im < 0.0 { -im } else { im })
}

/// Inverse of a symmetric 3×3 matrix by cofactors.
fn invert_sym3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    let c11 = m[0][0] * m[2][2] - m[0][2] * m[2][0];
    let c12 = m[0][2] * m[1][0] - m[0][0] * m[1][2];
    let c22 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let inv = 1.0 / det;
    [
        [c00 * inv, c01 * inv, c02 * inv],
        [c01 * inv, c11 * inv, c12 * inv],
        [c02 * inv, c12 * inv, c22 * inv],
    ]
}

/// Gaussian elimination with partial pivoting on a 4×4 real augmented matrix.
fn solve4(a: &mut [[f64; 5]; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let mut piv = col;
        for row in col + 1..4 {
            if a[row][col].abs() > a[piv][col].abs() {
                piv = row;
            }
        }
        let size = a[piv][col].abs();
        if size == 0.0 || !size.is_finite() {
            return None;
        }
        a.swap(col, piv);
        let inv = 1.0 / a[col][col];
        let pivot_row = a[col];
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] * inv;
            for (x, &t) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * t;
            }
        }
    }
    let mut z = [0.0; 4];
    for row in (0..4).rev() {
        let mut s = a[row][4];
        for k in row + 1..4 {
            s -= a[row][k] * z[k];
        }
        z[row] = s / a[row][row];
    }
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const K0: f64 = 5.069736e10;
    const G0: f64 = 29e9;

    #[test]
    fn ellipse_constants_match_spec_17_6() {
        let (c, d) = ellipse_constants();
        assert_relative_eq!(c, 1.180125, max_relative = 1e-6);
        assert_relative_eq!(d, 0.626653, max_relative = 1e-6);
        assert_relative_eq!(c * c - d * d, 1.0, max_relative = 1e-4);
    }

    /// §17.8, PTR-verified self-consistent stresses for basalt.
    #[test]
    fn self_consistent_stress_matches_spec_17_8() {
        type Case = (f64, [f64; 2], [f64; 2], [f64; 2]);
        let cases: [Case; 5] = [
            (
                0.001,
                [-999.9247702, 0.1211745594],
                [-999.9443001, 0.08969838572],
                [-999.8041705, -1000.523049],
            ),
            (
                0.05,
                [-996.5714934, 5.250493952],
                [-997.4323338, 3.892365242],
                [-989.1049465, -1022.367972],
            ),
            (
                0.1,
                [-993.7026885, 9.277839275],
                [-995.2355709, 6.881983769],
                [-976.4408339, -1039.057212],
            ),
            (
                0.2,
                [-989.1556099, 15.15103772],
                [-991.6491791, 11.23333747],
                [-947.7150117, -1062.473479],
            ),
            (
                0.3,
                [-985.7163978, 19.31028441],
                [-988.8281013, 14.29225429],
                [-916.2409088, -1078.208500],
            ),
        ];
        for (d, ps, pst, hyd) in cases {
            let r = ellipse_stress(d, -1e9, 0.0, K0, G0, true).unwrap();
            assert_relative_eq!(r.0 / 1e6, ps[0], max_relative = 1e-6);
            assert_relative_eq!(r.1 / 1e6, ps[1], max_relative = 1e-5);
            let r = ellipse_stress(d, -1e9, 0.0, K0, G0, false).unwrap();
            assert_relative_eq!(r.0 / 1e6, pst[0], max_relative = 1e-6);
            assert_relative_eq!(r.1 / 1e6, pst[1], max_relative = 1e-5);
            let r = ellipse_stress(d, -1e9, -1e9, K0, G0, true).unwrap();
            assert_relative_eq!(r.0 / 1e6, hyd[0], max_relative = 1e-6);
            assert_relative_eq!(r.1 / 1e6, hyd[1], max_relative = 1e-6);
            assert!(r.2.abs() < 1.0);
        }
    }

    /// (7.6)–(7.10) solved as printed: a 4×4 complex system in (A1, A2, Q1, Q2) by complex
    /// Gaussian elimination, with σ^e_12 = −2 Im A2. The reference for the real reduction.
    fn reference_solve(m: &Matrix, sigma_min: f64, sigma_max: f64) -> PlaneStress {
        let (c, dd) = ellipse_constants();
        let one = C64::new(1.0, 0.0);
        let b = m.s1122 + 2.0 * m.s1212;
        let disc = 4.0 * b * b - 4.0 * m.s2222 * m.s1111;
        let (x1, x2) = if disc > 0.0 {
            let r = disc.sqrt();
            (
                C64::new((2.0 * b + r) / (2.0 * m.s2222), 0.0),
                C64::new((2.0 * b - r) / (2.0 * m.s2222), 0.0),
            )
        } else {
            let x = C64::new(b / m.s2222, (-disc).sqrt() / (2.0 * m.s2222));
            (x, x.conj())
        };
        let g = |x: C64| (x.sqrt() - one) / (x.sqrt() + one);
        let (g1, g2) = (g(x1), g(x2));
        let b1 = C64::new(m.s1122, 0.0) - x1 * m.s2222;
        let b2 = C64::new(m.s1122, 0.0) - x2 * m.s2222;
        let delta1 = (one + g1) * b2 - (one - g1) * b1;
        let delta2 = (one + g2) * b1 - (one - g2) * b2;
        let rho1 = (one + g1) * b2 + (one - g1) * b1;
        let rho2 = (one + g2) * b1 + (one - g2) * b2;
        // (7.8) as a real 2×2 system in the real unknowns of (β1, β2).
        let r1 = (sigma_min + sigma_max) / 8.0;
        let r2 = (sigma_max - sigma_min) / 4.0;
        let (beta1, beta2) = if disc > 0.0 {
            let (a11, a12, a21, a22) = (g1.re, g2.re, 1.0 + g1.re * g1.re, 1.0 + g2.re * g2.re);
            let det = a11 * a22 - a12 * a21;
            let u = (r1 * a22 - a12 * r2) / det;
            let v = (a11 * r2 - a21 * r1) / det;
            (C64::new(u, 0.0), C64::new(v, 0.0))
        } else {
            let a = one + g1 * g1;
            let (a11, a12, a21, a22) = (2.0 * g1.re, -2.0 * g1.im, 2.0 * a.re, -2.0 * a.im);
            let det = a11 * a22 - a12 * a21;
            let u = (r1 * a22 - a12 * r2) / det;
            let v = (a11 * r2 - a21 * r1) / det;
            (C64::new(u, v), C64::new(u, -v))
        };
        let h1 = beta1 * (g1 * dd + c);
        let h2 = beta2 * (g2 * dd + c);
        let (g0, km1) = (m.g0, m.kolosov - 1.0);
        let r = |x: f64| C64::new(x, 0.0);
        let mut a = [
            [
                r(km1 * c),
                r(-dd),
                -rho1 * g0,
                -rho2 * g0,
                (delta1 * h1 + delta2 * h2).conj() * g0,
            ],
            [
                r(km1 * dd),
                r(-c),
                -delta1 * g0,
                -delta2 * g0,
                (rho1 * h1 + rho2 * h2).conj() * g0,
            ],
            [r(2.0 * c), r(dd), -one, -one, (g1 * h1 + g2 * h2).conj()],
            [r(2.0 * dd), r(c), -g1, -g2, (h1 + h2).conj()],
        ];
        for col in 0..4 {
            let piv = (col..4)
                .max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))
                .unwrap();
            a.swap(col, piv);
            for row in col + 1..4 {
                let f = a[row][col] / a[col][col];
                let pr = a[col];
                for k in col..5 {
                    a[row][k] -= f * pr[k];
                }
            }
        }
        let mut z = [C64::new(0.0, 0.0); 4];
        for row in (0..4).rev() {
            let mut s = a[row][4];
            for k in row + 1..4 {
                s -= a[row][k] * z[k];
            }
            z[row] = s / a[row][row];
        }
        (
            4.0 * z[0].re - 2.0 * z[1].re,
            4.0 * z[0].re + 2.0 * z[1].re,
            -2.0 * z[1].im,
        )
    }

    /// The real reduction of (7.9) agrees with the complex system as printed, on both
    /// branches, in plane strain and plane stress, for tension, compression and shear-like
    /// loading; and the complex system's σ^e_12 (−2 Im A2) vanishes, as the reduction states.
    #[test]
    fn real_reduction_matches_complex_system() {
        let mut branches = [0usize; 2];
        for plane_strain in [true, false] {
            for kt in [0.6 * K0, K0, 1.8 * K0] {
                for i in 1..=60 {
                    let d = 0.005 * i as f64;
                    let m = Matrix::new(d, kt, G0, plane_strain);
                    let b = m.s1122 + 2.0 * m.s1212;
                    let disc = 4.0 * b * b - 4.0 * m.s2222 * m.s1111;
                    if disc.abs() <= 1e-9 * (2.0 * b) * (2.0 * b) {
                        continue;
                    }
                    branches[usize::from(disc > 0.0)] += 1;
                    for (smin, smax) in [(-1e9, 0.0), (-1e9, -1e9), (-2e9, 3e8), (1e8, 4e8)] {
                        let fast = m.solve(smin, smax).unwrap();
                        let slow = reference_solve(&m, smin, smax);
                        let scale = smin.abs().max(smax.abs());
                        assert!(
                            (fast.0 - slow.0).abs() <= 1e-10 * scale
                                && (fast.1 - slow.1).abs() <= 1e-10 * scale,
                            "D = {d}, K_t = {kt:e}, plane strain {plane_strain}: {fast:?} vs {slow:?}"
                        );
                        assert!(slow.2.abs() <= 1e-10 * scale, "σ12 = {}", slow.2);
                        assert_eq!(fast.2, 0.0);
                    }
                }
            }
        }
        assert!(branches[0] > 10 && branches[1] > 10, "{branches:?}");
    }

    /// Hazard H-10: the solution is continuous and finite across the branch change near
    /// D = 0.1001 (basalt, plane strain).
    #[test]
    fn continuous_across_branch_change() {
        let mut prev = ellipse_stress(0.0995, -1e9, 0.0, K0, G0, true).unwrap();
        for i in 1..=200 {
            let d = 0.0995 + i as f64 * 1e-5;
            let r = ellipse_stress(d, -1e9, 0.0, K0, G0, true).unwrap();
            assert!(r.0.is_finite() && r.1.is_finite());
            assert!(
                (r.1 - prev.1).abs() < 0.05e6,
                "jump at D = {d}: {prev:?} -> {r:?}"
            );
            prev = r;
        }
    }

    /// No damage or equal principal stresses in an undamaged matrix pass through.
    #[test]
    fn undamaged_passes_through() {
        assert_eq!(
            ellipse_stress(0.0, -1e9, 2e8, K0, G0, true).unwrap(),
            (-1e9, 2e8, 0.0)
        );
    }
}
