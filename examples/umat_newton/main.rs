//! Newton iterations of a finite-element code on `umat_`'s DDSDDE: basalt in
//! uniaxial stress through its peak, the lateral stresses driven to zero by Newton with the
//! elastic tangent of the current state (`tangent = 0`) and with the algorithmic tangent of
//! the increment (`tangent = 1`); then the cost of `tangent = 1` per call.
//!
//! ```sh
//! cargo run --release --example umat_newton            # counts and timings
//! cargo run --release --example umat_newton -- --all   # every increment
//! ```

mod driver;

use std::time::Instant;

use driver::{call_umat, run, NewtonOptions};
use tonge_ramesh::{Material, Params};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let all = std::env::args().any(|a| a == "--all");
    let params = Params::preset("basalt").unwrap();
    let props = params.to_props();
    let m = Material::new(params.clone()).unwrap();
    let nstatv = m.state_len() + 1;
    for tangent in [0.0, 1.0] {
        let o = NewtonOptions {
            tangent,
            ..NewtonOptions::default()
        };
        let r = run(&props, nstatv, &o);
        let its: Vec<usize> = r.increments.iter().map(|i| i.iterations).collect();
        let capped = r.increments.iter().filter(|i| !i.converged).count();
        let p = &r.increments[r.peak];
        println!(
            "tangent = {tangent}: {} increments of {:e}, peak {:.4e} Pa at strain {:.4e} \
             (increment {}); iterations per increment: max {}, mean {:.2}; {} not converged \
             within {} (tolerance {:e} of |sigma11|)",
            its.len(),
            o.strain_increment,
            p.stress,
            p.strain,
            r.peak,
            its.iter().max().unwrap(),
            its.iter().sum::<usize>() as f64 / its.len() as f64,
            capped,
            o.max_iterations,
            o.tolerance
        );
        let lo = r.peak.saturating_sub(5);
        let hi = (r.peak + 6).min(its.len());
        for (k, inc) in r.increments.iter().enumerate() {
            if all || (lo..hi).contains(&k) || k + 1 == its.len() {
                println!(
                    "  increment {k:4}: strain {:.5e} stress {:.6e} Pa iterations {:3} {} residual {:.1e} umat_status {}",
                    inc.strain,
                    inc.stress,
                    inc.iterations,
                    if inc.converged { "converged" } else { "NOT converged" },
                    inc.residual,
                    inc.status
                );
            }
        }
        println!("  iterations per increment: {its:?}");
    }

    // Cost per call: the same damaging increment (basalt at 0.5 % axial strain in uniaxial
    // stress, from the converged run) with each tangent, median of many calls.
    let o = NewtonOptions::default();
    let mut props1 = props;
    // Walk the strain-only path to 0.5 % with the algorithmic tangent (converged lateral
    // strains), then time one more increment from there.
    let at = run(
        &props,
        nstatv,
        &NewtonOptions {
            max_strain: 5e-3,
            stop_fraction: 0.0,
            ..o.clone()
        },
    );
    let (stran, stress, statev) = (at.stran, at.stress, at.statev);
    let mut de = [0.0; 6];
    de[0] = -o.strain_increment;
    de[1] = 0.25 * o.strain_increment;
    de[2] = 0.25 * o.strain_increment;
    let dt = o.strain_increment / o.rate;
    let mut time = |tangent: f64| {
        props1[tonge_ramesh::params::idx::TANGENT] = tangent;
        let mut d = [0.0; 36];
        let mut samples = Vec::new();
        for _ in 0..15 {
            let t = Instant::now();
            let n = 200;
            for _ in 0..n {
                let (mut s, mut x) = (stress, statev.clone());
                call_umat(&props1, dt, &stran, &de, &mut s, &mut x, &mut d);
                std::hint::black_box(&s);
            }
            samples.push(t.elapsed().as_secs_f64() / n as f64);
        }
        median(samples)
    };
    let t0 = time(0.0);
    let t1 = time(1.0);
    // A plain update of the same increment, for scale.
    let f = |e: &[f64; 6]| {
        [
            1.0 + e[0],
            0.5 * e[3],
            0.5 * e[4],
            0.5 * e[3],
            1.0 + e[1],
            0.5 * e[5],
            0.5 * e[4],
            0.5 * e[5],
            1.0 + e[2],
        ]
    };
    let e1: [f64; 6] = std::array::from_fn(|k| stran[k] + de[k]);
    let (f0, f1) = (f(&stran), f(&e1));
    let mut samples = Vec::new();
    for _ in 0..15 {
        let t = Instant::now();
        let n = 200;
        for _ in 0..n {
            let mut s = [0.0; 6];
            let mut x = statev[..nstatv - 1].to_vec();
            m.update(dt, &f0, &f1, &mut s, &mut x).unwrap();
            std::hint::black_box(&s);
        }
        samples.push(t.elapsed().as_secs_f64() / n as f64);
    }
    let tu = median(samples);
    println!(
        "cost per umat_ call on a damaging increment (median of 15 x 200 calls): update alone \
         {:.2} us; tangent = 0 {:.2} us ({:.2}x the update); tangent = 1 {:.2} us ({:.2}x the \
         update, {:.2}x tangent = 0)",
        tu * 1e6,
        t0 * 1e6,
        t0 / tu,
        t1 * 1e6,
        t1 / tu,
        t1 / t0
    );
}
