//! A fixed workload for profilers (callgrind, perf): `cargo run --release --example
//! profile_update -- MODE [REPEATS]` with MODE one of
//! - `damaging`: basalt (20 bins, interaction) along a uniaxial-strain-rate path at 1e4 1/s
//!   (axial compression, lateral expansion of 0.26 × the axial strain, so that the point
//!   damages and fails), from rest to failure, `REPEATS` times;
//! - `elastic`: the full model on an elastic increment, `REPEATS` × 100,000 updates;
//! - `damage_off`: the same increment with damage switched off;
//! - `batch_off` / `single_off`: 100,000 damage-off points, point-major, `REPEATS` times,
//!   through `update_batch` or through a loop of single calls; `batch_off_cm`: the same
//!   batch with component-major arrays; `batch_full`, `batch_full_cm`, `single_full`: the
//!   same three with the full model (an elastic increment, F0 = F1).
//!
//! It prints the number of updates, the mean time per update and the mean number of growth
//! evaluations, so that a profile can be read per update.

use std::time::Instant;
use tonge_ramesh::tensor::diag;
use tonge_ramesh::{Material, Params};

fn material(sets: &[(&str, f64)]) -> Material {
    let mut p = Params::preset("basalt").unwrap();
    for &(k, v) in sets {
        p.set(k, v).unwrap();
    }
    Material::new(p).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(String::as_str).unwrap_or("damaging");
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let (m, sets) = match mode {
        "damaging" | "elastic" | "batch_full" | "batch_full_cm" | "single_full" => {
            (material(&[]), "full model")
        }
        "damage_off" | "batch_off" | "batch_off_cm" | "single_off" => {
            (material(&[("damage_model", 0.0)]), "damage off")
        }
        other => {
            eprintln!(
                "unknown mode `{other}` (damaging, elastic, damage_off, batch_off, \
                 batch_off_cm, single_off, batch_full, batch_full_cm, single_full)"
            );
            std::process::exit(2);
        }
    };
    let mut sig = [0.0; 6];
    let mut updates = 0u64;
    let mut evaluations = 0u64;
    let start = Instant::now();
    if mode == "damaging" {
        let rate = 1e4;
        let de = 2e-5;
        let dt = de / rate;
        let f = |e: f64| diag((-e).exp(), (0.26 * e).exp(), (0.26 * e).exp());
        let i_fail = m.layout().failed.unwrap();
        let i_d = m.layout().damage.unwrap();
        let mut damaging = 0u64;
        let mut damaging_evals = 0u64;
        let mut damaging_substeps = 0u64;
        let mut state = vec![0.0; m.state_len()];
        for _ in 0..repeats {
            m.init_state(&mut state).unwrap();
            let mut e = 0.0;
            while state[i_fail] == 0.0 && e < 0.05 {
                let d0 = state[i_d];
                let info = m
                    .update(dt, &f(e), &f(e + de), &mut sig, &mut state)
                    .unwrap();
                updates += 1;
                if state[i_d] > d0 {
                    damaging += 1;
                    damaging_evals += u64::from(info.evaluations);
                    damaging_substeps += u64::from(info.substeps);
                }
                evaluations += u64::from(info.evaluations);
                e += de;
            }
        }
        println!(
            "{damaging} of {updates} updates grew damage, with {:.2} evaluations and {:.2} \
             accepted sub-steps each",
            damaging_evals as f64 / damaging.max(1) as f64,
            damaging_substeps as f64 / damaging.max(1) as f64
        );
    } else if mode.starts_with("batch_") || mode.starts_with("single_") {
        use tonge_ramesh::batch::{update_batch, BatchArrays, Strided, StridedMut, Strides};
        let n = 100_000;
        let ns = m.state_len();
        let mut f1 = tonge_ramesh::tensor::IDENTITY;
        f1[0] = 0.9995;
        let fs: Vec<f64> = (0..n).flat_map(|_| f1).collect();
        let mut st = vec![0.0; n * ns];
        for p in 0..n {
            m.init_state(&mut st[p * ns..(p + 1) * ns]).unwrap();
        }
        let mut sigs = vec![0.0; 6 * n];
        let component_major = mode.ends_with("_cm");
        let transpose = |v: &[f64], k: usize| -> Vec<f64> {
            (0..k)
                .flat_map(|c| (0..n).map(move |p| v[p * k + c]))
                .collect()
        };
        let fs = if component_major {
            transpose(&fs, 9)
        } else {
            fs
        };
        let mut st = if component_major {
            transpose(&st, ns)
        } else {
            st
        };
        for _ in 0..repeats {
            if mode.starts_with("batch_") {
                let layout = |k: usize| {
                    if component_major {
                        Strides::component_major(n)
                    } else {
                        Strides::point_major(k)
                    }
                };
                let (f, s, g) = (layout(9), layout(ns), layout(6));
                let arrays = BatchArrays {
                    f0: Strided::new(&fs, f),
                    f1: Strided::new(&fs, f),
                    stress: StridedMut::new(&mut sigs, g),
                    state: StridedMut::new(&mut st, s),
                };
                let r = update_batch(&m, 1e-8, n, arrays, None);
                assert_eq!(r.unwrap().updated, n);
            } else {
                for p in 0..n {
                    let f: &[f64; 9] = fs[9 * p..9 * p + 9].try_into().unwrap();
                    let s: &mut [f64; 6] = (&mut sigs[6 * p..6 * p + 6]).try_into().unwrap();
                    m.update(1e-8, f, f, s, &mut st[ns * p..ns * (p + 1)])
                        .unwrap();
                }
            }
            updates += n as u64;
        }
        std::hint::black_box(&sigs);
    } else {
        let f0 = tonge_ramesh::tensor::IDENTITY;
        let mut f1 = f0;
        f1[0] = 0.9995;
        f1[1] = 1e-4;
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        for _ in 0..repeats * 100_000 {
            // F0 = F1 keeps the temperature fixed, so the state repeats exactly.
            let info = m.update(1e-8, &f1, &f1, &mut sig, &mut state).unwrap();
            updates += 1;
            evaluations += u64::from(info.evaluations);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{mode} ({sets}): {updates} updates, {:.3} us/update, {:.2} evaluations/update",
        wall / updates as f64 * 1e6,
        evaluations as f64 / updates as f64
    );
    std::hint::black_box(sig);
}
