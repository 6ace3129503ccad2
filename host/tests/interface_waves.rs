//! An elastic pulse crossing a bonded Pyrex/basalt interface (uniaxial strain, linear EOS,
//! damage off, no heating, no viscosity; one velocity field). With Z = ρ0 c_L,
//! c_L = sqrt((K0 + 4/3 G0)/ρ0), the transmitted and reflected stress and momentum ratios are
//! T = 2Z2/(Z1 + Z2) and R = (Z2 − Z1)/(Z1 + Z2), each within 0.005 absolute (the bar speed
//! C0 in place of c_L would move them by about 0.01), and p_T + p_R = p_I to round-off. The
//! case and the reasons: `brittle_reports::verification::interface_waves`.

use brittle_reports::verification;

#[test]
fn transmission_and_reflection_follow_impedance_ratios() {
    verification::assert_all(&verification::interface_waves());
}
