//! Symmetric plate impacts in uniaxial strain: Pyrex flyers at 1000 and 2000 m/s on a Pyrex
//! target (Mie–Grüneisen EOS, heating on, damage off, shear modulus made negligible so that
//! the normal stress is the pressure of the hydrodynamic Hugoniot; one velocity field, the
//! Riemann problem of a velocity jump). The shock front is located by interpolation where
//! the particle velocity crosses u_p/2 at nine snapshots and its speed fitted by least
//! squares: U_s = C0 + S u_p within 1 %, the slope dU_s/du_p between the two speeds = S within
//! 5 %, u_p = V/2, P = ρ0 U_s u_p on the Hugoniot, η = u_p/U_s, the Hugoniot temperature
//! θ_H = θ0 + (½u_p² − e_c(η_H))/c_v, and the viscous work never negative. The case and
//! every tolerance's reason: `brittle_reports::verification::plate_impact`.

use brittle_reports::verification;

#[test]
fn shock_speed_slope_and_temperature_follow_the_hugoniot() {
    verification::assert_all(&verification::plate_impact());
}
