//! An elastic pulse crossing a bonded Pyrex/basalt interface (uniaxial strain, linear EOS,
//! damage off, no heating, no viscosity; one velocity field). With Z = ρ0 c_L,
//! c_L = sqrt((K0 + 4/3 G0)/ρ0), the transmitted and reflected stress and momentum ratios are
//! T = 2Z2/(Z1 + Z2) and R = (Z2 − Z1)/(Z1 + Z2): the momentum ratios within 5e-4 absolute
//! (Z = ρ0 C0 in place of ρ0 c_L would move them by 0.0017), the peak-stress ratios within
//! 0.005 (was 5 % relative for all four), and p_T + p_R = p_I to round-off. The case and the
//! reasons: `brittle_reports::verification::interface_waves`.

use brittle_reports::verification;

#[test]
fn transmission_and_reflection_follow_impedance_ratios() {
    verification::assert_all(&verification::interface_waves());
}
