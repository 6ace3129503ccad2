//! Material-point update cost (criterion): elastic and damaging paths, by number of bins,
//! with and without interaction, damage off, heating off; the batch entry point.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use tonge_ramesh::batch::{update_batch, BatchArrays, Strided, StridedMut, Strides};
use tonge_ramesh::tensor::diag;
use tonge_ramesh::{Material, Params};

fn material(sets: &[(&str, f64)]) -> Material {
    let mut p = Params::preset("basalt").unwrap();
    for &(k, v) in sets {
        p.set(k, v).unwrap();
    }
    Material::new(p).unwrap()
}

/// The uniaxial-stress-like compression F = diag(e^-e, e^{0.26 e}, e^{0.26 e}) of the damaging
/// paths.
fn compression(e: f64) -> [f64; 9] {
    diag((-e).exp(), (0.26 * e).exp(), (0.26 * e).exp())
}

/// A state on a damaging uniaxial-stress-like path at 1e4 1/s: the point is loaded to just
/// below its peak (D ≈ 0.05) and the timed increment grows damage.
fn damaging_point(m: &Material) -> (Vec<f64>, [f64; 9], [f64; 9], f64) {
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let rate = 1e4;
    let de = 2e-5;
    let dt = de / rate;
    let f = compression;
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

/// The initial state; with flaw sampling, a realisation of 1 m³ (every bin holds at least
/// 3.5e4 flaws, so the path is the deterministic one to within a percent and the timing
/// compares the same work).
fn init(m: &Material, state: &mut [f64]) {
    if m.effects().flaw_sampling {
        m.init_state_sampled(state, 1.0, 1).unwrap();
    } else {
        m.init_state(state).unwrap();
    }
}

/// A damaging-path variant: label, damage_model, further property settings.
type Variant = (&'static str, f64, &'static [(&'static str, f64)]);

/// One recorded increment: start state, F0, F1, dt.
type Increment = (Vec<f64>, [f64; 9], [f64; 9], f64);

/// Every increment of the same uniaxial path at 1e4 1/s from the first increment that grows
/// damage to failure: (start state, F0, F1, dt) for each, so that one timed pass replays the
/// whole damaging path and the time per update is its mean over the path.
fn damaging_path(m: &Material) -> Vec<Increment> {
    damaging_path_beyond(m, 0)
}

/// [`damaging_path`] and `extra` further increments of the failed point (granular flow's
/// territory when it is on).
fn damaging_path_beyond(m: &Material, extra: usize) -> Vec<Increment> {
    let rate = 1e4;
    let de = 2e-5;
    let dt = de / rate;
    let f = compression;
    let mut state = vec![0.0; m.state_len()];
    init(m, &mut state);
    let (i_d, i_fail) = (m.layout().damage.unwrap(), m.layout().failed.unwrap());
    let mut sig = [0.0; 6];
    let mut out = Vec::new();
    let mut e = 0.0;
    let mut after = 0;
    while (state[i_fail] == 0.0 || after < extra) && e < 0.05 {
        if state[i_fail] != 0.0 {
            after += 1;
        }
        let (f0, f1) = (f(e), f(e + de));
        let start = state.clone();
        m.update(dt, &f0, &f1, &mut sig, &mut state).unwrap();
        if state[i_d] > 0.0 {
            out.push((start, f0, f1, dt));
        }
        e += de;
    }
    out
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

    // The whole damaging path (onset to failure), per update.
    let mut g = c.benchmark_group("update_damaging_path");
    g.sample_size(20);
    let variants: [Variant; 4] = [
        ("interaction", 2.0, &[]),
        // Per-point flaw realisations (EXTENSIONS_SPEC §E2.3), V = 1 m³.
        ("interaction_sampled", 2.0, &[("flaw_sampling", 1.0)]),
        ("no_interaction", 1.0, &[]),
        // MODEL_SPEC §22.5–22.7 as printed.
        (
            "spec22_interaction",
            2.0,
            &[("integrator", 0.0), ("damage_tolerance", 1e-4)],
        ),
    ];
    for nb in [5usize, 10, 20, 40] {
        for &(label, model, extra) in &variants {
            if (label == "spec22_interaction" || label == "interaction_sampled") && nb != 20 {
                continue;
            }
            let mut sets = vec![("num_bins", nb as f64), ("damage_model", model)];
            sets.extend_from_slice(extra);
            let m = material(&sets);
            let path = damaging_path(&m);
            let mut work = vec![0.0; m.state_len()];
            let mut sig = [0.0; 6];
            g.throughput(Throughput::Elements(path.len() as u64));
            g.bench_with_input(BenchmarkId::new(label, nb), &nb, |b, _| {
                b.iter(|| {
                    for (state, f0, f1, dt) in &path {
                        work.copy_from_slice(state);
                        black_box(m.update(*dt, f0, f1, &mut sig, &mut work).unwrap());
                    }
                })
            });
        }
    }
    g.finish();

    // Granular flow off and on, 20 bins: the damaging path to failure and 200 increments of
    // the failed point (each update of the same F sequence), and those 200 alone.
    let mut g = c.benchmark_group("update_granular_path");
    g.sample_size(20);
    for (label, on, failed_only) in [
        ("off", 0.0, false),
        ("on", 1.0, false),
        ("off_failed_increments", 0.0, true),
        ("on_failed_increments", 1.0, true),
    ] {
        let m = material(&[("granular_flow", on)]);
        let i_fail = m.layout().failed.unwrap();
        let mut path = damaging_path_beyond(&m, 200);
        if failed_only {
            path.retain(|inc| inc.0[i_fail] != 0.0);
        }
        let mut work = vec![0.0; m.state_len()];
        let mut sig = [0.0; 6];
        g.throughput(Throughput::Elements(path.len() as u64));
        g.bench_function(label, |b| {
            b.iter(|| {
                for (state, f0, f1, dt) in &path {
                    work.copy_from_slice(state);
                    black_box(m.update(*dt, f0, f1, &mut sig, &mut work).unwrap());
                }
            })
        });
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

    // 100,000 points through the batch entry point in both layouts, against a loop of
    // single calls over the same point-major arrays. F0 = F1 (a strained, elastic state),
    // so each pass leaves every state as it found it and nothing has to be reset inside the
    // timed loop.
    let mut g = c.benchmark_group("batch_100k");
    g.sample_size(10);
    let n = 100_000;
    g.throughput(Throughput::Elements(n as u64));
    for (label, sets) in [
        ("damage_off", vec![("damage_model", 0.0)]),
        ("full_model", vec![]),
    ] {
        let m = material(&sets);
        let ns = m.state_len();
        let mut one = vec![0.0; ns];
        m.init_state(&mut one).unwrap();
        // 0.05 % compression with a little shear: elastic, the same for every point.
        let f1 = [0.9995, 1e-4, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let fs: Vec<f64> = (0..n).flat_map(|_| f1).collect();
        let mut st: Vec<f64> = (0..n).flat_map(|_| one.clone()).collect();
        let mut sig = vec![0.0; 6 * n];
        g.bench_function(format!("{label}_single_calls"), |b| {
            b.iter(|| {
                for p in 0..n {
                    let f: &[f64; 9] = fs[9 * p..9 * p + 9].try_into().unwrap();
                    let s: &mut [f64; 6] = (&mut sig[6 * p..6 * p + 6]).try_into().unwrap();
                    black_box(
                        m.update(1e-8, f, f, s, &mut st[ns * p..ns * (p + 1)])
                            .unwrap(),
                    );
                }
            })
        });
        let cm = |v: &[f64], k: usize| -> Vec<f64> {
            (0..k)
                .flat_map(|c| (0..n).map(move |p| v[p * k + c]))
                .collect()
        };
        let (fc, mut stc) = (cm(&fs, 9), cm(&st, ns));
        // What a caller holding component-major arrays does without the batch: gather each
        // point's values, call, scatter the results.
        let mut sigc = vec![0.0; 6 * n];
        g.bench_function(format!("{label}_component_major_single_calls"), |b| {
            let (mut f, mut s, mut x) = ([0.0; 9], [0.0; 6], vec![0.0; ns]);
            b.iter(|| {
                for p in 0..n {
                    for (c, v) in f.iter_mut().enumerate() {
                        *v = fc[c * n + p];
                    }
                    for (c, v) in x.iter_mut().enumerate() {
                        *v = stc[c * n + p];
                    }
                    black_box(m.update(1e-8, &f, &f, &mut s, &mut x).unwrap());
                    for (c, v) in s.iter().enumerate() {
                        sigc[c * n + p] = *v;
                    }
                    for (c, v) in x.iter().enumerate() {
                        stc[c * n + p] = *v;
                    }
                }
            })
        });
        for (layout, f, state, fst, sst, gst) in [
            (
                "point_major",
                &fs,
                &mut st,
                Strides::point_major(9),
                Strides::point_major(ns),
                Strides::point_major(6),
            ),
            (
                "component_major",
                &fc,
                &mut stc,
                Strides::component_major(n),
                Strides::component_major(n),
                Strides::component_major(n),
            ),
        ] {
            g.bench_function(format!("{label}_{layout}"), |b| {
                b.iter(|| {
                    let arrays = BatchArrays {
                        f0: Strided::new(f, fst),
                        f1: Strided::new(f, fst),
                        stress: StridedMut::new(&mut sig, gst),
                        state: StridedMut::new(state, sst),
                    };
                    update_batch(&m, 1e-8, n, arrays, None).unwrap()
                })
            });
        }
    }
    g.finish();
}

/// C ABI call overhead: the same elastic (damage off) update through `tr_material_update`
/// and through `Material::update`.
fn bench_abi(c: &mut Criterion) {
    use tonge_ramesh::capi::{
        tr_material_free, tr_material_new, tr_material_update, tr_material_update_batch,
        TrStepInfo, TrStrided, TrStridedMut,
    };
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
    // F0 = F1 (a strained, elastic state): the temperature, and so the state, repeat
    // exactly however many times criterion calls the update.
    let mut f1 = tonge_ramesh::tensor::IDENTITY;
    f1[0] = 0.9995;
    let f0 = f1;
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let mut sig = [0.0; 6];
    let mut g = c.benchmark_group("abi_overhead");
    g.bench_function("rust_update", |b| {
        b.iter(|| black_box(m.update(1e-8, &f0, &f1, &mut sig, &mut state).unwrap()))
    });
    // SAFETY: live handle, arrays of the documented sizes, `info` NULL or writable.
    let mut c_update = |info: *mut TrStepInfo| unsafe {
        tr_material_update(
            handle,
            1e-8,
            f0.as_ptr(),
            f1.as_ptr(),
            sig.as_mut_ptr(),
            state.as_mut_ptr(),
            state.len(),
            info,
        )
    };
    g.bench_function("c_update_no_info", |b| {
        b.iter(|| black_box(c_update(std::ptr::null_mut())))
    });
    let mut info = std::mem::MaybeUninit::<TrStepInfo>::uninit();
    g.bench_function("c_update_with_info", |b| {
        b.iter(|| black_box(c_update(info.as_mut_ptr())))
    });
    g.finish();

    // What a C caller chooses between: 100,000 points through one tr_material_update_batch
    // call, or through a loop of tr_material_update calls (point-major arrays, F0 = F1).
    let n = 100_000;
    let ns = m.state_len();
    let fs: Vec<f64> = (0..n).flat_map(|_| f1).collect();
    let mut st: Vec<f64> = (0..n).flat_map(|_| state.clone()).collect();
    let mut sigs = vec![0.0; 6 * n];
    let mut g = c.benchmark_group("abi_batch_100k");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("c_single_calls", |b| {
        b.iter(|| {
            for p in 0..n {
                // SAFETY: live handle; 9, 9, 6 and ns doubles at these offsets; NULL info.
                let rc = unsafe {
                    tr_material_update(
                        handle,
                        1e-8,
                        fs.as_ptr().add(9 * p),
                        fs.as_ptr().add(9 * p),
                        sigs.as_mut_ptr().add(6 * p),
                        st.as_mut_ptr().add(ns * p),
                        ns,
                        std::ptr::null_mut(),
                    )
                };
                black_box(rc);
            }
        })
    });
    g.bench_function("c_batch", |b| {
        b.iter(|| {
            let f = TrStrided {
                data: fs.as_ptr(),
                len: fs.len(),
                point_stride: 9,
                component_stride: 1,
            };
            let sig = TrStridedMut {
                data: sigs.as_mut_ptr(),
                len: sigs.len(),
                point_stride: 6,
                component_stride: 1,
            };
            let sta = TrStridedMut {
                data: st.as_mut_ptr(),
                len: st.len(),
                point_stride: ns,
                component_stride: 1,
            };
            // SAFETY: live handle; the strided views describe the vectors above; NULL
            // infos, report and message buffer.
            black_box(unsafe {
                tr_material_update_batch(
                    handle,
                    1e-8,
                    n,
                    f,
                    f,
                    sig,
                    sta,
                    std::ptr::null_mut(),
                    std::ptr::null_mut(),
                    std::ptr::null_mut(),
                    0,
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
