//! The energy identity of the default formulation (spec §23.2): at fixed damage the stress
//! derives from the stored energy W(F, D), and a damage increment dissipates what W loses at
//! fixed F. So along any strain path the work of the stress equals the change of W plus the
//! booked dissipation, and at fixed F (no work) the dissipation is exactly the drop of W.
//! Each test drives one point with diagonal F, where the work per reference volume is
//! Σ_i P_ii ΔF_ii with P = J σ F^{-T} (trapezoidal rule in each increment).

mod common;

use common::{fresh, material, stretch};
use tonge_ramesh::tensor::Mat3;
use tonge_ramesh::Material;

/// First Piola–Kirchhoff diagonal of a Cauchy stress at a diagonal F.
fn piola_diagonal(f: &Mat3, sig: &[f64; 6]) -> [f64; 3] {
    let j = f[0] * f[4] * f[8];
    [0, 1, 2].map(|i| j * sig[i] / f[4 * i])
}

/// Totals of a walk, per reference volume \[J/m^3\].
struct Walk {
    work: f64,
    stored: f64,
    dissipated: f64,
    damage: f64,
    failed: bool,
    /// Per leg: the dissipation booked in it and J_GP at its end (1 without granular flow).
    legs: Vec<(f64, f64)>,
}

impl Walk {
    /// What no book holds: ΔW + dissipation − work.
    fn residual(&self) -> f64 {
        self.stored + self.dissipated - self.work
    }
}

/// Drives a fresh point through legs of (Δ axial, Δ lateral log strain, increments) at the
/// strain rate `rate` of the axial strain.
fn walk(m: &Material, legs: &[(f64, f64, usize)], rate: f64) -> Walk {
    let mut st = fresh(m);
    let mut sig = [0.0; 6];
    let (mut a, mut l) = (0.0, 0.0);
    let mut f0 = stretch(a, l);
    let (mut work, mut dissipated, mut w) = (0.0, 0.0, 0.0);
    let mut failed = false;
    let mut books = Vec::new();
    let jgp = |st: &[f64]| m.layout().granular.map_or(1.0, |i| st[i + 6]);
    for &(da, dl, n) in legs {
        let leg_start = dissipated;
        let dt = da.abs() / n as f64 / rate;
        for _ in 0..n {
            a += da / n as f64;
            l += dl / n as f64;
            let f1 = stretch(a, l);
            let p0 = piola_diagonal(&f0, &sig);
            let info = m.update(dt, &f0, &f1, &mut sig, &mut st).unwrap();
            let p1 = piola_diagonal(&f1, &sig);
            work += (0..3)
                .map(|i| 0.5 * (p0[i] + p1[i]) * (f1[4 * i] - f0[4 * i]))
                .sum::<f64>();
            dissipated += info.dissipated_energy;
            w = info.stored_energy * m.params().density();
            failed |= info.failed_now;
            f0 = f1;
        }
        books.push((dissipated - leg_start, jgp(&st)));
    }
    let damage = m.layout().damage.map_or(0.0, |i| st[i]);
    Walk {
        work,
        stored: w,
        dissipated,
        damage,
        failed,
        legs: books,
    }
}

/// The presets with the defaults, isothermal, and (basalt) unable to fail.
const CASES: &[(&str, &[(&str, f64)])] = &[
    ("basalt", &[]),
    ("basalt", &[("heating", 0.0)]),
    ("basalt", &[("failure", 0.0)]),
    ("pyrex", &[]),
    ("pyrex", &[("heating", 0.0)]),
];

/// Compression with lateral expansion to failure, opening in tension, recompression.
const PATH: [(f64, f64, usize); 3] = [
    (-0.02, 0.008, 4000),
    (0.04, 0.02, 4000),
    (-0.03, -0.02, 4000),
];

