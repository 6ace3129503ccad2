//! Material-point update cost (criterion): elastic and damaging paths, by number of bins,
//! with and without interaction, damage off, heating off; the batch entry point.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use tonge_ramesh::batch::{update_batch, Strides};
use tonge_ramesh::{Material, Params};

fn material(sets: &[(&str, f64)]) -> Material {
    let mut p = Params::preset("basalt").unwrap();
    for &(k, v) in sets {
        p.set(k, v).unwrap();
    }
    Material::new(p).unwrap()
}

/// A state on a damaging uniaxial-stress-like path at 1e4 1/s: the point is loaded to just
/// below its peak (D ≈ 0.05) and the timed increment grows damage.
fn damaging_point(m: &Material) -> (Vec<f64>, [f64; 9], [f64; 9], f64) {
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let rate = 1e4;
    let de = 2e-5;
    let dt = de / rate;
    let f = |e: f64| {
        [
            (-e).exp(),
            0.0,
            0.0,
            0.0,
            (0.26 * e).exp(),
            0.0,
            0.0,
            0.0,
            (0.26 * e).exp(),
        ]
    };
    let mut e = 0.0;
    let mut sig = [0.0; 6];
    let d_slot = m.layout().damage;
    loop {
        let (f0, f1) = (f(e), f(e + de));
        let mut trial = state.clone();
        m.update(dt, &f0, &f1, &mut sig, &mut trial).unwrap();
        let d = d_slot.map_or(0.0, |i| trial[i]);
        if d > 0.03 || e > 0.015 {
            return (state, f0, f1, dt);
        }
        state = trial;
        e += de;
    }
}

