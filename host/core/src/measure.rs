//! Measurements of a running simulation shared by the examples ([`crate::examples`]) and the
//! verification cases of the reports: the momentum and mass of a selection of particles, and
//! the zero crossings of a sampled signal.

use crate::input::Simulation;
use crate::solver::particles::Status;

/// Σ m v \[kg m/s\] and Σ m \[kg\] over the active particles selected by `pick(index)`.
pub fn momentum_and_mass(sim: &Simulation, pick: impl Fn(usize) -> bool) -> ([f64; 3], f64) {
    let p = &sim.particles;
    let (mut mom, mut mass) = ([0.0; 3], 0.0);
    for i in 0..p.len() {
        if p.status[i] == Status::Active && pick(i) {
            for (m, v) in mom.iter_mut().zip(p.v[i]) {
                *m += p.mass[i] * v;
            }
            mass += p.mass[i];
        }
    }
    (mom, mass)
}

/// Σ m v \[kg m/s\] over the active particles selected by `pick(index)`.
pub fn momentum(sim: &Simulation, pick: impl Fn(usize) -> bool) -> [f64; 3] {
    momentum_and_mass(sim, pick).0
}

/// The times at which a sampled signal changes sign, each interpolated linearly between the
/// two samples around it.
#[derive(Clone, Debug, Default)]
pub struct ZeroCrossings {
    /// The last sample (time, value).
    last: Option<(f64, f64)>,
    /// The crossings so far, in time order \[s\].
    pub times: Vec<f64>,
}

impl ZeroCrossings {
    /// Adds the sample `value` at time `t` (after the previous one).
    pub fn sample(&mut self, t: f64, value: f64) {
        if let Some((t0, v0)) = self.last {
            if value.signum() != v0.signum() {
                self.times.push(t0 + (t - t0) * v0 / (v0 - value));
            }
        }
        self.last = Some((t, value));
    }
}

#[cfg(test)]
mod tests {
    use super::ZeroCrossings;

    #[test]
    fn crossings_are_interpolated_between_samples() {
        let mut z = ZeroCrossings::default();
        // 2, −2 about t = 1.5; −2, 6 a quarter of the way from t = 2 to 3
        for (t, v) in [(0.0, 1.0), (1.0, 2.0), (2.0, -2.0), (3.0, 6.0), (4.0, 7.0)] {
            z.sample(t, v);
        }
        assert_eq!(z.times, [1.5, 2.25]);
    }
}
