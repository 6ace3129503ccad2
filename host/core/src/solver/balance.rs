//! Energy and momentum balances.
//!
//! Energies \[J\] of the active particles:
//! - kinetic Σ ½ m |v|²;
//! - internal (stored) Σ m W/ρ0 from the library's step report (elastic + thermal energy,
//!   including the heat the host adds from the artificial viscosity);
//! - contact potential Σ ½ k g² of the overlapping particle pairs in contact (`contact`),
//!   stored energy that the rebound returns;
//! - contact numerical loss: the cumulative work the pair's normal forces took from the
//!   particles (−Σ F_n · Δx per step, on their actual displacements) minus the potential
//!   now. The explicit step applies forces found at the start of a step over the whole step,
//!   so a pair that closes or opens inside a step stores slightly more or less than its work:
//!   this is that integration error of the contact, booked, not hidden in `energy_error`;
//! - dissipated by damage, cumulative Σ V0 Δ(dissipated energy density);
//! - viscous, cumulative work of the artificial viscosity Σ (−q tr d) V dt over the points
//!   where it dissipates (−q tr d > 0); never negative, and all of it is heat;
//! - viscous lag (≤ 0): the same work where it is negative. The q that acts in a step was
//!   found from the compression of the step before; a point that starts to expand meets it
//!   once more and q gives energy back to the motion. That energy is booked here (the
//!   particles gain it), not taken from the heat;
//! - degradation switch: the bulk factor κ_p of the stored energy W = κ_p ρ0 E + ... jumps
//!   where P0 changes sign (paper eq. 6: max(κ*, κ1) in compression, κ* in tension; eq. 9:
//!   κ1 and 0 for a failed point) while the stress κ_p P0 passes through 0: the jump
//!   (κ_p,after − κ_p,before) m E is no work of the stress and is booked here with the
//!   opposite sign. It is mostly heat: a failed point in tension holds no W, yet its
//!   temperature (and the heat the viscosity adds to it) stays, and is back in W when it is
//!   compressed again;
//! - heat, cumulative Σ κ_p m c_v Δθ: the share of the heat added to temperature slots from
//!   that work that the library's stored energy W = κ_p ρ0 E + ... reflects (κ_p the bulk
//!   degradation factor of the point when it is heated; 0 for a failed point in tension).
//!   It is already part of the internal energy, so it is subtracted once in the total;
//! - friction, cumulative work of the contact pairs' Coulomb forces on the particles' actual
//!   displacements, −Σ F_f · Δx per step;
//! - contact guard, cumulative kinetic energy removed by the deep-penetration guard, booked
//!   from the particles' velocity changes;
//! - velocity filter: the kinetic energy the PIC (or XPIC) fraction β of the velocity update
//!   takes from the particles, Σ ½ m (|v_FLIP|² − |v|²) with v = (1 − β) v_FLIP + β v_PIC,
//!   booked per particle as it happens (the filter damps the particle velocities that the
//!   grid does not represent; 0 with pure FLIP);
//! - outflow: energy carried by particles that left the grid or were eroded.
//!
//! The total is kinetic + internal + contact potential + contact numerical loss + dissipated +
//! viscous + viscous lag + degradation switch − heat + friction + contact guard + velocity
//! filter + outflow − the body force's work (gravity, `loads.gravity`: booked on the grid as
//! Σ m g·(v + v*)/2 dt), and `energy_error` is its relative change from the start, against the initial total (or the largest kinetic energy seen when that is zero):
//! what no sink books is the scheme's own numerical error.
//!
//! Momentum: Σ m v of the active particles plus outflow, less the body force's impulse. Components normal to a fixed or
//! symmetric face are constrained (the face exerts reactions) and are left out of
//! `momentum_error` (all components when a face is fixed); the error is relative to the initial
//! momentum magnitude, or to the total mass times the largest initial speed when the initial
//! momentum is below 1e-6 of that (zero, or the round-off of bodies meeting head on).

/// What the steps add to a run's books: one step's (one chunk's) in a [`Partial`], the run's
/// so far in a [`Balance`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flows {
    /// Energy dissipated by damage \[J\].
    pub dissipated: f64,
    /// Viscous work where it dissipates \[J\] (≥ 0).
    pub viscous: f64,
    /// Viscous work where it is negative (lagged q) \[J\] (≤ 0).
    pub viscous_lag: f64,
    /// Minus the jumps of the stored energy at changes of sign of P0 \[J\].
    pub degradation_switch: f64,
    /// Heat added to temperature slots \[J\].
    pub heat: f64,
    /// Energy that left with particles (kinetic + internal) \[J\].
    pub outflow_energy: f64,
    /// Momentum that left with particles [kg m/s].
    pub outflow_momentum: [f64; 3],
    /// Mass that left \[kg\].
    pub outflow_mass: f64,
    /// Particles eroded.
    pub eroded: usize,
    /// Particles that left the grid.
    pub left: usize,
    /// Particles that needed sub-stepped retries.
    pub retried: usize,
    /// Growth-rate evaluations of the committed library updates (StepInfo::evaluations; the
    /// discarded attempts of a retry are not counted).
    pub evaluations: u64,
    /// Particles whose update was unreliable.
    pub unreliable: usize,
    /// Wall time spent re-running points in sub-increments (summed over threads) \[s\].
    pub retry_s: f64,
    /// Kinetic energy the PIC or XPIC part of the velocity update took from the particles,
    /// Σ ½ m (|v_FLIP|² − |v|²) \[J\] (0 for pure FLIP).
    pub velocity_filter: f64,
}

