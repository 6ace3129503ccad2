//! The per-point state layout: name, unit and offset of every slot. The state holds only
//! what the material's physics switches need (MODEL_SPEC §22.2).

use crate::params::{DamageModel, Effects};

/// One slot (or a run of slots, for the per-bin wing lengths) of the state array.
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    /// Name, e.g. `temperature` or `wing_length_3`.
    pub name: String,
    /// SI unit ("-" for dimensionless).
    pub unit: &'static str,
    /// What it holds.
    pub description: &'static str,
}

/// Offsets of the named slots; `None` when the switches leave a slot out.
#[derive(Clone, Debug, PartialEq)]
pub struct StateLayout {
    /// All slots in order.
    pub slots: Vec<Slot>,
    /// θ \[K\] (heating on).
    pub temperature: Option<usize>,
    /// D [-] (damage on).
    pub damage: Option<usize>,
    /// 1 once the point has failed (irreversible), else 0 (damage on).
    pub failed: Option<usize>,
    /// 1 once D > D_c has been reached, else 0 (damage on).
    pub localized: Option<usize>,
    /// Accumulated dissipated energy per reference volume \[J/m^3\] (damage on).
    pub dissipated_energy: Option<usize>,
    /// First of the `num_bins` wing lengths \[m\] (damage on).
    pub wing_lengths: Option<usize>,
    /// Number of wing-length slots.
    pub num_bins: usize,
}

impl StateLayout {
    /// The layout for the given switches and number of bins.
    pub fn new(effects: &Effects, num_bins: usize) -> StateLayout {
        let mut slots = Vec::new();
        let mut push = |name: String, unit, description| {
            slots.push(Slot {
                name,
                unit,
                description,
            });
            slots.len() - 1
        };
        let temperature = effects
            .heating
            .then(|| push("temperature".into(), "K", "temperature theta (paper eq. 2)"));
        let damaged = effects.damage != DamageModel::Off;
        let (mut damage, mut failed, mut localized, mut dissipated, mut wings) =
            (None, None, None, None, None);
        let mut nb = 0;
        if damaged {
            damage = Some(push(
                "damage".into(),
                "-",
                "damage D = sum w_k l_k^3 (paper eq. 3)",
            ));
            failed = Some(push(
                "failed".into(),
                "-",
                "1 once the point has failed (paper eq. 9)",
            ));
            localized = Some(push(
                "localized".into(),
                "-",
                "1 once D > D_c has been reached (spec 9.1)",
            ));
            dissipated = Some(push(
                "dissipated_energy".into(),
                "J/m^3",
                "energy dissipated by damage per reference volume (spec 23.2)",
            ));
            nb = num_bins;
            for k in 0..num_bins {
                let i = push(
                    format!("wing_length_{k}"),
                    "m",
                    "wing-crack length l_k of bin k",
                );
                if k == 0 {
                    wings = Some(i);
                }
            }
        }
        StateLayout {
            slots,
            temperature,
            damage,
            failed,
            localized,
            dissipated_energy: dissipated,
            wing_lengths: wings,
            num_bins: nb,
        }
    }

    /// Number of f64 values per point.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True when the state is empty (no heating, no damage).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Offset of a slot by name.
    pub fn offset(&self, name: &str) -> Option<usize> {
        self.slots.iter().position(|s| s.name == name)
    }
}
