//! The quick tier of the verification cases: every registered case passes at its quick
//! resolution (known misses, listed in docs/verification.md, are held to their measured
//! value instead), and the JSON lines carry the documented keys.

use sph_verify::{RunOptions, registry, run_case};

/// Metrics that miss the tolerance at the quick resolution, with the measured value
/// they must not get worse than (10 % headroom for platform round-off in chaotic runs).
/// Each is explained in docs/verification.md. The tolerance itself is not changed. An infinite
/// bound marks a metric that yields no value at all (a drop that never swings back): the test
/// then asserts it still fails, so the entry must go once it is fixed.
const KNOWN_MISSES: &[(&str, &str, f64)] = &[
    // The SPH surge front leads Martin & Moyce by 15 % at T = 1.22 (the experiment's gate
    // opening delays it); measured 0.150 at a/20 and 0.155 at a/40.
    ("dam-break", "front_rel_error_T1.219_n20", 0.165),
    // Between a/10 and a/20 the front still moves by 9 % (2 % between a/20 and a/40).
    ("dam-break", "front_change_n10_to_n20", 0.10),
    // Bingham slot at H/8 (pair-rate viscosity): profile and plug velocity 2.2 % and 1.8 %
    // (fast) off the exact regularised solution (1.4 % and 1.2 % at H/12, 0.93 % and 0.80 %
    // at H/24). The plug edge passes (0.5 d).
    ("bingham-poiseuille", "profile_e_inf_over_plug_n8", 0.025),
    ("bingham-poiseuille", "plug_velocity_rel_n8", 0.0195),
    // The Akinci-type model's calibration (cohesion energy only) leaves its surface tension
    // about 3x too strong at R/d = 10 (virial pressure 524 Pa: 1.96).
    ("laplace", "pressure_jump_rel_error_akinci_R10d", 2.15),
    // The 3D Akinci-type drop at R/d = 6 holds 65 % over 2 sigma / R (its curvature term
    // adds to the calibrated cohesion, as in 2D) and compacts to 1.6 times the lattice's
    // number density inside R - 2h.
    ("laplace-3d", "pressure_jump_rel_error_akinci_R6d", 0.71),
    // Pairwise cohesion at h/d = 1.15 holds an elliptical drop in a metastable, solid-like
    // state: no swing back through zero at R/d = 10 (infinite: no period to measure).
    ("oscillating-drop", "period_rel_error_kondo_R10d", f64::INFINITY),
    ("oscillating-drop", "period_rel_error_akinci_R10d", f64::INFINITY),
    // Static angles at R/d = 8 from a square start, by the circle through the free-surface
    // particles: 125.6, 134.8, 133.6, 176.6, 180 deg (Kondo) and 123.3, 132.4, 166.2, 180,
    // 180 deg (Akinci) for 60, 90, 120, 150, 160 requested; contact lines pin (the cap
    // measure read 117, 122, 130, 166, 180 and 120, 128, 158, 180, 180). The pinned angles
    // move by a few degrees with round-off (the continuity sweep's reordered products moved
    // Akinci's 120 deg case from 153 to 158 deg by the cap measure) and with the density
    // schedule; the 150 deg Kondo drop barely touches the wall and may let go (30).
    ("contact-angle", "angle_error_deg_kondo_theta60_R8d", 72.0),
    ("contact-angle", "angle_error_deg_kondo_theta90_R8d", 49.0),
    ("contact-angle", "angle_error_deg_kondo_theta120_R8d", 15.0),
    ("contact-angle", "angle_error_deg_kondo_theta150_R8d", 30.0),
    ("contact-angle", "angle_error_deg_kondo_theta160_R8d", 20.0),
    ("contact-angle", "angle_error_deg_akinci_theta60_R8d", 69.5),
    ("contact-angle", "angle_error_deg_akinci_theta90_R8d", 46.5),
    ("contact-angle", "angle_error_deg_akinci_theta120_R8d", 50.5),
    ("contact-angle", "angle_error_deg_akinci_theta150_R8d", 30.0),
    ("contact-angle", "angle_error_deg_akinci_theta160_R8d", 20.0),
    // The Akinci-type drop still rings at 4.4e-3 of its surface energy after 2e4 steps, with
    // the re-initialisation skipped at rest (the default) or not: the start-up transient, not
    // the rest.
    ("cohesion-stability", "resting_ke_over_surface_energy_akinci_R8d_20000_steps", 4.8e-3),
    ("cohesion-stability", "resting_ke_over_surface_energy_akinci_R8d_20000_steps_reinit_always", 4.8e-3),
    // The energy audit does not close in the default scheme (docs/verification.md, `energy`):
    // the Kondo drop at R/d = 10 loses 43.5 (viscous) and 60.3 (inviscid) times the ellipse's
    // excess surface energy beyond its dissipation, mostly to the MLS re-initialisations; the
    // dam break at a/20 loses 4.1 % of M g a, 3.5 points of it to the gradient-corrected
    // divergence (0.56 % with the plain one).
    ("energy", "closure_over_excess_surface_energy_drop_kondo_R10d", 46.0),
    ("energy", "closure_over_excess_surface_energy_drop_kondo_inviscid_R10d", 64.0),
    ("energy", "closure_over_Mga_dam_break_n20", 0.045),
    // With the energy-conserving continuity equation (ContinuityForm::Conservative, no
    // re-initialisation) the drop's residual is 0.17 and 0.086 times that scale (0.11 % and
    // 0.06 % of the drop's whole surface energy 2 pi R sigma), the time integration's error,
    // second order in dt; the dam break's passes (0.39 %).
    ("energy", "closure_over_excess_surface_energy_drop_kondo_conservative_R10d", 0.19),
    ("energy", "closure_over_excess_surface_energy_drop_kondo_inviscid_conservative_R10d", 0.095),
];