impl Flows {
    /// Adds another's flows.
    pub fn add(&mut self, o: &Flows) {
        self.dissipated += o.dissipated;
        self.viscous += o.viscous;
        self.viscous_lag += o.viscous_lag;
        self.degradation_switch += o.degradation_switch;
        self.heat += o.heat;
        self.outflow_energy += o.outflow_energy;
        for d in 0..3 {
            self.outflow_momentum[d] += o.outflow_momentum[d];
        }
        self.outflow_mass += o.outflow_mass;
        self.eroded += o.eroded;
        self.left += o.left;
        self.retried += o.retried;
        self.evaluations += o.evaluations;
        self.unreliable += o.unreliable;
        self.retry_s += o.retry_s;
        self.velocity_filter += o.velocity_filter;
    }
}

/// Sums over one chunk's particles for one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Partial {
    /// Σ ½ m v² \[J\].
    pub kinetic: f64,
    /// Σ m W/ρ0 \[J\].
    pub internal: f64,
    /// Σ m v [kg m/s].
    pub momentum: [f64; 3],
    /// Largest c + |v| \[m/s\].
    pub max_speed: f64,
    /// Smallest step-cut factor requested.
    pub min_pnewdt: f64,
    /// Largest damage.
    pub max_damage: f64,
    /// Failed particles (failed flag set).
    pub failed: usize,
    /// What this step adds to the books.
    pub flows: Flows,
}

impl Default for Partial {
    fn default() -> Self {
        Partial {
            kinetic: 0.0,
            internal: 0.0,
            momentum: [0.0; 3],
            max_speed: 0.0,
            min_pnewdt: 1.0,
            max_damage: 0.0,
            failed: 0,
            flows: Flows::default(),
        }
    }
}

impl Partial {
    /// Adds another chunk's sums (call in chunk order for determinism).
    pub fn add(&mut self, o: &Partial) {
        self.kinetic += o.kinetic;
        self.internal += o.internal;
        for d in 0..3 {
            self.momentum[d] += o.momentum[d];
        }
        self.max_speed = self.max_speed.max(o.max_speed);
        self.min_pnewdt = self.min_pnewdt.min(o.min_pnewdt);
        self.max_damage = self.max_damage.max(o.max_damage);
        self.failed += o.failed;
        self.flows.add(&o.flows);
    }
}

/// Cumulative balances of a run; its [`Flows`] are the run's so far (`balance.flows.viscous`).
#[derive(Clone, Debug, PartialEq)]
pub struct Balance {
    /// Kinetic energy now \[J\].
    pub kinetic: f64,
    /// Internal (stored) energy now \[J\].
    pub internal: f64,
    /// Momentum of the active particles now [kg m/s].
    pub momentum: [f64; 3],
    /// Largest damage now.
    pub max_damage: f64,
    /// Failed particles now.
    pub failed: usize,
    /// What the steps so far added to the books.
    pub flows: Flows,
    /// Contact potential of the pairs in contact now \[J\].
    pub contact_potential: f64,
    /// Cumulative work of the contact pairs' normal forces on the particles \[J\] (the
    /// potential plus the contact's numerical loss).
    pub contact_work: f64,
    /// Cumulative friction work of the contact pairs \[J\].
    pub friction: f64,
    /// Cumulative kinetic energy removed by the contact's deep-penetration guard \[J\].
    pub contact_guard: f64,
    /// Total energy at the start \[J\].
    pub initial_total: f64,
    /// Momentum at the start [kg m/s].
    pub initial_momentum: [f64; 3],
    /// Reference momentum for the relative error [kg m/s].
    pub momentum_scale: f64,
    /// Largest kinetic energy seen \[J\] (energy scale when the initial total is zero).
    pub max_kinetic: f64,
    /// Components counted in the momentum error.
    pub free_axes: [bool; 3],
    /// Work of the body force (gravity) on the grid so far \[J\].
    pub body_force_work: f64,
    /// Impulse of the body force so far [kg m/s].
    pub body_force_impulse: [f64; 3],
}

