//! Undamaged volumetric response: Mie–Grüneisen pressure (paper eq. 1 as corrected in
//! MODEL_SPEC §3.1), its cold energy e_c (§3.3, tabulated once per material, §22.1 item 7),
//! the tangent bulk modulus K_t (§3.4) and the linear alternative.
#![forbid(unsafe_code)]

use crate::params::{EosModel, Params};

/// Number of table intervals on [0, eta_cap]; cubic Hermite with exact derivatives gives
/// better than 1e-8 relative accuracy for both presets (tested against quadrature).
const TABLE_INTERVALS: usize = 1024;

/// The equation of state of one material, immutable after construction.
#[derive(Clone, Debug)]
pub struct Eos {
    model: EosModel,
    rho0: f64,
    c0sq: f64,
    k0: f64,
    s: f64,
    gamma0: f64,
    cv: f64,
    theta0: f64,
    /// c_v θ0 Γ0 for an isothermal Mie–Grüneisen material (heating off), else 0: the term
    /// that turns the internal energy E(η, θ0) into the free energy ψ (see [`EosPoint`]).
    isothermal_shift: f64,
    /// eta_cap = min(0.95/S, 0.9) (§22.1 item 7); infinite for the linear EOS.
    eta_cap: f64,
    /// Table spacing and values of I(eta) = ∫0^eta e^{-Γ0 x} (p_H/ρ0)(1 − Γ0 x/2) dx (§3.3).
    h: f64,
    table: Vec<f64>,
    /// Integrand of (3.6) at the table nodes (the Hermite slopes), so a lookup needs no exp.
    slopes: Vec<f64>,
}

/// Pressure and its derivatives at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EosPoint {
    /// Undamaged pressure P0 \[Pa\], compression positive.
    pub pressure: f64,
    /// Specific stored energy \[J/kg\], whose ρ0-multiple is the volumetric stored energy per
    /// reference volume of §23.2 (W = κ_p ρ0 E + ...): with heating on the internal energy
    /// E = c_v (θ − θ0) + e_c(η), the work potential of P0 along the isentropes (§23.1). With
    /// heating off (θ = θ0 throughout) the work potential of P0(η, θ0) is the free energy
    /// ψ = E(η, θ0) − θ0 s = E(η, θ0) + c_v θ0 Γ0 η (s = c_v ln(θ/(θ0 e^{Γ0 η})), zero on
    /// the isentrope through θ0), and that is what this holds: ρ0 dψ/dη = P0(η, θ0).
    pub energy: f64,
    /// Tangent modulus K_t = dP0/dη along the isentrope \[Pa\] (§3.4, = K0 at η ≤ 0).
    pub tangent_modulus: f64,
}

impl Eos {
    /// Builds the EOS and its cold-energy table (§22.1 item 7).
    pub fn new(p: &Params) -> Eos {
        let model = p.eos_model();
        let rho0 = p.density();
        let c0 = p.bulk_sound_speed();
        let s = p.hugoniot_slope();
        let gamma0 = p.gruneisen_gamma();
        let eta_cap = match model {
            EosModel::MieGruneisen => {
                if s > 0.0 {
                    (0.95 / s).min(0.9)
                } else {
                    0.9
                }
            }
            EosModel::Linear => f64::INFINITY,
        };
        let mut eos = Eos {
            model,
            rho0,
            c0sq: c0 * c0,
            k0: rho0 * c0 * c0,
            s,
            gamma0,
            cv: p.specific_heat(),
            theta0: p.reference_temperature(),
            isothermal_shift: if model == EosModel::MieGruneisen && !p.effects().heating {
                p.specific_heat() * p.reference_temperature() * gamma0
            } else {
                0.0
            },
            eta_cap,
            h: 0.0,
            table: Vec::new(),
            slopes: Vec::new(),
        };
        if model == EosModel::MieGruneisen {
            eos.h = eta_cap / TABLE_INTERVALS as f64;
            eos.table = Vec::with_capacity(TABLE_INTERVALS + 1);
            let mut acc = 0.0;
            eos.table.push(0.0);
            for j in 0..TABLE_INTERVALS {
                let a = j as f64 * eos.h;
                acc += eos.gauss_legendre(a, a + eos.h);
                eos.table.push(acc);
            }
            eos.slopes = (0..=TABLE_INTERVALS)
                .map(|j| eos.integrand(j as f64 * eos.h))
                .collect();
        }
        eos
    }

    /// Largest admissible compression eta = 1 − J (§23.4).
    pub fn eta_cap(&self) -> f64 {
        self.eta_cap
    }

    /// K0 = ρ0 C0².
    pub fn k0(&self) -> f64 {
        self.k0
    }

