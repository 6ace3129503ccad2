//! Identities of the GIMP shape functions: partition of unity, linear reproduction and
//! gradients summing to zero (with Σ x_i ∇S_i = I), for uGIMP and cpGIMP half-widths, in 1-D
//! and through the 27-node stencil. Tolerance: 1e-13 (round-off).
#![allow(clippy::needless_range_loop)]

use brittle_core::solver::shape::{gimp_1d, Axis, Stencil};

/// Deterministic pseudo-random numbers in [0, 1) (xorshift).
fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn one_dimensional_identities() {
    let mut seed = 0x9e3779b97f4a7c15u64;
    for &l in &[0.25, 0.5, 1.0 / 6.0, 0.125, 0.01, 0.4999] {
        for _ in 0..2000 {
            let xi = 3.0 + 10.0 * rng(&mut seed); // cell units from node 0
            let ax = Axis::new(xi, l, 1.0, 100).expect("inside");
            let n0 = ax.base as f64 - 1.0; // grid coordinate of the first node
            let sum: f64 = ax.w.iter().sum();
            let lin: f64 = (0..3).map(|k| ax.w[k] * (n0 + k as f64)).sum();
            let gsum: f64 = ax.dw.iter().sum();
            let glin: f64 = (0..3).map(|k| ax.dw[k] * (n0 + k as f64)).sum();
            assert!(
                (sum - 1.0).abs() < 1e-13,
                "partition of unity: l = {l}, xi = {xi}, sum = {sum}"
            );
            assert!(
                (lin - xi).abs() < 1e-12,
                "linear reproduction: l = {l}, xi = {xi}, got {lin}"
            );
            assert!(
                gsum.abs() < 1e-13,
                "gradient sum: l = {l}, xi = {xi}, got {gsum}"
            );
            assert!(
                (glin - 1.0).abs() < 1e-12,
                "gradient of x: l = {l}, xi = {xi}, got {glin}"
            );
            assert!(
                ax.w.iter().all(|&w| (0.0..=1.0).contains(&w)),
                "weights in [0, 1]"
            );
        }
    }
}

#[test]
fn weight_is_the_particle_average_of_the_hat_function() {
    // S(r) = (1/2l) ∫_{r-l}^{r+l} max(0, 1 - |x|) dx (Bardenhagen & Kober 2004, eq. 28).
    for &l in &[0.25, 0.5, 0.1] {
        for k in 0..400 {
            let r = -1.6 + 3.2 * k as f64 / 399.0;
            let n = 20000;
            let mut acc = 0.0;
            for j in 0..n {
                let x = r - l + 2.0 * l * (j as f64 + 0.5) / n as f64;
                acc += (1.0 - x.abs()).max(0.0);
            }
            let avg = acc / n as f64;
            let (w, _) = gimp_1d(r, l);
            assert!((w - avg).abs() < 1e-6, "l = {l}, r = {r}: {w} vs {avg}");
            // derivative by central difference
            let e = 1e-6;
            let fd = (gimp_1d(r + e, l).0 - gimp_1d(r - e, l).0) / (2.0 * e);
            let (_, d) = gimp_1d(r, l);
            assert!((d - fd).abs() < 1e-5, "l = {l}, r = {r}: dS {d} vs {fd}");
        }
    }
}

#[test]
fn stencil_identities_in_3d() {
    let mut seed = 12345u64;
    let h = 0.002;
    for _ in 0..500 {
        let xi = [
            2.0 + 5.0 * rng(&mut seed),
            2.0 + 5.0 * rng(&mut seed),
            2.0 + 5.0 * rng(&mut seed),
        ];
        let l = [0.05 + 0.45 * rng(&mut seed), 0.25, 0.5];
        let mut st = Stencil::default();
        for d in 0..3 {
            st.ax[d] = Axis::new(xi[d], l[d], 1.0 / h, 50).expect("inside");
        }
        let mut sum = 0.0;
        let mut lin = [0.0; 3];
        let mut gsum = [0.0; 3];
        let mut glin = [[0.0; 3]; 3];
        for c in 0..3 {
            for b in 0..3 {
                for a in 0..3 {
                    let (w, g) = st.node(a, b, c);
                    let xnode = [
                        (st.ax[0].base + a) as f64 - 1.0,
                        (st.ax[1].base + b) as f64 - 1.0,
                        (st.ax[2].base + c) as f64 - 1.0,
                    ];
                    sum += w;
                    for d in 0..3 {
                        lin[d] += w * xnode[d] * h;
                        gsum[d] += g[d];
                        for e in 0..3 {
                            glin[d][e] += xnode[d] * h * g[e];
                        }
                    }
                }
            }
        }
        assert!((sum - 1.0).abs() < 1e-13);
        for d in 0..3 {
            assert!(
                (lin[d] - xi[d] * h).abs() < 1e-15,
                "linear reproduction axis {d}"
            );
            assert!(gsum[d].abs() < 1e-10, "gradient sum axis {d}: {}", gsum[d]);
            for e in 0..3 {
                let want = if d == e { 1.0 } else { 0.0 };
                assert!((glin[d][e] - want).abs() < 1e-12, "sum x_i grad S_i = I");
            }
        }
    }
}

#[test]
fn stencil_refuses_positions_outside_the_grid() {
    assert!(Axis::new(-0.6, 0.25, 1.0, 12).is_none());
    assert!(Axis::new(-0.4, 0.25, 1.0, 12).is_some());
    assert!(Axis::new(10.4, 0.25, 1.0, 12).is_some());
    assert!(Axis::new(10.6, 0.25, 1.0, 12).is_none());
    assert!(Axis::new(f64::NAN, 0.25, 1.0, 12).is_none());
}
