//! Small tensor helpers on row-major 3×3 arrays and Voigt 6-vectors (11, 22, 33, 12, 13, 23).
#![forbid(unsafe_code)]

/// Row-major 3×3 matrix: `m[3*i + j]` = M_ij.
pub type Mat3 = [f64; 9];

/// Symmetric tensor in Voigt order 11, 22, 33, 12, 13, 23.
pub type Voigt = [f64; 6];

/// Identity.
pub const IDENTITY: Mat3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// The diagonal tensor diag(a, b, c).
pub const fn diag(a: f64, b: f64, c: f64) -> Mat3 {
    [a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c]
}

/// Determinant.
#[inline]
pub fn det(m: &Mat3) -> f64 {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6])
}

/// Product A B.
#[inline]
pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    c
}

/// Transpose.
#[inline]
pub fn transpose(a: &Mat3) -> Mat3 {
    [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]]
}

/// F Fᵀ in Voigt form.
#[inline]
pub fn left_cauchy_green(f: &Mat3) -> Voigt {
    let row = |i: usize, j: usize| {
        f[3 * i] * f[3 * j] + f[3 * i + 1] * f[3 * j + 1] + f[3 * i + 2] * f[3 * j + 2]
    };
    [
        row(0, 0),
        row(1, 1),
        row(2, 2),
        row(0, 1),
        row(0, 2),
        row(1, 2),
    ]
}

/// (1 − ξ) A + ξ B.
#[inline]
pub fn lerp(a: &Mat3, b: &Mat3, xi: f64) -> Mat3 {
    let mut c = [0.0; 9];
    for k in 0..9 {
        c[k] = (1.0 - xi) * a[k] + xi * b[k];
    }
    c
}

/// Smallest and largest eigenvalue of a symmetric tensor, exact for repeated roots
/// (trigonometric solution of the characteristic cubic; MODEL_SPEC §7.2, hazard H-9).
#[inline]
pub fn extreme_eigenvalues(s: &Voigt) -> (f64, f64) {
    let off = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
    let q = (s[0] + s[1] + s[2]) / 3.0;
    let (a, b, c) = (s[0] - q, s[1] - q, s[2] - q);
    let p2 = a * a + b * b + c * c + 2.0 * off;
    if p2 <= 1e-30 * q * q || p2 == 0.0 {
        return (q, q);
    }
    if off == 0.0 {
        let lo = s[0].min(s[1]).min(s[2]);
        let hi = s[0].max(s[1]).max(s[2]);
        return (lo, hi);
    }
    let p = (p2 / 6.0).sqrt();
    // det(B)/2 with B = (S − qI)/p
    let det_b = a * (b * c - s[5] * s[5]) - s[3] * (s[3] * c - s[5] * s[4])
        + s[4] * (s[3] * s[5] - b * s[4]);
    let r = (det_b / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let hi = q + 2.0 * p * phi.cos();
    let lo = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    (lo, hi)
}

/// Rotation about a unit axis by an angle (Rodrigues), row-major.
pub fn rotation(axis: [f64; 3], angle: f64) -> Mat3 {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let (x, y, z) = (axis[0] / n, axis[1] / n, axis[2] / n);
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    ]
}

/// Voigt 6-vector to a full symmetric row-major matrix.
pub fn voigt_to_mat(v: &Voigt) -> Mat3 {
    [v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2]]
}

/// Symmetric part of a row-major matrix in Voigt order.
pub fn mat_to_voigt(m: &Mat3) -> Voigt {
    [
        m[0],
        m[4],
        m[8],
        0.5 * (m[1] + m[3]),
        0.5 * (m[2] + m[6]),
        0.5 * (m[5] + m[7]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_exact_for_repeated_roots() {
        let (lo, hi) = extreme_eigenvalues(&[-1e9, -5e7, -5e7, 0.0, 0.0, 0.0]);
        assert_eq!((lo, hi), (-1e9, -5e7));
        // Rotated copy of the same tensor: same extremes to round-off.
        let r = rotation([1.0, 2.0, -0.5], 0.7);
        let s = voigt_to_mat(&[-1e9, -5e7, -5e7, 0.0, 0.0, 0.0]);
        let rs = mat_to_voigt(&mul(&mul(&r, &s), &transpose(&r)));
        let (lo2, hi2) = extreme_eigenvalues(&rs);
        assert!((lo2 + 1e9).abs() < 1e-6 * 1e9);
        assert!((hi2 + 5e7).abs() < 1e-6 * 1e9);
        // Triple root.
        assert_eq!(
            extreme_eigenvalues(&[3.0, 3.0, 3.0, 0.0, 0.0, 0.0]),
            (3.0, 3.0)
        );
    }

    #[test]
    fn eigen_general() {
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 1, 3, 5.
        let (lo, hi) = extreme_eigenvalues(&[2.0, 2.0, 5.0, 1.0, 0.0, 0.0]);
        assert!((lo - 1.0).abs() < 1e-12 && (hi - 5.0).abs() < 1e-12);
    }
}