    /// Hugoniot pressure p_H(η) = ρ0 C0² η / (1 − Sη)² for η ≥ 0, ρ0 C0² η below (§22.3 a).
    #[inline]
    fn hugoniot_pressure(&self, eta: f64) -> f64 {
        if eta > 0.0 {
            let den = 1.0 - self.s * eta;
            self.k0 * eta / (den * den)
        } else {
            self.k0 * eta
        }
    }

    /// Integrand of (3.6): e^{−Γ0 x} (p_H(x)/ρ0)(1 − Γ0 x/2).
    #[inline]
    fn integrand(&self, x: f64) -> f64 {
        (-self.gamma0 * x).exp() * self.hugoniot_pressure(x) / self.rho0
            * (1.0 - 0.5 * self.gamma0 * x)
    }

    /// 8-point Gauss–Legendre quadrature of the integrand on [a, b].
    fn gauss_legendre(&self, a: f64, b: f64) -> f64 {
        const X: [f64; 4] = [
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ];
        const W: [f64; 4] = [
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_5,
            0.101_228_536_290_376_3,
        ];
        let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
        let mut sum = 0.0;
        for k in 0..4 {
            sum += W[k] * (self.integrand(m - r * X[k]) + self.integrand(m + r * X[k]));
        }
        sum * r
    }

    /// I(η) of (3.6) by cubic Hermite interpolation of the table (exact end derivatives).
    #[inline]
    fn isentrope_integral(&self, eta: f64) -> f64 {
        let u = eta / self.h;
        let j = (u as usize).min(TABLE_INTERVALS - 1);
        let t = u - j as f64;
        let (y0, y1) = (self.table[j], self.table[j + 1]);
        let (d0, d1) = (self.slopes[j] * self.h, self.slopes[j + 1] * self.h);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * d0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * d1
    }

    /// Isentropic energy e_iso(η) = e^{Γ0η} I(η) through (η = 0, θ = 0) (§22.1 item 7).
    #[inline]
    pub fn isentrope_energy(&self, eta: f64) -> f64 {
        self.isentrope_energy_with(eta, (self.gamma0 * eta).exp())
    }

    /// e_iso(η) given e^{Γ0η}.
    #[inline]
    fn isentrope_energy_with(&self, eta: f64, exp_g_eta: f64) -> f64 {
        if eta > 0.0 {
            exp_g_eta * self.isentrope_integral(eta)
        } else {
            0.5 * self.c0sq * eta * eta
        }
    }

    /// Cold energy e_c(η) = e_iso(η) + c_v θ0 (1 − e^{Γ0η}) ((3.7) with m = 1, and (3.8)).
    #[inline]
    pub fn cold_energy(&self, eta: f64) -> f64 {
        self.isentrope_energy(eta) + self.cv * self.theta0 * (1.0 - (self.gamma0 * eta).exp())
    }

