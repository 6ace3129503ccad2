//! The batch entry point against single calls, timed in interleaved rounds (the study's
//! own timing, for `docs/accuracy.md`).
//!
//! On a shared machine the speed moves by tens of percent between criterion groups that
//! run one after the other, so a batch-against-single comparison of a few percent can flip
//! sign between runs. Here each round times every variant once over the same points, in
//! an order that rotates from round to round; the result is the median over rounds of the
//! ratio of each variant to the single calls of the same round, which drifts of the
//! machine's speed cancel out of.

use std::fmt::Write as _;
use std::time::Instant;
use tonge_ramesh::batch::{update_batch, BatchArrays, Strided, StridedMut, Strides};
use tonge_ramesh::{Material, Params};

/// The ways of updating the same points that a round times.
pub const VARIANTS: [&str; 4] = [
    "single calls, point-major arrays",
    "batch, point-major",
    "batch, component-major",
    "single calls on component-major arrays (the caller gathers and scatters)",
];

/// One model's timings.
#[derive(Clone, Debug)]
pub struct BatchTiming {
    /// The model (damage off or the full model).
    pub model: &'static str,
    /// State slots per point.
    pub state_len: usize,
    /// Points per pass.
    pub points: usize,
    /// Timed rounds.
    pub rounds: usize,
    /// Per variant (in the order of [`VARIANTS`]): median time per point \[s\].
    pub median: [f64; 4],
    /// Per variant: median over rounds of its time over the single calls' time.
    pub ratio: [f64; 4],
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        0.5 * (v[k / 2 - 1] + v[k / 2])
    }
}

/// Times the four variants over `n` basalt points on an elastic increment (F0 = F1, so
/// that every pass leaves the state as it found it), `rounds` times each.
pub fn measure(n: usize, rounds: usize) -> Result<Vec<BatchTiming>, String> {
    let mut out = Vec::new();
    for (model, sets) in [
        ("damage off", &[("damage_model", 0.0)][..]),
        ("full model", &[][..]),
    ] {
        let mut p = Params::preset("basalt").ok_or("no basalt preset")?;
        for &(k, v) in sets {
            p.set(k, v).map_err(|e| e.to_string())?;
        }
        let m = Material::new(p).map_err(|e| e.to_string())?;
        let ns = m.state_len();
        let mut one = vec![0.0; ns];
        m.init_state(&mut one).map_err(|e| e.message)?;
        let mut f1 = tonge_ramesh::tensor::IDENTITY;
        f1[0] = 0.9995;
        f1[1] = 1e-4;
        let fs: Vec<f64> = (0..n).flat_map(|_| f1).collect();
        let mut st: Vec<f64> = (0..n).flat_map(|_| one.clone()).collect();
        let mut sig = vec![0.0; 6 * n];
        let by_component = |v: &[f64], k: usize| -> Vec<f64> {
            (0..k)
                .flat_map(|c| (0..n).map(move |p| v[p * k + c]))
                .collect()
        };
        let fc = by_component(&fs, 9);
        let mut stc = by_component(&st, ns);
        let mut sigc = vec![0.0; 6 * n];
        let (pm9, pm6, pmx) = (
            Strides::point_major(9),
            Strides::point_major(6),
            Strides::point_major(ns),
        );
        let cm = Strides::component_major(n);
        let mut times = vec![Vec::with_capacity(rounds); VARIANTS.len()];
        let mut ratios = vec![Vec::with_capacity(rounds); VARIANTS.len()];
        let fail = |what: &str, e: String| format!("batch timing, {model}, {what}: {e}");
        for round in 0..rounds {
            let mut t = [0.0; 4];
            for k in 0..VARIANTS.len() {
                let v = (k + round) % VARIANTS.len();
                let start = Instant::now();
                match v {
                    0 => {
                        for p in 0..n {
                            let f: &[f64; 9] = fs[9 * p..9 * p + 9]
                                .try_into()
                                .map_err(|_| "F row".to_string())?;
                            let s: &mut [f64; 6] = (&mut sig[6 * p..6 * p + 6])
                                .try_into()
                                .map_err(|_| "stress row".to_string())?;
                            let x = &mut st[ns * p..ns * (p + 1)];
                            let info = m
                                .update(1e-8, f, f, s, x)
                                .map_err(|e| fail(VARIANTS[0], e.message))?;
                            std::hint::black_box(info);
                        }
                    }
                    1 | 2 => {
                        let (f, sg, x, sf, ss, sx) = if v == 1 {
                            (&fs, &mut sig, &mut st, pm9, pm6, pmx)
                        } else {
                            (&fc, &mut sigc, &mut stc, cm, cm, cm)
                        };
                        let arrays = BatchArrays {
                            f0: Strided::new(f, sf),
                            f1: Strided::new(f, sf),
                            stress: StridedMut::new(sg, ss),
                            state: StridedMut::new(x, sx),
                        };
                        let r = update_batch(&m, 1e-8, n, arrays, None)
                            .map_err(|e| fail(VARIANTS[v], e.message))?;
                        if let Some((_, e)) = r.first_error {
                            return Err(fail(VARIANTS[v], e.message));
                        }
                    }
                    _ => {
                        let (mut f, mut s, mut x) = ([0.0; 9], [0.0; 6], vec![0.0; ns]);
                        for p in 0..n {
                            for (c, a) in f.iter_mut().enumerate() {
                                *a = fc[c * n + p];
                            }
                            for (c, a) in x.iter_mut().enumerate() {
                                *a = stc[c * n + p];
                            }
                            let info = m
                                .update(1e-8, &f, &f, &mut s, &mut x)
                                .map_err(|e| fail(VARIANTS[3], e.message))?;
                            std::hint::black_box(info);
                            for (c, a) in s.iter().enumerate() {
                                sigc[c * n + p] = *a;
                            }
                            for (c, a) in x.iter().enumerate() {
                                stc[c * n + p] = *a;
                            }
                        }
                    }
                }
                t[v] = start.elapsed().as_secs_f64() / n as f64;
            }
            for v in 0..VARIANTS.len() {
                times[v].push(t[v]);
                ratios[v].push(t[v] / t[0]);
            }
        }
        let mut timing = BatchTiming {
            model,
            state_len: ns,
            points: n,
            rounds,
            median: [0.0; 4],
            ratio: [0.0; 4],
        };
        for v in 0..VARIANTS.len() {
            timing.median[v] = median(&mut times[v]);
            timing.ratio[v] = median(&mut ratios[v]);
        }
        out.push(timing);
    }
    Ok(out)
}

