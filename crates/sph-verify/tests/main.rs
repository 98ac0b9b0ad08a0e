//! The quick tier of the verification cases: every registered case passes at its default
//! resolution, and the JSON lines carry the documented keys.

use sph_verify::{RunOptions, registry, run_case};

#[test]
fn every_case_passes() {
    let options = RunOptions { resolution: None };
    for case in registry() {
        let results = run_case(case, &options);
        assert!(!results.is_empty(), "{} produced no result", case.name);
        for r in results {
            assert!(r.passed, "{} {}: value {:e} > tolerance {:e}", r.case, r.metric, r.value, r.tolerance);
        }
    }
}

#[test]
fn json_lines_have_the_documented_keys() {
    let case = sph_verify::find("lattice-sums").expect("registered");
    let r = &run_case(case, &RunOptions { resolution: None })[0];
    let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(r).unwrap()).unwrap();
    for key in ["case", "metric", "value", "tolerance", "passed", "particles", "steps", "wall_s"] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
}

#[test]
fn a_failing_metric_is_reported_as_failed() {
    let r = sph_verify::CaseResult::compare("x", "y", 1.1, 1.0, 0.05);
    assert!(!r.passed);
    let nan = sph_verify::CaseResult::new("x", "y", f64::NAN, 1.0);
    assert!(!nan.passed);
}
