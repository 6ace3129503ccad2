//! Per-point flaw realisations (EXTENSIONS_SPEC §E2.3): initialising a sampled state and the
//! update's check that the point has been sampled.
#![forbid(unsafe_code)]

use super::report::{err, first_where, UpdateError, UpdateErrorKind};
use super::Material;
use crate::numfmt::plain;
use crate::sampling::{det_exp, det_ln, poisson, SplitMix64};

impl Material {
    /// Writes the initial state of a point of volume `volume` \[m^3\] with its own flaw
    /// realisation drawn from `seed` (EXTENSIONS_SPEC §E2.3): as [`Material::init_state`],
    /// and per bin n_k ~ Poisson(w_k V) from the stream [`SplitMix64::new`]`(seed)`, bin 0
    /// (the largest flaws) first, stored as w'_k = n_k/V with the cap
    /// max(0, (V/n_k)^{1/3} − s_k) of (8.7) (0 for an empty bin, which never grows). The
    /// sizes s_k stay the material's (step 5 simplified: a bin's size spread is a factor
    /// (s_max/s_min)^{1/N_b} at most, 1.41 for basalt's 20 log bins). A flaw that does not
    /// fit in its share of the volume (s_k ≥ (V/n_k)^{1/3}) gets the cap 0 and never grows:
    /// the truncation at h of step 6. The same seed and volume give the same state, bit for
    /// bit, on every platform (module docs of [`crate::sampling`]). Use
    /// [`crate::sampling::point_seed`] to derive a point's seed from a global seed and a
    /// persistent point id.
    ///
    /// Errors (state untouched): a wrong state length, `volume` not finite and > 0, or
    /// `flaw_sampling` off (the state has no realisation to hold).
    pub fn init_state_sampled(
        &self,
        state: &mut [f64],
        volume: f64,
        seed: u64,
    ) -> Result<(), UpdateError> {
        let (Some(i_v), Some(i_w), Some(i_c)) = (
            self.layout.flaw_volume,
            self.layout.flaw_densities,
            self.layout.wing_caps,
        ) else {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                "a sampled state needs flaw_sampling = 1 and damage on (damage_model 1 or 2)"
                    .to_string(),
            ));
        };
        if !(volume.is_finite() && volume > 0.0) {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                format!("volume must be finite and > 0 m^3, got {}", plain(volume)),
            ));
        }
        self.init_state(state)?;
        let mut rng = SplitMix64::new(seed);
        let nb = self.layout.num_bins;
        for (k, bin) in self.bins.iter().enumerate().take(nb) {
            // E2.3 step 3: λ_k = w_k V, n_k ~ Poisson(λ_k); step 4: w'_k = n_k/V.
            let n = poisson(bin.density * volume, &mut rng);
            let w = n / volume;
            // (8.7) with w'_k, its cube root in the platform-independent ln/exp.
            let cap = if n > 0.0 && bin.size > 0.0 {
                (det_exp(det_ln(volume / n) / 3.0) - bin.size).max(0.0)
            } else {
                0.0
            };
            state[i_w + k] = w;
            state[i_c + k] = cap;
        }
        state[i_v] = volume;
        Ok(())
    }

    /// With flaw sampling on: the point has been sampled (flaw_volume > 0) and its densities
    /// and caps are >= 0.
    pub(super) fn check_sampled(&self, state: &[f64]) -> Result<(), UpdateError> {
        let lay = &self.layout;
        let (i_v, i_w, i_c, nb) = (
            lay.flaw_volume.unwrap_or(0),
            lay.flaw_densities.unwrap_or(0),
            lay.wing_caps.unwrap_or(0),
            lay.num_bins,
        );
        if state[i_v] <= 0.0 {
            return Err(err(
                UpdateErrorKind::InvalidArgument,
                format!(
                    "flaw_sampling = 1 but the point has no flaw realisation (flaw_volume = {}): initialise it with Material::init_state_sampled or tr_init_state_sampled",
                    plain(state[i_v])
                ),
            ));
        }
        // The caps follow the densities (layout), so one contiguous scan covers both.
        debug_assert_eq!(i_c, i_w + nb);
        if let Some(k) = first_where(&state[i_w..i_c + nb], |v| v < 0.0) {
            return Err(err(
                UpdateErrorKind::NonPhysical,
                format!(
                    "state slot `{}` must be >= 0, got {}",
                    lay.slots[i_w + k].name,
                    plain(state[i_w + k])
                ),
            ));
        }
        Ok(())
    }
}
