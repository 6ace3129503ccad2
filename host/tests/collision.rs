//! Soft elastic disks in frictionless pair contact (plane strain, the disk test of Sulsky et
//! al. 1995): two equal disks head-on with MUSL and USL, and three in a row (a Newton's
//! cradle). Momentum to round-off, mass exactly, the energy balance two-sided (never a gain
//! beyond the scheme's oscillation, a loss within the contact's integration error), the
//! velocity handed over. The cases and every tolerance's reason:
//! `brittle_reports::verification::{disk_collision_musl, disk_collision_usl, three_disks}`.

use brittle_reports::verification;

#[test]
fn two_disks_exchange_momentum_with_musl() {
    verification::assert_all(&verification::disk_collision_musl());
}

#[test]
fn two_disks_conserve_mass_momentum_and_energy_with_usl() {
    verification::assert_all(&verification::disk_collision_usl());
}

#[test]
fn three_disks_in_a_row_hand_the_momentum_down() {
    verification::assert_all(&verification::three_disks());
}
