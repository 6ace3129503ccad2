//! Contact between velocity fields on the grid (Bardenhagen et al. 2001, "An improved contact
//! algorithm for the material point method"): at a node where several fields have mass, a
//! field that approaches the others along the contact normal gets its normal relative
//! velocity removed and its tangential relative velocity reduced by Coulomb friction.
//!
//! For field f with velocity v_f, centre-of-mass velocity v_cm = Σ m_g v_g / Σ m_g and outward
//! normal n_f = (g_f − Σ_{g≠f} g_g)/|·|, where g_f = Σ_p m_p ∇S_ip (which points out of the
//! body: the nodal shape function grows toward its node, away from the particles): with Δv = v_f − v_cm and Δv_n = Δv·n_f > 0
//! (approaching), v_f ← v_f − Δv_n n_f − min(μ, |Δv_t|/Δv_n) Δv_n t, t = Δv_t/|Δv_t|.
//! With two fields the normals are exactly opposite, so the corrections conserve momentum.
//! No slip is μ = ∞ (v_f ← v_cm while approaching). Contact acts on the updated velocities v*,
//! as in the original method.

use rayon::prelude::*;

use crate::grid::{NodeRec, Nodes, F, M};
use crate::scene::ContactKind;

/// Applies contact to the updated nodal velocities v* (slot F). The start-of-step velocities v
/// (slot P) stay as interpolated, so the FLIP increment v* − v carries the contact impulse
/// to the particles. Returns the nodal kinetic energy the corrections removed \[J\] (summed per
/// fixed node segment, then in order: independent of the thread count).
pub fn exchange(nodes: &mut Nodes, mass_eps: f64, kind: ContactKind) -> f64 {
    let nf = nodes.nfields;
    let mu = match kind {
        ContactKind::Friction(mu) => mu,
        ContactKind::NoSlip => f64::INFINITY,
    };
    let ke = |r: &[NodeRec]| -> f64 {
        r.iter()
            .map(|x| 0.5 * x[M] * (x[F] * x[F] + x[F + 1] * x[F + 1] + x[F + 2] * x[F + 2]))
            .sum()
    };
    let lost: Vec<f64> = nodes
        .rec
        .par_chunks_mut(nf * 1024)
        .zip(nodes.grad_m.par_chunks(nf * 1024))
        .map(|(recs, gms)| {
            let mut lost = 0.0;
            for (r, g) in recs.chunks_mut(nf).zip(gms.chunks(nf)) {
                let occupied = r.iter().filter(|x| x[M] > mass_eps).count();
                if occupied >= 2 {
                    let before = ke(r);
                    if std::env::var("BRITTLE_CONTACT_BOTH").is_ok() {
                        node(r, g, mass_eps, mu, crate::grid::P);
                    }
                    node(r, g, mass_eps, mu, F);
                    lost += before - ke(r);
                }
            }
            lost
        })
        .collect();
    lost.iter().sum()
}

fn node(r: &mut [NodeRec], g: &[[f64; 4]], mass_eps: f64, mu: f64, slot: usize) {
    let mut mtot = 0.0;
    let mut pcm = [0.0; 3];
    let mut gsum = [0.0; 3];
    for (x, gm) in r.iter().zip(g) {
        if x[M] > mass_eps {
            mtot += x[M];
            for d in 0..3 {
                pcm[d] += x[M] * x[slot + d];
                gsum[d] += gm[d];
            }
        }
    }
    let vcm = [pcm[0] / mtot, pcm[1] / mtot, pcm[2] / mtot];
    for (x, gm) in r.iter_mut().zip(g) {
        if x[M] <= mass_eps {
            continue;
        }
        let mut n = [
            2.0 * gm[0] - gsum[0],
            2.0 * gm[1] - gsum[1],
            2.0 * gm[2] - gsum[2],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if !(len > 0.0) {
            continue;
        }
        for c in &mut n {
            *c /= len;
        }
        let dv = [x[slot] - vcm[0], x[slot + 1] - vcm[1], x[slot + 2] - vcm[2]];
        let dn = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
        if dn <= 0.0 {
            continue; // separating
        }
        let vt = [dv[0] - dn * n[0], dv[1] - dn * n[1], dv[2] - dn * n[2]];
        let vt_len = (vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]).sqrt();
        let ratio = if vt_len > 0.0 {
            (mu * dn).min(vt_len) / vt_len
        } else {
            0.0
        };
        for d in 0..3 {
            x[slot + d] -= dn * n[d] + ratio * vt[d];
        }
    }
}