/// Checks every result: passes, or is a known miss no worse than its recorded bound (an
/// infinite bound: still failing).
fn check(results: Vec<sph_verify::CaseResult>, known: &[(&str, &str, f64)]) {
    for r in results {
        match known.iter().find(|(c, m, _)| *c == r.case && *m == r.metric) {
            Some((_, _, bound)) if bound.is_infinite() => {
                assert!(!r.passed, "{} {} now passes: remove it from the known misses", r.case, r.metric);
            }
            Some((_, _, bound)) => assert!(
                r.value.is_finite() && r.value <= *bound,
                "{} {}: value {:e} is worse than the recorded {:e}",
                r.case,
                r.metric,
                r.value,
                bound
            ),
            None => assert!(
                r.passed,
                "{} {}: value {:e} > tolerance {:e}",
                r.case, r.metric, r.value, r.tolerance
            ),
        }
    }
}

#[test]
fn every_case_passes() {
    for case in registry() {
        let results =
            run_case(case, &RunOptions { resolution: case.quick, steps: None, ..RunOptions::default() });
        assert!(!results.is_empty(), "{} produced no result", case.name);
        check(results, KNOWN_MISSES);
    }
}

/// Stress tests that miss their bound at the quick resolution, with the measured value they
/// must not get worse than (docs/robustness.md explains each).
const STRESS_KNOWN_MISSES: &[(&str, &str, f64)] = &[];

#[test]
fn the_stress_suite_passes_at_its_quick_tier() {
    for case in sph_verify::stress_registry() {
        // The shared cases ran in `every_case_passes`.
        if sph_verify::find(case.name).is_some() {
            continue;
        }
        let results =
            run_case(case, &RunOptions { resolution: case.quick, steps: None, ..RunOptions::default() });
        assert!(!results.is_empty(), "{} produced no result", case.name);
        check(results, STRESS_KNOWN_MISSES);
    }
    assert_eq!(sph_verify::stress_registry().len(), 10);
    assert!(sph_verify::find_stress("penetration").is_some() && sph_verify::find_stress("nope").is_none());
}