    /// Pressure, energy and tangent modulus at J and temperature θ (§22.3 a).
    ///
    /// The caller guarantees J > 0 and 1 − J < eta_cap.
    #[inline]
    pub fn evaluate(&self, j: f64, theta: f64) -> EosPoint {
        let eta = 1.0 - j;
        match self.model {
            EosModel::Linear => EosPoint {
                pressure: self.k0 * eta,
                energy: 0.5 * self.c0sq * eta * eta,
                tangent_modulus: self.k0,
            },
            EosModel::MieGruneisen => {
                let g = self.gamma0;
                let eg = (g * eta).exp();
                let e_iso = self.isentrope_energy_with(eta, eg);
                let energy =
                    self.cv * (theta - self.theta0) + e_iso + self.cv * self.theta0 * (1.0 - eg);
                let ph = self.hugoniot_pressure(eta);
                let pressure = ph * (1.0 - 0.5 * g * eta) + g * self.rho0 * energy;
                // K_t = d/dη [p_H (1 − Γ0η/2) + Γ0 ρ0 e_iso(η)]  (exact form of (3.11)–(3.12))
                let tangent_modulus = if eta > 0.0 {
                    let den = 1.0 - self.s * eta;
                    let dph = self.k0 * (1.0 + self.s * eta) / (den * den * den);
                    let de_iso = g * e_iso + ph / self.rho0 * (1.0 - 0.5 * g * eta);
                    dph * (1.0 - 0.5 * g * eta) - 0.5 * g * ph + g * self.rho0 * de_iso
                } else {
                    self.k0
                };
                EosPoint {
                    pressure,
                    // isothermal: ψ = E + c_v θ0 Γ0 η, the work potential at θ0
                    energy: energy + self.isothermal_shift * eta,
                    tangent_modulus,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn basalt_theta0_zero() -> Eos {
        let mut p = Params::preset("basalt").unwrap();
        p.set("reference_temperature", 1e-300).ok();
        let mut e = Eos::new(&p);
        e.theta0 = 0.0;
        e
    }

    /// Spec §17.4, θ0 = 0 column: PTR-verified mean stresses (our e_c is exact, the series
    /// is accurate to < 1e-6 for basalt in this range).
    #[test]
    fn basalt_pressure_matches_spec_17_4() {
        let e = basalt_theta0_zero();
        for (j, p_ref, kt_ref) in [
            (0.99, 0.5142449e9, 5.215891e10),
            (0.95, 2.724215205e9, 5.846741e10),
            (0.90, 5.868263575e9, 6.753059e10),
            (0.80, 13.71543113e9, 9.068032e10),
        ] {
            let pt = e.evaluate(j, 0.0);
            // P: 1e-6, the accuracy §3.3 states for PTR's series cold energy (the reference
            // values are PTR's; ours is the exact integral). K_t: printed to 7 digits, half a
            // unit of the last is at most 9.6e-8: 1e-7.
            assert_relative_eq!(pt.pressure, p_ref, max_relative = 1e-6);
            assert_relative_eq!(pt.tangent_modulus, kt_ref, max_relative = 1e-7);
        }
        // Tension branch: exactly linear, P = K0 η with η = −0.05 (round-off), which the
        // spec prints as 2.534868 GPa.
        let pt = e.evaluate(1.05, 0.0);
        assert_relative_eq!(pt.pressure, -0.05 * e.k0(), max_relative = 1e-14);
        assert_relative_eq!(pt.pressure, -2.534868e9, max_relative = 2e-7);
    }

    /// Spec §17.4: e_c(0.05) = 2.313408612e4 J/kg, e_c(0.1) = 9.722063200e4 J/kg (θ0 = 0).
    #[test]
    fn cold_energy_matches_spec() {
        let e = basalt_theta0_zero();
        assert_relative_eq!(e.cold_energy(0.05), 2.313408612e4, max_relative = 1e-8);
        assert_relative_eq!(e.cold_energy(0.1), 9.722063200e4, max_relative = 1e-8);
    }

    /// The tangent modulus is the derivative of the pressure along the isentrope.
    #[test]
    fn tangent_is_derivative_of_pressure() {
        for name in ["basalt", "pyrex"] {
            let p = Params::preset(name).unwrap();
            let e = Eos::new(&p);
            let th0 = p.reference_temperature();
            let g = p.gruneisen_gamma();
            for eta in [0.01, 0.1, 0.3, 0.5 * e.eta_cap(), 0.98 * e.eta_cap()] {
                let h = 1e-6;
                let pr = |et: f64| e.evaluate(1.0 - et, th0 * (g * et).exp()).pressure;
                let fd = (pr(eta + h) - pr(eta - h)) / (2.0 * h);
                let kt = e.evaluate(1.0 - eta, th0 * (g * eta).exp()).tangent_modulus;
                assert_relative_eq!(kt, fd, max_relative = 1e-5);
            }
        }
    }

    /// The table agrees with direct adaptive quadrature near the Pyrex pole (§3.3 accuracy).
    #[test]
    fn table_accurate_near_pyrex_pole() {
        let p = Params::preset("pyrex").unwrap();
        let e = Eos::new(&p);
        for eta in [0.001, 0.2, 0.4, 0.5, 0.545] {
            let n = 20000;
            let hh = eta / n as f64;
            let direct: f64 = (0..n)
                .map(|k| e.gauss_legendre(k as f64 * hh, (k + 1) as f64 * hh))
                .sum();
            assert_relative_eq!(e.isentrope_integral(eta), direct, max_relative = 1e-8);
        }
        // §3.3: exact I-based e_c at η = 0.4 is 7.1438e6 J/kg (θ0 = 0), 5 printed digits:
        // half a unit of the last is 7.0e-6 relative.
        assert_relative_eq!(e.isentrope_energy(0.4), 7.1438e6, max_relative = 7.0e-6);
    }

    /// Pyrex p_H (1 − Γ0η/2) at η = 0.05 is 2.746352 GPa (§17.4).
    #[test]
    fn pyrex_hugoniot_term() {
        let p = Params::preset("pyrex").unwrap();
        let e = Eos::new(&p);
        assert_relative_eq!(
            e.hugoniot_pressure(0.05) * (1.0 - 0.5 * 0.53 * 0.05),
            2.746352e9,
            // 7 printed digits: half a unit of the last is 1.8e-7 relative
            max_relative = 1.9e-7
        );
    }
}
