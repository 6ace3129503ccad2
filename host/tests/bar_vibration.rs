//! A free–free bar in uniaxial strain (one cell thick, symmetric faces on y and z) started in
//! its first mode, v(x, 0) = v0 cos(πx/L), vibrates with the analytic period T = 2L/c_L,
//! c_L = sqrt((K0 + 4/3 G0)/rho0) (elastic basalt: damage off, linear EOS, no heating).
//! Tolerance: 1e-3 (GIMP dispersion at 50 cells per bar is ~1e-4; was 1 %), and the
//! energy balance under the default solver within 1e-3.
use brittle_reports::verification;

/// Over one period with the whole velocity update taken from the grid (β = 1): the energy the
/// particles lost (kinetic + stored) and what the balance's velocity-filter book holds, both
/// relative to the initial total, and the balance's energy error.
fn loss_over_one_period(xpic: bool) -> (f64, f64, f64) {
    let solver = format!("[solver]\npic_fraction = 1.0\nxpic = {xpic}\n");
    let mut sim = verification::bar_started(&solver);
    let period = verification::bar_period(&sim);
    let e0 = sim.balance.total();
    verification::advance(&mut sim, period);
    let b = &sim.balance;
    let filter = b.flows.velocity_filter;
    (
        (e0 - (b.total() - filter)) / e0,
        filter / e0,
        b.energy_error(),
    )
}

/// PIC (β = 1) damps the resolved first mode through its grid projection; XPIC(2) removes
/// the damping of resolved modes to second order (Hammerquist & Nairn 2017): it must lose
/// less than a fifth of PIC's energy over a period, and PIC must visibly damp (> 0.1 %).
/// The velocity-filter book holds what the filter took: with it the balance closes to a
/// twentieth of PIC's loss.
#[test]
fn xpic_damps_the_resolved_mode_much_less_than_pic() {
    let (pic, pic_book, pic_error) = loss_over_one_period(false);
    let (xpic, xpic_book, xpic_error) = loss_over_one_period(true);
    eprintln!(
        "bar energy loss over one period: PIC {:.4} % (booked {:.4} %, error {:+.2e}), \
         XPIC(2) {:.4} % (booked {:.4} %, error {:+.2e})",
        100.0 * pic,
        100.0 * pic_book,
        pic_error,
        100.0 * xpic,
        100.0 * xpic_book,
        xpic_error
    );
    assert!(pic > 1e-3, "PIC loss {pic}");
    assert!(xpic.abs() < 0.2 * pic, "XPIC loss {xpic} vs PIC {pic}");
    for (error, loss) in [(pic_error, pic), (xpic_error, xpic)] {
        assert!(
            error.abs() < 0.05 * pic,
            "with the filter booked the balance closes: error {error:e}, loss {loss:e}"
        );
    }
}

/// The first-mode period within 1e-3 of 2L/c_L, its phase, and the energy balance under the
/// default solver (`brittle_reports::verification::free_bar`, with every tolerance's reason).
#[test]
fn first_mode_period_phase_and_energy() {
    verification::assert_all(&verification::free_bar());
}
