//! Coulomb friction on an incline: a block resting on a plate under gravity tilted by 30°,
//! frictionless, sliding (μ = 0.3) and sticking (μ = 0.8 > tan 30°): its acceleration, the
//! ratio of its impulses, the friction work against μ m g cos θ times the distance slid, and
//! the energy balance with the friction and body-force work booked. The scene and every
//! tolerance's reason: `brittle_reports::verification::incline`.

#[test]
fn a_block_slides_down_an_incline_as_coulomb_says() {
    brittle_reports::verification::assert_all(&brittle_reports::verification::incline());
}
