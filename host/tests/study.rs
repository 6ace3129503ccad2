//! `brittle study --quick`: the report has its sections and plots, and the peak-strength
//! and damage-history errors fall as the number of bins grows.

mod common;

use brittle_reports::study::run_study;

/// Asserts that `error(n)` falls from 1 to 5 to 20 bins; `what` names it in the message.
fn falls_with_bins(error: impl Fn(usize) -> f64, what: &str) {
    let (e1, e5, e20) = (error(1), error(5), error(20));
    assert!(e1 > e5 && e5 > e20, "{what}: {e1} {e5} {e20}");
}

#[test]
fn quick_study_report_and_bin_convergence() {
    let dir = common::TempDir::new("study");
    let out = dir.path();
    let samples = run_study(true, out).expect("quick study runs");
    let md = std::fs::read_to_string(out.join("accuracy.md")).unwrap();
    let sections = [
        "# Accuracy against cost",
        "References:",
        "## Recommendation",
        "| setting | peak error |",
        "### Batch against single calls, interleaved",
        "| full model (25 state slots) | batch, component-major |",
    ];
    common::assert_has_all(&md, sections, "accuracy.md");
    for p in ["basalt", "pyrex"] {
        for r in ["1e3", "1e4"] {
            let png = out.join(format!("accuracy-{p}-{r}.png"));
            assert!(
                std::fs::metadata(&png)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{png:?}"
            );
        }
    }
    // Error against the converged reference falls with the number of (logarithmic) bins.
    for p in ["basalt", "pyrex"] {
        for rate in [1e3, 1e4] {
            let sample = |n: usize| {
                samples
                    .iter()
                    .find(|s| {
                        s.preset == p
                            && s.rate == rate
                            && s.setting.label == format!("log bins={n}")
                    })
                    .unwrap()
            };
            let err = |n: usize| sample(n).peak_error;
            // So does the damage history's error, measured up to the earlier peak.
            falls_with_bins(
                |n| sample(n).damage_error,
                &format!("{p} {rate:e}: damage errors"),
            );
            falls_with_bins(err, &format!("{p} {rate:e}: peak errors"));
            assert!(
                err(20) < 0.02,
                "{p} {rate:e}: 20 bins within 2 % of the reference, got {}",
                err(20)
            );
        }
    }
}
