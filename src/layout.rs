//! The per-point state layout: name, unit and offset of every slot. The state holds only
//! what the material's physics switches need (MODEL_SPEC §22.2).
#![forbid(unsafe_code)]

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
    /// First of the granular-flow slots (granular flow on): b̄_e (6, Voigt 11, 22, 33, 12,
    /// 13, 23), J_GP, γ_GP (EXTENSIONS_SPEC E1.9, E1.13).
    pub granular: Option<usize>,
    /// The point's volume V \[m^3\] of its flaw realisation, 0 until it is sampled
    /// (flaw sampling on, EXTENSIONS_SPEC §E2.3).
    pub flaw_volume: Option<usize>,
    /// First of the `num_bins` sampled bin densities w'_k = n_k/V \[1/m^3\] (flaw sampling on).
    pub flaw_densities: Option<usize>,
    /// First of the `num_bins` wing-length caps max(0, w'_k^{-1/3} − s_k) \[m\] of the
    /// sampled bins (MODEL_SPEC (8.7) with w'_k; 0 for an empty bin; flaw sampling on).
    pub wing_caps: Option<usize>,
}

/// The granular-flow slots (EXTENSIONS_SPEC E1.9, E1.13), after the wing lengths.
const GRANULAR_SLOT_TABLE: [(&str, &str, &str); 8] = [
    ("granular_bbar_11", "-", "elastic isochoric left Cauchy-Green tensor b_e of the granular flow, 11 (EXTENSIONS_SPEC E1.13)"),
    ("granular_bbar_22", "-", "b_e, 22"),
    ("granular_bbar_33", "-", "b_e, 33"),
    ("granular_bbar_12", "-", "b_e, 12"),
    ("granular_bbar_13", "-", "b_e, 13"),
    ("granular_bbar_23", "-", "b_e, 23"),
    ("granular_volume_ratio", "-", "granular volume ratio J_GP >= 1 from dilatancy and pore compaction (EXTENSIONS_SPEC E1.6, E1.8)"),
    ("granular_shear_strain", "-", "accumulated granular shear strain gamma_GP (EXTENSIONS_SPEC E1.6)"),
];

/// The state-slot table: every slot once, in state order, with its unit, description and
/// whether heating (else damage) brings it; the last row is one slot per flaw bin
/// (`wing_length_0`, `wing_length_1`, ...).
const SLOTS: [(&str, &str, &str, bool); 6] = [
    ("temperature", "K", "temperature theta (paper eq. 2)", true),
    (
        "damage",
        "-",
        "damage D = sum w_k l_k^3 (paper eq. 3)",
        false,
    ),
    (
        "failed",
        "-",
        "1 once the point has failed (paper eq. 9)",
        false,
    ),
    (
        "localized",
        "-",
        "1 once D > D_c has been reached (spec 9.1)",
        false,
    ),
    (
        "dissipated_energy",
        "J/m^3",
        "energy dissipated by damage (and granular flow, when on) per reference volume (spec 23.2, EXTENSIONS_SPEC E1.12)",
        false,
    ),
    ("wing_length", "m", "wing-crack length l_k of bin k", false),
];

impl StateLayout {
    /// The layout for the given switches and number of bins.
    pub fn new(effects: &Effects, num_bins: usize) -> StateLayout {
        let damaged = effects.damage != DamageModel::Off;
        let nb = if damaged { num_bins } else { 0 };
        let mut slots = Vec::new();
        let mut first = [None; SLOTS.len()];
        for (k, &(name, unit, description, heating)) in SLOTS.iter().enumerate() {
            if !(if heating { effects.heating } else { damaged }) {
                continue;
            }
            let per_bin = k == SLOTS.len() - 1;
            for b in 0..if per_bin { nb } else { 1 } {
                first[k].get_or_insert(slots.len());
                slots.push(Slot {
                    name: if per_bin {
                        format!("{name}_{b}")
                    } else {
                        name.to_string()
                    },
                    unit,
                    description,
                });
            }
        }
        let [temperature, damage, failed, localized, dissipated_energy, wing_lengths] = first;
        let granular = (damaged && effects.granular).then(|| {
            let at = slots.len();
            slots.extend(
                GRANULAR_SLOT_TABLE
                    .iter()
                    .map(|&(name, unit, description)| Slot {
                        name: name.to_string(),
                        unit,
                        description,
                    }),
            );
            at
        });
        // Flaw sampling (EXTENSIONS_SPEC §E2.3 step 8): the realisation, after every other
        // slot of the damage model.
        let (mut flaw_volume, mut flaw_densities, mut wing_caps) = (None, None, None);
        if damaged && effects.flaw_sampling {
            flaw_volume = Some(slots.len());
            slots.push(Slot {
                name: "flaw_volume".to_string(),
                unit: "m^3",
                description: "volume V of the point's flaw realisation; 0 = not yet sampled",
            });
            for (first, name, unit, description) in [
                (
                    &mut flaw_densities,
                    "flaw_density",
                    "1/m^3",
                    "sampled density w'_k = n_k/V of bin k (E2.3)",
                ),
                (
                    &mut wing_caps,
                    "wing_cap",
                    "m",
                    "wing-length cap max(0, w'_k^(-1/3) - s_k) of bin k (spec 8.7)",
                ),
            ] {
                *first = Some(slots.len());
                for b in 0..nb {
                    slots.push(Slot {
                        name: format!("{name}_{b}"),
                        unit,
                        description,
                    });
                }
            }
        }
        StateLayout {
            slots,
            temperature,
            damage,
            failed,
            localized,
            dissipated_energy,
            wing_lengths,
            num_bins: nb,
            granular,
            flaw_volume,
            flaw_densities,
            wing_caps,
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
