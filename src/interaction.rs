//! Self-consistent crack interaction (MODEL_SPEC §7.4): the uniform stress σ^e inside the
//! undamaged ellipse around a flaw, embedded in a matrix whose compliance carries the
//! wing-crack damage D. The paper (section 2.3.3) names the method; §7.4 fixes the equations.
#![forbid(unsafe_code)]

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
        // One division for both (they share 3K + G); 1/E is a second, independent one.
        let r = 1.0 / (3.0 * k_t + g0);
        let nu = 0.5 * (3.0 * k_t - 2.0 * g0) * r;
        let e = 9.0 * k_t * g0 * r;
        let inv_e = (3.0 * k_t + g0) / (9.0 * k_t * g0);
        // (5.6): single-crack compliances.
        let z_n = 16.0 / 3.0 * (1.0 - nu * nu) * inv_e;
        let z_r = z_n / (1.0 - 0.5 * nu);
        let z_c = -z_n / 8.0;
        // (7.3)–(7.4)
        let s1111 = inv_e;
        let s2222 = inv_e + 0.25 * z_r * d * (4.0 - 2.0 * nu);
        let s1212 = (1.0 + nu) * 0.5 * inv_e + 0.25 * z_r * d;
        let s1122 = -nu * inv_e + z_c * d;
        if plane_strain {
            // ε33 = 0 eliminates σ33 = −(s1133 σ11 + s2233 σ22)/s3333: the in-plane
            // compliance is s_ij − s_i33 s_j33/s3333, with s1133 = −ν/E and s3333 = 1/E.
            let s1133 = -nu * inv_e;
            let s2233 = -nu * inv_e + z_c * d;
            Matrix {
                s1111: s1111 - s1133 * s1133 * e,
                s2222: s2222 - s2233 * s2233 * e,
                s1122: s1122 - s1133 * s2233 * e,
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
    ///
    /// (7.9) is four equations in (A1, A2, Q1, Q2); its last two rows give Q1 + Q2 and
    /// g1 Q1 + g2 Q2, so Q1 and Q2 are eliminated in closed form and a 2×2 system in (A1, A2)
    /// remains. With b_j = s1122 − x_j s2222, S = b1 + b2 = −4 s1212 and Δb = b1 − b2, the
    /// combinations of (δ_j, ρ_j) that the elimination produces are S, g1 g2, g1 + g2 and
    /// k = Δb/(g2 − g1) = s2222 (√x1 + √x2)(1 + √x1)(1 + √x2)/2, all real on both branches
    /// and free of the 0/0 at x1 = x2. `reference_solve` in the tests keeps the complex 4×4
    /// form as printed and checks that both agree.
    fn solve(&self, sigma_min: f64, sigma_max: f64) -> Result<PlaneStress, InteractionError> {
        let (c, dd) = ellipse_constants();
        let b = self.s1122 + 2.0 * self.s1212;
        let disc = 4.0 * b * b - 4.0 * self.s2222 * self.s1111;
        // (7.8) right-hand side.
        let r1 = (sigma_min + sigma_max) / 8.0;
        let r2 = (sigma_max - sigma_min) / 4.0;
        let sums = if disc > 0.0 {
            self.real_branch_sums(Branch {
                root: disc.sqrt(),
                b,
                r1,
                r2,
                c,
                dd,
            })?
        } else {
            self.complex_branch_sums(Branch {
                root: (-disc).sqrt(),
                b,
                r1,
                r2,
                c,
                dd,
            })?
        };
        let Some(sums) = sums else {
            // Pass-through: max |g_j| ≤ 1e-6.
            return Ok((sigma_min, sigma_max, 0.0));
        };
        // (7.9) reduced: p1 Q1 + p2 Q2 = α u3 + β u4 and δ1 Q1 + δ2 Q2 = −β u3 + δ u4, with
        // u3 = 2c A1 + d A2 − Σ g h and u4 = 2d A1 + c A2 − Σ h (rows 3 and 4).
        let s = -4.0 * self.s1212;
        let alpha = s - 2.0 * sums.g_prod * sums.k;
        let beta = sums.g_sum * sums.k;
        let delta = s + 2.0 * sums.k;
        let (g0, km1) = (self.g0, self.kolosov - 1.0);
        let m11 = km1 * c - g0 * (2.0 * c * alpha + 2.0 * dd * beta);
        let m12 = -dd - g0 * (dd * alpha + c * beta);
        let m21 = km1 * dd - g0 * (-2.0 * c * beta + 2.0 * dd * delta);
        let m22 = -c - g0 * (-dd * beta + c * delta);
        let f1 = g0 * (sums.delta_h - alpha * sums.g_h - beta * sums.h);
        let f2 = g0 * (sums.rho_h + beta * sums.g_h - delta * sums.h);
        let inv_det = 1.0 / (m11 * m22 - m12 * m21);
        let a1 = (f1 * m22 - m12 * f2) * inv_det;
        let a2 = (m11 * f2 - m21 * f1) * inv_det;
        // (7.10)
        let out = (4.0 * a1 - 2.0 * a2, 4.0 * a1 + 2.0 * a2, 0.0);
        if out.0.is_finite() && out.1.is_finite() {
            Ok(out)
        } else {
            Err(InteractionError::Singular)
        }
    }

    /// The real branch (Δ > 0, `root` = √Δ) of (7.6)–(7.8): real roots x_j and g_j, and the
    /// sums the reduced (7.9) needs; `None` for the pass-through.
    fn real_branch_sums(&self, at: Branch) -> Result<Option<BranchSums>, InteractionError> {
        let (root, b, r1, r2, c, dd) = (at.root, at.b, at.r1, at.r2, at.c, at.dd);
        let inv = 0.5 / self.s2222;
        let (x1, x2) = ((2.0 * b + root) * inv, (2.0 * b - root) * inv);
        if !(x1 >= 0.0 && x2 >= 0.0) {
            // A negative root has |g| = 1.
            return Err(InteractionError::RootOutOfRange(1.0));
        }
        // (7.6)
        let (w1, w2) = (x1.sqrt(), x2.sqrt());
        let r = 1.0 / ((w1 + 1.0) * (w2 + 1.0));
        let (g1, g2) = ((w1 - 1.0) * (w2 + 1.0) * r, (w2 - 1.0) * (w1 + 1.0) * r);
        let gmax = g1.abs().max(g2.abs());
        if !gmax.is_finite() || gmax >= 1.0 {
            return Err(InteractionError::RootOutOfRange(gmax));
        }
        if gmax <= 1e-6 {
            return Ok(None);
        }
        // (7.7)
        let b1 = self.s1122 - x1 * self.s2222;
        let b2 = self.s1122 - x2 * self.s2222;
        let (delta1, delta2) = (
            (1.0 + g1) * b2 - (1.0 - g1) * b1,
            (1.0 + g2) * b1 - (1.0 - g2) * b2,
        );
        let (rho1, rho2) = (
            (1.0 + g1) * b2 + (1.0 - g1) * b1,
            (1.0 + g2) * b1 + (1.0 - g2) * b2,
        );
        // (7.8): g1 β1 + g2 β2 = r1, (1 + g1²) β1 + (1 + g2²) β2 = r2.
        let (a11, a12, a21, a22) = (g1, g2, 1.0 + g1 * g1, 1.0 + g2 * g2);
        let inv_det = 1.0 / (a11 * a22 - a12 * a21);
        let beta1 = (r1 * a22 - a12 * r2) * inv_det;
        let beta2 = (a11 * r2 - a21 * r1) * inv_det;
        let h1 = beta1 * (g1 * dd + c);
        let h2 = beta2 * (g2 * dd + c);
        Ok(Some(BranchSums {
            g_sum: g1 + g2,
            g_prod: g1 * g2,
            k: 0.5 * self.s2222 * (w1 + w2) * (1.0 + w1) * (1.0 + w2),
            h: h1 + h2,
            g_h: g1 * h1 + g2 * h2,
            delta_h: delta1 * h1 + delta2 * h2,
            rho_h: rho1 * h1 + rho2 * h2,
        }))
    }

    /// The complex branch (Δ < 0, `root` = √−Δ): x2 = conj x1, so g2, b2, δ2, ρ2, β2 and
    /// h2 are the conjugates of their first members, and every sum is twice a real part.
    fn complex_branch_sums(&self, at: Branch) -> Result<Option<BranchSums>, InteractionError> {
        let (root, b, r1, r2, c, dd) = (at.root, at.b, at.r1, at.r2, at.c, at.dd);
        let one = C64::new(1.0, 0.0);
        let x1 = C64::new(b / self.s2222, root / (2.0 * self.s2222));
        // (7.6); the principal root commutes with conjugation off the negative real axis,
        // where x never lies (Re x > 0 on this branch).
        let w1 = principal_sqrt(x1);
        let g1 = (w1 - one) / (w1 + one);
        let g_abs2 = g1.norm_sqr();
        if !g_abs2.is_finite() || g_abs2 >= 1.0 {
            return Err(InteractionError::RootOutOfRange(g_abs2.sqrt()));
        }
        if g_abs2 <= 1e-12 {
            return Ok(None);
        }
        // (7.7)
        let b1 = C64::new(self.s1122, 0.0) - x1 * self.s2222;
        let b2 = b1.conj();
        let delta1 = (one + g1) * b2 - (one - g1) * b1;
        let rho1 = (one + g1) * b2 + (one - g1) * b1;
        // (7.8) with β2 = conj β1 = u − iv: Re[g β] = g_r u − g_i v, doubled.
        let a = one + g1 * g1;
        let (a11, a12, a21, a22) = (2.0 * g1.re, -2.0 * g1.im, 2.0 * a.re, -2.0 * a.im);
        let inv_det = 1.0 / (a11 * a22 - a12 * a21);
        let u = (r1 * a22 - a12 * r2) * inv_det;
        let v = (a11 * r2 - a21 * r1) * inv_det;
        let h1 = C64::new(u, v) * (g1 * dd + c);
        Ok(Some(BranchSums {
            g_sum: 2.0 * g1.re,
            g_prod: g_abs2,
            k: self.s2222 * w1.re * (one + w1).norm_sqr(),
            h: 2.0 * h1.re,
            g_h: 2.0 * (g1 * h1).re,
            delta_h: 2.0 * (delta1 * h1).re,
            rho_h: 2.0 * (rho1 * h1).re,
        }))
    }
}

/// What either branch of (7.6)–(7.8) starts from: `root` = √|Δ|, b = s1122 + 2 s1212, the
/// right-hand side (r1, r2) of (7.8) and the ellipse constants (c, d) of (7.9).
#[derive(Clone, Copy)]
struct Branch {
    root: f64,
    b: f64,
    r1: f64,
    r2: f64,
    c: f64,
    dd: f64,
}

/// What the reduced (7.9) needs from one branch of (7.6)–(7.8): g1 + g2, g1 g2, k, and
/// Σ h_j, Σ g_j h_j, Σ δ_j h_j, Σ ρ_j h_j.
struct BranchSums {
    g_sum: f64,
    g_prod: f64,
    k: f64,
    h: f64,
    g_h: f64,
    delta_h: f64,
    rho_h: f64,
}

/// Principal square root by the algebraic formula (no atan2/hypot; |z| ~ 1 here).
#[inline]
fn principal_sqrt(z: C64) -> C64 {
    let m = (z.re * z.re + z.im * z.im).sqrt();
    let re = (0.5 * (m + z.re)).max(0.0).sqrt();
    let im = (0.5 * (m - z.re)).max(0.0).sqrt();
    C64::new(re, if z.im < 0.0 { -im } else { im })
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
        // the spec prints 7 digits: half a unit of the last is 4.2e-7 and 8.0e-7 relative
        assert_relative_eq!(c, 1.180125, max_relative = 4.3e-7);
        assert_relative_eq!(d, 0.626653, max_relative = 8.0e-7);
        // c² − d² = 1 is an identity of the ellipse (§17.6): round-off only
        assert_relative_eq!(c * c - d * d, 1.0, max_relative = 4.0 * f64::EPSILON);
    }

    /// §17.8, PTR-verified self-consistent stresses for basalt.
    #[test]
    fn self_consistent_stress_matches_spec_17_8() {
        type Case = (f64, [f64; 2], [f64; 2], [f64; 2]);
        #[rustfmt::skip]
        let cases: [Case; 5] = [
            (0.001, [-999.9247702, 0.1211745594], [-999.9443001, 0.08969838572], [-999.8041705, -1000.523049]),
            (0.05, [-996.5714934, 5.250493952], [-997.4323338, 3.892365242], [-989.1049465, -1022.367972]),
            (0.1, [-993.7026885, 9.277839275], [-995.2355709, 6.881983769], [-976.4408339, -1039.057212]),
            (0.2, [-989.1556099, 15.15103772], [-991.6491791, 11.23333747], [-947.7150117, -1062.473479]),
            (0.3, [-985.7163978, 19.31028441], [-988.8281013, 14.29225429], [-916.2409088, -1078.208500]),
        ];
        for (d, ps, pst, hyd) in cases {
            for (plane_strain, s_max, want) in
                [(true, 0.0, ps), (false, 0.0, pst), (true, -1e9, hyd)]
            {
                let r = ellipse_stress(d, -1e9, s_max, K0, G0, plane_strain).unwrap();
                // 1e-6 MPa, 1e-9 of the 1 GPa load: the spec prints 10 digits (half a unit of
                // the last is up to 5e-7 MPa) of the reference code's values, whose round-off
                // in σ_max is of the order of the load's, not of σ_max's own size.
                for (got, w) in [(r.0 / 1e6, want[0]), (r.1 / 1e6, want[1])] {
                    assert!(
                        (got - w).abs() <= 1e-6,
                        "D {d}, plane strain {plane_strain}, sigma_max {s_max:e}: {got:.12e} MPa, spec {w:.10e}"
                    );
                }
                assert!(r.2.abs() < 1.0);
            }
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

    /// The reduction of (7.9) to a real 2×2 system agrees with the complex 4×4 system as printed, on both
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
