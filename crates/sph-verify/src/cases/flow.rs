//! Helpers shared by the time-stepping cases.

use crate::CaseResult;

/// A result that records a case which could not run (build or step error): always failing.
pub(crate) fn failure(case: &str, what: &str, err: &dyn std::error::Error) -> Vec<CaseResult> {
    vec![CaseResult::new(case, &format!("{what} failed: {err}"), f64::INFINITY, 0.0)]
}

/// Sets particles and steps on every result.
pub(crate) fn stamp(mut results: Vec<CaseResult>, particles: usize, steps: u64) -> Vec<CaseResult> {
    for r in &mut results {
        r.particles = particles;
        r.steps = steps as usize;
    }
    results
}

/// Least-squares slope of `y` against `x`.
pub(crate) fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
