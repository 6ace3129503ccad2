//! A uniaxial-stress material point driven the way a finite-element code drives its UMAT:
//! the axial strain is prescribed in increments, and the five other strain components are
//! found by Newton's method on the five other stress components, with the DDSDDE that
//! `umat_` returns as the Jacobian. `umat_` is called on the small-strain path (STRAN and
//! DSTRAN, DFGRD0, DFGRD1, PNEWDT, TEMP, DROT and CELENT NULL), every iteration from the
//! start-of-increment STATEV and STRESS, as an implicit code does. Shared by the example
//! `umat_newton` and the test `tests/umat_newton.rs`.

use std::ptr::{null, null_mut};

use tonge_ramesh::params::idx;
use tonge_ramesh::umat::umat_;

/// The settings of one run.
#[derive(Clone, Debug)]
pub struct NewtonOptions {
    /// `tangent` property: 0 elastic tangent of the current state, 1 algorithmic.
    pub tangent: f64,
    /// `voigt_order` property.
    pub voigt_order: f64,
    /// Axial (compressive) strain increment.
    pub strain_increment: f64,
    /// Axial strain rate [1/s] (DTIME = increment / rate).
    pub rate: f64,
    /// Largest axial strain magnitude.
    pub max_strain: f64,
    /// Stop once the axial stress has fallen below this fraction of its peak.
    pub stop_fraction: f64,
    /// Converged when every lateral stress is below `tolerance` times |sigma_11|.
    pub tolerance: f64,
    /// Iterations (umat_ calls) per increment before giving up on it.
    pub max_iterations: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tangent: 1.0,
            voigt_order: 0.0,
            strain_increment: 2e-5,
            rate: 1.0,
            max_strain: 0.02,
            stop_fraction: 0.8,
            tolerance: 1e-6,
            max_iterations: 50,
        }
    }
}

/// One increment of the run.
#[derive(Clone, Debug)]
pub struct Increment {
    /// Axial strain magnitude at the end.
    pub strain: f64,
    /// -sigma_11 at the end [Pa].
    pub stress: f64,
    /// umat_ calls of this increment.
    pub iterations: usize,
    /// Whether the lateral stresses met the tolerance.
    pub converged: bool,
    /// The umat_status slot after the last call (0 or 1, < 0 on an error).
    pub status: f64,
    /// Largest |lateral stress| / |sigma_11| of the last call.
    pub residual: f64,
}

/// The whole run, and the index of the increment with the peak stress.
pub struct Run {
    /// Every increment, in order.
    pub increments: Vec<Increment>,
    /// Index of the increment with the largest -sigma_11.
    pub peak: usize,
    /// STRAN, STRESS and STATEV at the end.
    pub stran: [f64; 6],
    pub stress: [f64; 6],
    pub statev: Vec<f64>,
}

/// Solves the n x n system `a x = b` (row-major) by Gaussian elimination with partial
/// pivoting; `None` when singular.
fn solve(mut a: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))?;
        if a[p * n + c] == 0.0 {
            return None;
        }
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
        }
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r * n + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * n + r];
    }
    Some(x)
}

/// One umat_ call on the small-strain path: stress, STATEV and DDSDDE (column-major) are
/// updated in place.
pub fn call_umat(
    props: &[f64],
    dt: f64,
    stran: &[f64; 6],
    dstran: &[f64; 6],
    stress: &mut [f64; 6],
    statev: &mut [f64],
    ddsdde: &mut [f64; 36],
) {
    let (ntens, ndi, nshr) = (6, 3, 3);
    let nstatv = statev.len() as i32;
    let nprops = props.len() as i32;
    let cmname = b'M' as std::ffi::c_char;
    // SAFETY: every array is valid for the extent umat_ reads or writes (NTENS = 6, NSTATV,
    // NPROPS), the optional ones are NULL; no hidden CHARACTER length is passed, as by the
    // strain-only FE codes that call it (umat_ never reads it).
    unsafe {
        umat_(
            stress.as_mut_ptr(),
            statev.as_mut_ptr(),
            ddsdde.as_mut_ptr(),
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
            null_mut(),
            stran.as_ptr(),
            dstran.as_ptr(),
            null(),
            &dt,
            null_mut(),
            null(),
            null(),
            null(),
            &cmname,
            &ndi,
            &nshr,
            &ntens,
            &nstatv,
            props.as_ptr(),
            &nprops,
            null(),
            null(),
            null_mut(),
            null(),
            null(),
            null(),
            null(),
            null(),
            null(),
            null(),
            null(),
            null(),
            1,
        );
    }
}