/// The report's section: the table and whether the batch target is met.
pub fn section(md: &mut String, timings: &[BatchTiming]) {
    let Some(first) = timings.first() else {
        return;
    };
    writeln!(
        md,
        "\n### Batch against single calls, interleaved\n\n\
         Timed by this command: {} rounds over {} basalt points on an elastic increment, \
         each round timing every variant once in an order that rotates between rounds. \
         The ratio is the median over rounds of a variant's time over the single calls of \
         the same round, so that the machine's drifts cancel out of it.\n\n\
         | model | variant | median per point | × single calls (point-major) |\n\
         |---|---|---:|---:|",
        first.rounds, first.points
    )
    .unwrap();
    for t in timings {
        for (v, name) in VARIANTS.iter().enumerate() {
            writeln!(
                md,
                "| {} ({} state slot{}) | {name} | {:.3} µs | {:.3} |",
                t.model,
                t.state_len,
                if t.state_len == 1 { "" } else { "s" },
                t.median[v] * 1e6,
                t.ratio[v]
            )
            .unwrap();
        }
    }
    let pm_ok = timings.iter().all(|t| t.ratio[1] <= 1.0);
    let cm_ok = timings.iter().all(|t| t.ratio[2] <= t.ratio[3]);
    let worst_cm = timings.iter().map(|t| t.ratio[2]).fold(0.0, f64::max);
    writeln!(
        md,
        "\nPoint-major batch at least as fast per point as single calls: {}. A \
         component-major batch copies each point's F, stress and state through point-major \
         rows 32 points at a time (one contiguous run per component column), which costs up \
         to {:.2}× the point-major single calls here; against what a caller holding \
         component-major arrays does without it (single calls with its own gather and \
         scatter) the batch is {}.",
        if pm_ok { "met" } else { "not met" },
        worst_cm,
        if cm_ok { "at least as fast" } else { "slower" }
    )
    .unwrap();
}