fn bench_update(c: &mut Criterion) {
    let mut g = c.benchmark_group("update_damaging");
    for nb in [1usize, 2, 5, 10, 20, 40, 80, 160] {
        for (label, model) in [("interaction", 2.0), ("no_interaction", 1.0)] {
            let m = material(&[("num_bins", nb as f64), ("damage_model", model)]);
            let (state, f0, f1, dt) = damaging_point(&m);
            let mut work = state.clone();
            let mut sig = [0.0; 6];
            g.bench_with_input(BenchmarkId::new(label, nb), &nb, |b, _| {
                b.iter(|| {
                    work.copy_from_slice(&state);
                    black_box(m.update(dt, &f0, &f1, &mut sig, &mut work).unwrap());
                })
            });
        }
    }
    g.finish();

    let mut g = c.benchmark_group("update_elastic");
    for (label, sets) in [
        ("full_model_20_bins", vec![]),
        ("damage_off", vec![("damage_model", 0.0)]),
        (
            "damage_off_heating_off",
            vec![("damage_model", 0.0), ("heating", 0.0)],
        ),
        ("heating_off", vec![("heating", 0.0)]),
    ] {
        let m = material(&sets);
        let mut state = vec![0.0; m.state_len()];
        m.init_state(&mut state).unwrap();
        let f0 = tonge_ramesh::tensor::IDENTITY;
        let mut f1 = f0;
        f1[0] = 0.9995;
        f1[1] = 1e-4;
        let s0 = state.clone();
        let mut sig = [0.0; 6];
        g.bench_function(label, |b| {
            b.iter(|| {
                state.copy_from_slice(&s0);
                black_box(m.update(1e-8, &f0, &f1, &mut sig, &mut state).unwrap());
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("batch_100k");
    g.sample_size(10);
    let n = 100_000;
    for (label, sets) in [
        ("damage_off", vec![("damage_model", 0.0)]),
        ("full_model", vec![]),
    ] {
        let m = material(&sets);
        let ns = m.state_len();
        let mut one = vec![0.0; ns];
        m.init_state(&mut one).unwrap();
        let mut f1 = tonge_ramesh::tensor::IDENTITY;
        f1[0] = 0.9995;
        let id = tonge_ramesh::tensor::IDENTITY;
        // Point-major.
        let f0s: Vec<f64> = (0..n).flat_map(|_| id).collect();
        let f1s: Vec<f64> = (0..n).flat_map(|_| f1).collect();
        let st0: Vec<f64> = (0..n).flat_map(|_| one.clone()).collect();
        let mut st = st0.clone();
        let mut sig = vec![0.0; 6 * n];
        g.bench_function(format!("{label}_point_major"), |b| {
            b.iter(|| {
                st.copy_from_slice(&st0);
                update_batch(
                    &m,
                    1e-8,
                    n,
                    &f0s,
                    Strides::point_major(9),
                    &f1s,
                    Strides::point_major(9),
                    &mut sig,
                    Strides::point_major(6),
                    &mut st,
                    Strides::point_major(ns),
                    None,
                )
                .unwrap()
            })
        });
        // Component-major.
        let cm = |v: &[f64], k: usize| -> Vec<f64> {
            (0..k)
                .flat_map(|c| (0..n).map(move |p| v[p * k + c]))
                .collect()
        };
        let (f0c, f1c, st0c) = (cm(&f0s, 9), cm(&f1s, 9), cm(&st0, ns));
        let mut stc = st0c.clone();
        g.bench_function(format!("{label}_component_major"), |b| {
            b.iter(|| {
                stc.copy_from_slice(&st0c);
                update_batch(
                    &m,
                    1e-8,
                    n,
                    &f0c,
                    Strides::component_major(n),
                    &f1c,
                    Strides::component_major(n),
                    &mut sig,
                    Strides::component_major(n),
                    &mut stc,
                    Strides::component_major(n),
                    None,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

/// C ABI call overhead: the same elastic (damage off) update through `tr_material_update`
/// and through `Material::update`.
fn bench_abi(c: &mut Criterion) {
    use tonge_ramesh::capi::{tr_material_free, tr_material_new, tr_material_update, TrStepInfo};
    let mut p = Params::preset("basalt").unwrap();
    p.set("damage_model", 0.0).unwrap();
    let props = p.to_props();
    let m = Material::new(p).unwrap();
    let mut handle = std::ptr::null_mut();
    // SAFETY: valid props array and out pointer; no message buffer.
    let rc = unsafe {
        tr_material_new(
            props.as_ptr(),
            props.len(),
            &mut handle,
            std::ptr::null_mut(),
            0,
        )
    };
    assert_eq!(rc, 0);
    let f0 = tonge_ramesh::tensor::IDENTITY;
    let mut f1 = f0;
    f1[0] = 0.9995;
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let mut sig = [0.0; 6];
    let mut g = c.benchmark_group("abi_overhead");
    g.bench_function("rust_update", |b| {
        b.iter(|| black_box(m.update(1e-8, &f0, &f1, &mut sig, &mut state).unwrap()))
    });
    g.bench_function("c_update_no_info", |b| {
        b.iter(|| {
            // SAFETY: live handle, arrays of the documented sizes, NULL info.
            black_box(unsafe {
                tr_material_update(
                    handle,
                    1e-8,
                    f0.as_ptr(),
                    f1.as_ptr(),
                    sig.as_mut_ptr(),
                    state.as_mut_ptr(),
                    state.len(),
                    std::ptr::null_mut(),
                )
            })
        })
    });
    let mut info = std::mem::MaybeUninit::<TrStepInfo>::uninit();
    g.bench_function("c_update_with_info", |b| {
        b.iter(|| {
            // SAFETY: as above, with a writable info struct.
            black_box(unsafe {
                tr_material_update(
                    handle,
                    1e-8,
                    f0.as_ptr(),
                    f1.as_ptr(),
                    sig.as_mut_ptr(),
                    state.as_mut_ptr(),
                    state.len(),
                    info.as_mut_ptr(),
                )
            })
        })
    });
    g.finish();
    // SAFETY: handle from tr_material_new, freed once.
    unsafe { tr_material_free(handle) };
}

criterion_group!(benches, bench_update, bench_abi);
criterion_main!(benches);