#[test]
fn json_lines_have_the_documented_keys() {
    let case = sph_verify::find("lattice-sums").expect("registered");
    let r = &run_case(case, &RunOptions { resolution: None, steps: None, ..RunOptions::default() })[0];
    let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(r).unwrap()).unwrap();
    for key in
        ["case", "metric", "value", "tolerance", "passed", "particles", "steps", "wall_s", "state_hash"]
    {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
}

#[test]
fn state_hashes_repeat_run_to_run() {
    let case = sph_verify::find("momentum").expect("registered");
    let opts = RunOptions { resolution: case.quick, steps: None, ..RunOptions::default() };
    let (a, b) = (run_case(case, &opts), run_case(case, &opts));
    let h = &a[0].state_hash;
    assert_eq!(h.len(), 16);
    assert!(h.chars().all(|c| c.is_ascii_hexdigit()), "{h}");
    assert!(a.iter().chain(&b).all(|r| &r.state_hash == h), "every line of a case carries its hash");
    // A static case hashes its values: a different case, a different hash.
    let lattice = run_case(
        sph_verify::find("lattice-sums").expect("registered"),
        &RunOptions { resolution: None, steps: None, ..RunOptions::default() },
    );
    assert_ne!(&lattice[0].state_hash, h);
}

#[test]
fn a_failing_metric_is_reported_as_failed() {
    let r = sph_verify::CaseResult::compare("x", "y", 1.1, 1.0, 0.05);
    assert!(!r.passed);
    let nan = sph_verify::CaseResult::new("x", "y", f64::NAN, 1.0);
    assert!(!nan.passed);
}

#[test]
fn the_pareto_runner_writes_its_csv_and_plot_and_implicit_viscosity_wins_the_bingham_slot() {
    use sph_verify::pareto::{ParetoCase, run_schemes, write_outputs};
    use sph_verify::scheme::Scheme;
    let schemes = [Scheme::default(), Scheme { implicit_viscosity: true, ..Scheme::default() }];
    let points = run_schemes(ParetoCase::BinghamPoiseuille, true, &schemes, |_| {});
    assert_eq!(points.len(), 2 * 3);
    assert!(points.iter().all(|p| p.failure.is_none() && p.error.is_finite()));
    // Same operator, same steady state: implicit and explicit viscosity agree to 1e-3 of the
    // plug velocity at every resolution, with at least 5x fewer steps.
    let of = |label: &str| -> Vec<&sph_verify::pareto::ParetoPoint> {
        points.iter().filter(|p| p.scheme == label).collect()
    };
    for (e, i) in of("f64-c4-h1.15-periodic-explicit").iter().zip(of("f64-c4-h1.15-periodic-implicit")) {
        assert!((e.error - i.error).abs() < 1e-3, "explicit {} vs implicit {}", e.error, i.error);
        assert!(i.steps * 5 <= e.steps, "steps: explicit {} vs implicit {}", e.steps, i.steps);
    }
    assert!(points.iter().any(|p| p.pareto));
    let dir = std::env::temp_dir().join(format!("sph-verify-pareto-{}", std::process::id()));
    let written = write_outputs(&dir, &points).expect("outputs written");
    assert_eq!(written.len(), 2, "{written:?}");
    let csv = std::fs::read_to_string(&written[0]).unwrap();
    assert_eq!(csv.lines().count(), 1 + points.len());
    let png = std::fs::read(&written[1]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}

/// A runner whose standard output is closed before it writes (piped into `head`) ends with
/// status 141, as a process stopped by `SIGPIPE`, without a panic message.
#[test]
fn a_closed_standard_output_ends_the_runner_quietly() {
    // A pipe whose reading end is closed before the runner starts: every write fails.
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sph-verify"))
        .arg("--list")
        .stdout(writer)
        .output()
        .expect("the runner runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(141), "{stderr}");
}
