//! Coverage at a small R (docs/validation.md, "Coverage"): over R seeds,
//! the 95 % intervals of every estimator hold the exact value of the
//! analytic cases at least as often as R allows (0.95 − 3 binomial
//! standard errors), and the 68.27 % intervals neither much less nor
//! much more often (an inflated σ is an error bar that lies too).

use radsense::bench::coverage::case_coverage;
use radsense::estimator::Strategies;
use radsense::validate::load_cases;
use std::path::Path;

#[test]
fn intervals_cover_the_exact_values_as_often_as_they_say() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = load_cases(root).expect("cases");
    let runs = 100;
    for (name, scale) in [
        ("parallel_squares", 0.005),
        ("disk_probe", 0.005),
        ("furnace_05", 0.01),
        // Spectral: the channels of two bands (the rows `radsense run`
        // gives, not band 0's grey values).
        ("spectral_furnace", 0.01),
    ] {
        let case = cases.iter().find(|c| c.name == name).expect("case");
        for s in [Strategies::Bdpt, Strategies::Path, Strategies::Light] {
            let c = case_coverage(root, case, s, runs, scale).expect("runs");
            let m = c.intervals as f64;
            let (p68, _) = c.fraction(0);
            let (p95, _) = c.fraction(1);
            let b68 = 3.0 * (0.6827 * 0.3173 / m).sqrt();
            let b95 = 3.0 * (0.95 * 0.05 / m).sqrt();
            println!(
                "{name} {}: {m} intervals, 68 %: {p68:.3}, 95 %: {p95:.3}, flagged {}",
                s.name(),
                c.flagged
            );
            assert!(
                p95 >= 0.95 - b95,
                "{name} {}: 95 % coverage {p95:.3} over {m}",
                s.name()
            );
            assert!(
                (p68 - 0.6827).abs() <= b68,
                "{name} {}: 68 % coverage {p68:.3} over {m}",
                s.name()
            );
        }
    }
}