/// The work of the stress is stored or dissipated, with heating on and off, with and
/// without failure, for both presets. The balance is exact in the limit of small increments
/// and its discrete residual is first order in the increment: the work is the trapezoidal
/// rule on end-of-increment stresses, which already carry the increment's damage (an error
/// ½ Δσ_D : ΔF per increment, Δσ_D the stress change by damage at fixed F), and the
/// dissipation of §22.5 step 5.6 is a Riemann sum of the §23.2 bracket over the sub-steps.
/// So with 4000 increments per leg the residual is below 2e-3 of the work; halving the
/// increments doubles it (ratio 1.6 to 2.4); and its Richardson extrapolation to zero
/// increment, 2 r(h) − r(2h), is below 2e-4 of the work — an energy term missing from the
/// books would not vanish with the increment.
#[test]
fn work_is_stored_or_dissipated_along_a_damaging_path() {
    for &(name, sets) in CASES {
        let m = material(name, sets);
        let r = walk(&m, &PATH, 1e4 / 4.0);
        let half: Vec<_> = PATH.iter().map(|&(a, l, n)| (a, l, n / 2)).collect();
        let h = walk(&m, &half, 1e4 / 4.0);
        let (fine, coarse) = (r.residual() / r.work, h.residual() / h.work);
        println!("{name} {sets:?}: residual/work {fine:.3e} (4000/leg), {coarse:.3e} (2000/leg)");
        assert!(
            r.damage > 0.25,
            "{name} {sets:?}: the path must damage (D = {})",
            r.damage
        );
        assert!(r.dissipated > 0.0, "{name} {sets:?}: damage dissipates");
        assert_eq!(
            r.failed,
            m.params().effects().failure,
            "{name} {sets:?}: the path fails exactly when failure is on"
        );
        assert!(
            fine.abs() <= 2e-3,
            "{name} {sets:?}: work {:.6e}, ΔW {:.6e}, dissipated {:.6e}, residual {:.3e} J/m^3",
            r.work,
            r.stored,
            r.dissipated,
            r.residual()
        );
        assert!(
            (1.6..=2.4).contains(&(coarse / fine)),
            "{name} {sets:?}: the residual is not first order in the increment: {coarse:e} \
             with 2000 increments per leg, {fine:e} with 4000"
        );
        assert!(
            (2.0 * fine - coarse).abs() <= 2e-4,
            "{name} {sets:?}: the residual extrapolates to {:e} of the work at zero increment",
            2.0 * fine - coarse
        );
    }
}

/// At fixed F the stress does no work, so whatever damage grows in one long increment, the
/// booked dissipation is exactly the drop of W — also when the increment carries D across
/// the κ1 floor of eq. 6 (the bracket of §23.2 drops its bulk term there), to failure, and
/// for a material that cannot fail (the κ2 floor).
#[test]
fn dissipation_at_fixed_deformation_is_the_drop_of_stored_energy() {
    for &(name, sets) in CASES {
        let m = material(name, sets);
        let rho0 = m.params().density();
        for hold in [1e-6, 1e-5, 1e-4] {
            let mut st = fresh(&m);
            let mut sig = [0.0; 6];
            // ramp the compression until damage has started to grow
            let di = m.layout().damage.unwrap();
            let mut f0 = stretch(0.0, 0.0);
            let mut k = 0;
            while st[di] < 0.005 {
                k += 1;
                assert!(k < 10_000, "{name} {sets:?}: no growth on the ramp");
                let f1 = stretch(-1e-5 * k as f64, 4e-6 * k as f64);
                m.update(1e-9, &f0, &f1, &mut sig, &mut st).unwrap();
                f0 = f1;
            }
            let w0 = m
                .update(0.0, &f0, &f0, &mut sig, &mut st)
                .unwrap()
                .stored_energy
                * rho0;
            let d0 = st[di];
            let info = m.update(hold, &f0, &f0, &mut sig, &mut st).unwrap();
            let w1 = info.stored_energy * rho0;
            assert!(
                st[di] > d0 + 0.05,
                "{name} {sets:?} hold {hold}: damage must grow a lot ({d0} -> {})",
                st[di]
            );
            let drop = w0 - w1;
            assert!(
                (info.dissipated_energy - drop).abs() <= 1e-9 * w0,
                "{name} {sets:?} hold {hold}: D {d0:.4} -> {:.4}, failed {}: dissipated {:.9e} \
                 but W dropped {drop:.9e} J/m^3",
                st[di],
                info.failed_now,
                info.dissipated_energy
            );
        }
    }
}

/// A closed loop in (axial, lateral) strain — compression with lateral expansion, then
/// lateral compression, back to F = I — through large strains with damage off: an elastic
/// cycle. The work of the stress over it is zero (ΔW = 0, nothing dissipated) up to the
/// trapezoidal rule's error, which is second order in the increment (halving the increments
/// divides it by 4 within 1 %); with 2000 increments per leg it is below 1e-7 of the work of
/// the first leg, and the stored energy back at F = I is zero to round-off of that work.
#[test]
fn work_over_an_elastic_cycle_is_zero() {
    for name in ["basalt", "pyrex"] {
        let m = material(name, &[("damage_model", 0.0)]);
        let cycle = |n: usize| {
            let legs = [(-0.04, 0.01, n), (0.0, -0.03, n), (0.04, 0.02, n)];
            let first = walk(&m, &legs[..1], 1e3);
            (walk(&m, &legs, 1e3), first.work)
        };
        let (coarse, leg_work) = cycle(1000);
        let (fine, _) = cycle(2000);
        assert!(
            leg_work > 1e6,
            "{name}: the first leg does work ({leg_work:e} J/m^3)"
        );
        assert_eq!(fine.dissipated, 0.0);
        assert_eq!(fine.damage, 0.0);
        assert!(
            fine.stored.abs() <= 1e-12 * leg_work,
            "{name}: W back at F = I is {:e} J/m^3",
            fine.stored
        );
        let ratio = coarse.work / fine.work;
        println!(
            "{name}: work over the cycle {:.3e} (1000/leg), {:.3e} (2000/leg) J/m^3, first leg \
             {leg_work:.4e} J/m^3, ratio {ratio:.3}",
            coarse.work, fine.work
        );
        assert!(
            fine.work.abs() <= 1e-7 * leg_work,
            "{name}: the cycle does {:e} J/m^3 of net work",
            fine.work
        );
        assert!(
            (ratio - 4.0).abs() < 0.04,
            "{name}: the cycle's residual work is not the trapezoidal rule's (ratio {ratio})"
        );
    }
}

