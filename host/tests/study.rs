//! `brittle study --quick`: the report has its sections and plots, and the peak-strength
//! and damage-history errors fall as the number of bins grows.

use brittle_reports::study::run_study;

#[test]
fn quick_study_report_and_bin_convergence() {
    let out = std::env::temp_dir().join(format!("brittle-study-{}", std::process::id()));
    let samples = run_study(true, &out).expect("quick study runs");
    let md = std::fs::read_to_string(out.join("accuracy.md")).unwrap();
    for section in [
        "# Accuracy against cost",
        "References:",
        "## Recommendation",
        "| setting | peak error |",
        "### Batch against single calls, interleaved",
        "| full model (25 state slots) | batch, component-major |",
    ] {
        assert!(md.contains(section), "accuracy.md lacks `{section}`");
    }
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
            let d_err = |n: usize| sample(n).damage_error;
            assert!(
                d_err(1) > d_err(5) && d_err(5) > d_err(20),
                "{p} {rate:e}: damage errors {} {} {}",
                d_err(1),
                d_err(5),
                d_err(20)
            );
            assert!(
                err(1) > err(5) && err(5) > err(20),
                "{p} {rate:e}: {} {} {}",
                err(1),
                err(5),
                err(20)
            );
            assert!(
                err(20) < 0.02,
                "{p} {rate:e}: 20 bins within 2 % of the reference, got {}",
                err(20)
            );
        }
    }
    std::fs::remove_dir_all(&out).ok();
}