impl Balance {
    /// Starts the balance from the step-0 sums.
    pub fn new(p: &Partial, total_mass: f64, max_speed: f64, free_axes: [bool; 3]) -> Balance {
        let pm = (p.momentum.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let mut b = Balance {
            kinetic: p.kinetic,
            internal: p.internal,
            momentum: p.momentum,
            max_damage: p.max_damage,
            failed: p.failed,
            flows: Flows::default(),
            contact_potential: 0.0,
            contact_work: 0.0,
            friction: 0.0,
            contact_guard: 0.0,
            initial_total: 0.0,
            initial_momentum: p.momentum,
            // a net momentum below 1e-6 of M v_max is round-off of opposed momenta (two
            // bodies meeting head on): scaling by it would report that round-off as the error
            momentum_scale: if pm > 1e-6 * total_mass * max_speed {
                pm
            } else {
                total_mass * max_speed
            },
            max_kinetic: p.kinetic,
            free_axes,
            body_force_work: 0.0,
            body_force_impulse: [0.0; 3],
        };
        b.initial_total = b.total();
        b
    }

    /// Books the body force's work and impulse of one grid update.
    pub fn book_body_force(&mut self, b: &crate::solver::grid_update::BodyForceBook) {
        self.body_force_work += b.work;
        for d in 0..3 {
            self.body_force_impulse[d] += b.impulse[d];
        }
    }

    /// Books one step's sums.
    pub fn step(&mut self, p: &Partial) {
        self.kinetic = p.kinetic;
        self.internal = p.internal;
        self.momentum = p.momentum;
        self.max_damage = p.max_damage;
        self.failed = p.failed;
        self.flows.add(&p.flows);
        self.max_kinetic = self.max_kinetic.max(p.kinetic);
    }

    /// Books a contact pass at the end of a step: the potential at the current positions and
    /// the guard's loss with the kinetic-energy change it made after the step's sums.
    pub fn book_contact(&mut self, c: &crate::solver::contact::ContactSums) {
        self.contact_potential = c.potential;
        self.contact_work += c.normal_work;
        self.friction += c.friction;
        self.contact_guard -= c.guard_kinetic;
        self.kinetic += c.guard_kinetic;
    }

    /// Restarts the balance's reference total (after the initial contact pass): the contact
    /// work starts from the potential of the pairs already in contact.
    pub fn restart_total(&mut self) {
        self.contact_work = self.contact_potential;
        self.initial_total = self.total();
    }

    /// Numerical loss of the contact: its normal forces' work minus the potential now \[J\].
    pub fn contact_numerical(&self) -> f64 {
        self.contact_work - self.contact_potential
    }

    /// Energy the contact booked as lost: friction, the guard and the numerical loss \[J\].
    pub fn contact_dissipated(&self) -> f64 {
        self.friction + self.contact_guard + self.contact_numerical()
    }

    /// kinetic + internal + contact potential + contact numerical loss + dissipated + viscous
    /// + viscous lag + degradation switch − heat + friction + contact guard + velocity filter
    /// + outflow − the body force's work \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.internal
            + self.contact_work
            + self.flows.dissipated
            + self.flows.viscous
            + self.flows.viscous_lag
            + self.flows.degradation_switch
            - self.flows.heat
            + self.friction
            + self.contact_guard
            + self.flows.velocity_filter
            + self.flows.outflow_energy
            - self.body_force_work
    }

    /// Relative change of the total energy.
    pub fn energy_error(&self) -> f64 {
        let scale = if self.initial_total.abs() > 0.0 {
            self.initial_total.abs()
        } else {
            self.max_kinetic.max(f64::MIN_POSITIVE)
        };
        (self.total() - self.initial_total) / scale
    }

    /// Momentum including outflow [kg m/s].
    pub fn total_momentum(&self) -> [f64; 3] {
        [
            self.momentum[0] + self.flows.outflow_momentum[0],
            self.momentum[1] + self.flows.outflow_momentum[1],
            self.momentum[2] + self.flows.outflow_momentum[2],
        ]
    }

    /// Relative momentum change over the unconstrained components.
    pub fn momentum_error(&self) -> f64 {
        let p = self.total_momentum();
        let mut e2 = 0.0;
        for d in 0..3 {
            if self.free_axes[d] {
                // the body force's impulse is momentum given from outside
                e2 += (p[d] - self.initial_momentum[d] - self.body_force_impulse[d]).powi(2);
            }
        }
        if self.momentum_scale > 0.0 {
            e2.sqrt() / self.momentum_scale
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two equal bodies meeting head on: the net momentum is the round-off of ±m v. The
    /// error is measured against M v_max, so a drift of 1e-3 M v reads as 1e-3, not as the
    /// drift over the round-off.
    #[test]
    fn opposed_momenta_are_measured_against_mass_times_speed() {
        let (m, v) = (2.0, 100.0);
        let p0 = Partial {
            momentum: [m * v - m * v * (1.0 + f64::EPSILON), 0.0, 0.0],
            ..Partial::default()
        };
        let mut b = Balance::new(&p0, 2.0 * m, v, [true; 3]);
        assert_eq!(b.momentum_scale, 2.0 * m * v);
        b.momentum[0] = p0.momentum[0] + 1e-3 * 2.0 * m * v;
        assert!((b.momentum_error() - 1e-3).abs() < 1e-12);
        // one body moving, one at rest: the scale is its momentum
        let p1 = Partial {
            momentum: [m * v, 0.0, 0.0],
            ..Partial::default()
        };
        assert_eq!(
            Balance::new(&p1, 2.0 * m, v, [true; 3]).momentum_scale,
            m * v
        );
    }
}