/// Granular flow (`granular_flow = 1`, EXTENSIONS_SPEC E1.12): basalt compressed with lateral
/// expansion past D_c and to failure, sheared further on the cone, dilated towards the apex
/// (J_GP grows), compacted past the crush pressure P_e (J_GP falls back), partly unloaded, then cycled
/// inside the cone. The flow runs at fixed F after an elastic trial, so the work of the
/// stress is the change of the granular stored energy κ ρ0 E(J_el) + ½ G (tr b̄_e − 3) plus
/// the booked dissipation (return, damage and failure release) up to the step error of the
/// trapezoidal work: the return's dissipation already leaves out the share ½ (τ^tr − τ):Δε
/// that the end stress does not do as work, so what remains is the trapezoidal rule's own
/// error on the trial and, before failure, the first-order error of the damage integration
/// (see the damaging path above), both vanishing with the increment. So the residual is
/// below 2e-4 of the work with 2000 increments per leg and shrinks (by a factor 0.8 at least)
/// at each halving of the increments from 1000 to 4000 per leg — an unbooked energy term
/// would not vanish with the increment (the backward-Euler work of E1.18 alone left 8e-2 of
/// the work unbooked here, with 1000 or 2000 increments per leg alike). The cycles inside
/// the cone dissipate nothing.
#[test]
fn work_is_stored_or_dissipated_with_granular_flow() {
    let path = |n: usize| {
        [
            (-0.02, 0.004, n),     // confined compression to failure
            (-0.02, 0.01, n),      // shear on the cone, dilatancy
            (0.005, 0.02, n),      // dilation towards the apex
            (-0.03, -0.03, n),     // compaction past P_e
            (0.004, 0.004, n / 4), // partial unload into the cone
            (0.002, 0.0, n / 4),   // two cycles inside the cone
            (-0.002, 0.0, n / 4),
            (0.002, 0.0, n / 4),
            (-0.002, 0.0, n / 4),
        ]
    };
    // Crush pressures lowered (P_e = 30 MPa, P_c = 0.3 GPa) so that the failed point's
    // pressure κ1 P0 reaches them.
    let crush = [
        ("granular_flow", 1.0),
        ("compaction_start_pressure", 0.03e9),
        ("compaction_full_pressure", 0.3e9),
    ];
    for heating in [1.0, 0.0] {
        let mut sets = crush.to_vec();
        sets.push(("heating", heating));
        let m = material("basalt", &sets);
        let res: Vec<(Walk, f64)> = [1000, 2000, 4000]
            .iter()
            .map(|&n| {
                let w = walk(&m, &path(n), 1e4 / 4.0);
                let rel = w.residual() / w.work;
                (w, rel)
            })
            .collect();
        let rel: Vec<f64> = res.iter().map(|x| x.1).collect();
        let r = &res[1].0;
        println!(
            "basalt {sets:?}: work {:.4e}, ΔW {:.4e}, dissipated {:.4e} J/m^3; residual/work \
             {:.3e}, {:.3e}, {:.3e} (1000, 2000, 4000 per leg); legs (dissipated, J_GP) {:?}",
            r.work, r.stored, r.dissipated, rel[0], rel[1], rel[2], r.legs
        );
        assert!(r.failed, "{sets:?}: the path must fail the point");
        let jgp: Vec<f64> = r.legs.iter().map(|l| l.1).collect();
        assert!(
            jgp[2] > 1.001,
            "{sets:?}: the dilation must dilate (J_GP {jgp:?})"
        );
        assert!(
            jgp[3] < jgp[2],
            "{sets:?}: compaction must lower J_GP ({jgp:?})"
        );
        assert!(
            r.legs.iter().all(|l| l.0 >= 0.0) && r.legs[1].0 > 0.0,
            "{sets:?}: the flow dissipates, never negatively ({:?})",
            r.legs
        );
        for (k, l) in r.legs.iter().enumerate().skip(5) {
            assert_eq!(
                l.0, 0.0,
                "{sets:?}: cycle leg {k} inside the cone dissipates"
            );
            assert_eq!(l.1, jgp[4], "{sets:?}: cycle leg {k} changes J_GP");
        }
        assert!(
            rel[1].abs() <= 2e-4,
            "{sets:?}: work {:.6e}, ΔW {:.6e}, dissipated {:.6e}, residual {:.3e} J/m^3",
            r.work,
            r.stored,
            r.dissipated,
            r.residual()
        );
        assert!(
            rel[1].abs() <= 0.8 * rel[0].abs() && rel[2].abs() <= 0.8 * rel[1].abs(),
            "{sets:?}: the residual does not shrink with the increment: {rel:?}"
        );
    }
}