/// The lateral components (22, 33 and the three shears) in the caller's order.
const LATERAL: [usize; 5] = [1, 2, 3, 4, 5];

/// Runs basalt-like `props` (the tangent and Voigt order of `o` set on them) in uniaxial
/// stress; `nstatv` = tr_umat_nstatv.
pub fn run(props: &[f64], nstatv: usize, o: &NewtonOptions) -> Run {
    let mut props = props.to_vec();
    props[idx::TANGENT] = o.tangent;
    props[idx::VOIGT_ORDER] = o.voigt_order;
    let dt = o.strain_increment / o.rate;
    let mut statev = vec![0.0; nstatv];
    let mut stress = [0.0; 6];
    let mut stran = [0.0; 6];
    let mut d = [0.0; 36];
    // The tangent at rest, for the first predictor.
    {
        let (mut s, mut x) = (stress, statev.clone());
        call_umat(&props, 0.0, &stran, &[0.0; 6], &mut s, &mut x, &mut d);
    }
    let mut out = Vec::new();
    let (mut peak, mut ipeak) = (0.0f64, 0);
    let steps = (o.max_strain / o.strain_increment).ceil() as usize;
    for _ in 0..steps {
        let mut de = [0.0; 6];
        de[0] = -o.strain_increment;
        // Predictor: the last tangent with the lateral stress increments zero.
        let lateral_step = |d: &[f64; 36], r: &[f64; 5]| -> Option<Vec<f64>> {
            let a: Vec<f64> = (0..25)
                .map(|k| d[LATERAL[k / 5] + 6 * LATERAL[k % 5]])
                .collect();
            solve(a, r.iter().map(|v| -v).collect())
        };
        let r0: [f64; 5] = std::array::from_fn(|k| d[LATERAL[k]] * de[0]);
        if let Some(x) = lateral_step(&d, &r0) {
            for (k, v) in x.into_iter().enumerate() {
                de[LATERAL[k]] = v;
            }
        }
        let mut it = 0;
        let (mut s, mut x);
        let mut converged = false;
        let mut residual;
        loop {
            s = stress;
            x = statev.clone();
            call_umat(&props, dt, &stran, &de, &mut s, &mut x, &mut d);
            it += 1;
            let r: [f64; 5] = std::array::from_fn(|k| s[LATERAL[k]]);
            let scale = s[0].abs().max(1e3);
            residual = r.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
            if x[nstatv - 1] < 0.0 {
                break;
            }
            if residual <= o.tolerance {
                converged = true;
                break;
            }
            if it >= o.max_iterations {
                break;
            }
            match lateral_step(&d, &r) {
                Some(dx) => {
                    for (k, v) in dx.into_iter().enumerate() {
                        de[LATERAL[k]] += v;
                    }
                }
                None => break,
            }
        }
        let status = x[nstatv - 1];
        if status < 0.0 {
            out.push(Increment {
                strain: -(stran[0] + de[0]),
                stress: f64::NAN,
                iterations: it,
                converged: false,
                status,
                residual,
            });
            break;
        }
        stress = s;
        statev = x;
        for k in 0..6 {
            stran[k] += de[k];
        }
        out.push(Increment {
            strain: -stran[0],
            stress: -stress[0],
            iterations: it,
            converged,
            status,
            residual,
        });
        if -stress[0] > peak {
            peak = -stress[0];
            ipeak = out.len() - 1;
        }
        if -stress[0] < o.stop_fraction * peak {
            break;
        }
    }
    Run {
        increments: out,
        peak: ipeak,
        stran,
        stress,
        statev,
    }
}
