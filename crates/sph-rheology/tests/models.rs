//! Every model against its formula over gdot = 1e-6..1e6 1/s, its limits, and positivity.

use proptest::prelude::*;
use sph_rheology::{
    BiViscosity, BinghamPapanastasiou, CarreauYasuda, Cross, CrossMapping, HerschelBulkley, Newtonian,
    PowerLaw, Rheology, RheologyError,
};

fn shear_rates() -> impl Iterator<Item = f64> {
    (-6..=6).flat_map(|e| [1.0, 3.0].map(|m| m * 10f64.powi(e)))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn newtonian_is_constant_and_flagged() {
    let n = Newtonian::new(1e-3).unwrap();
    const { assert!(<Newtonian<f64> as Rheology<f64>>::CONSTANT) };
    const { assert!(!<Cross<f64> as Rheology<f64>>::CONSTANT) };
    assert!(shear_rates().all(|g| n.viscosity(g) == 1e-3));
    assert_eq!(Newtonian::new(-1.0).unwrap_err(), RheologyError::NotPositive { what: "eta", value: -1.0 });
}

#[test]
fn cross_matches_its_formula_and_limits() {
    let (eta0, eta_inf, k, m) = (100.0, 0.1, 5.0, 0.7);
    let c = Cross::new(eta0, eta_inf, k, m).unwrap();
    for g in shear_rates() {
        let expect = eta_inf + (eta0 - eta_inf) / (1.0 + (k * g).powf(m));
        assert!(close(c.viscosity(g), expect, 1e-14), "gdot {g}");
    }
    assert_eq!(c.viscosity(0.0), eta0);
    // (eta0 - eta_inf) / (K gdot)^m = 1.2e-7 Pa s at gdot = 1e12.
    assert!(close(c.viscosity(1e12), eta_inf, 2e-6));
    assert_eq!(c.max_viscosity(), eta0);
    assert!(matches!(Cross::new(1.0, 2.0, 1.0, 1.0), Err(RheologyError::Order { .. })));
}

#[test]
fn bingham_cross_stress_tends_to_tau_plus_eta_gdot() {
    // The paper's slag: eta_B = 0.1 Pa s, tau_B = 20 Pa, eta0 = 1000 eta_B, matched K.
    let (eta_b, tau_b) = (0.1, 20.0);
    let c = Cross::bingham(eta_b, tau_b).unwrap();
    assert_eq!((c.eta0(), c.eta_inf()), (100.0, 0.1));
    assert!(close(c.k(), (100.0 - 0.1) / 20.0, 1e-15));
    // Stress eta gdot -> tau_B + eta_B gdot once K gdot >> 1 (error (eta0 - eta_B)/(K gdot) eta).
    for g in [1e2, 1e3, 1e4, 1e5, 1e6] {
        let stress = c.viscosity(g) * g;
        let bingham = tau_b + eta_b * g;
        let kg = c.k() * g;
        assert!(
            (stress - bingham).abs() <= tau_b / kg * 1.01 + 1e-9 * bingham,
            "gdot {g}: {stress} vs {bingham}"
        );
    }
    // At rest: eta0.
    assert_eq!(c.viscosity(0.0), 100.0);
    // tau_B = 0 is Newtonian eta_B.
    let n = Cross::bingham(eta_b, 0.0).unwrap();
    assert!(shear_rates().all(|g| n.viscosity(g) == eta_b));
    // The paper's literal K = eta_B / tau_B.
    let lit = Cross::bingham_with(eta_b, tau_b, 1000.0, CrossMapping::PaperLiteral).unwrap();
    assert!(close(lit.k(), eta_b / tau_b, 1e-15));
}

#[test]
fn papanastasiou_herschel_bulkley_biviscosity() {
    let (eta_b, tau_b, m) = (1.0, 25.0, 40.0);
    let p = BinghamPapanastasiou::new(eta_b, tau_b, m).unwrap();
    for g in shear_rates() {
        let expect = eta_b + tau_b * (1.0 - (-m * g).exp()) / g;
        assert!(close(p.viscosity(g), expect, 1e-9), "gdot {g}: {} vs {expect}", p.viscosity(g));
    }
    assert!(close(p.viscosity(0.0), eta_b + m * tau_b, 1e-15));
    assert_eq!(p.max_viscosity(), eta_b + m * tau_b);

    let hb = HerschelBulkley::new(2.0, 0.5, 10.0, 100.0, 500.0).unwrap();
    for g in shear_rates() {
        let raw = 2.0 * g.powf(-0.5) + 10.0 * (1.0 - (-100.0 * g).exp()) / g;
        assert!(close(hb.viscosity(g), raw.min(500.0), 1e-9), "gdot {g}");
    }
    assert_eq!(hb.viscosity(0.0), 500.0);

    let bv = BiViscosity::new(1000.0, 1.0, 25.0).unwrap();
    let switch = 25.0 / 999.0;
    assert_eq!(bv.viscosity(0.5 * switch), 1000.0);
    assert!(close(bv.viscosity(10.0), 1.0 + 2.5, 1e-15));
    assert!(close(bv.viscosity(switch * 1.000001), 1000.0, 1e-5), "continuous at the switch");
}

#[test]
fn power_law_and_carreau() {
    let pl = PowerLaw::new(0.5, 0.5, 1e-3, 1e3).unwrap();
    for g in shear_rates() {
        let expect = (0.5 * g.powf(-0.5)).clamp(1e-3, 1e3);
        assert!(close(pl.viscosity(g), expect, 1e-14), "gdot {g}");
    }
    assert_eq!(pl.viscosity(0.0), 1e3);
    let cy = CarreauYasuda::new(10.0, 0.01, 2.0, 0.4, 2.0).unwrap();
    for g in shear_rates() {
        let expect = 0.01 + (10.0 - 0.01) * (1.0 + (2.0 * g).powi(2)).powf(-0.3);
        assert!(close(cy.viscosity(g), expect, 1e-12), "gdot {g}");
    }
    assert_eq!(cy.viscosity(0.0), 10.0);
    assert!(matches!(PowerLaw::new(1.0, 1.0, 2.0, 1.0), Err(RheologyError::Order { .. })));
}

/// A model as (viscosity, max viscosity) at a shear rate.
type Model = Box<dyn Fn(f64) -> (f64, f64)>;

proptest! {
    /// Every model: positive, finite, and within (0, max_viscosity] for any finite gdot >= 0.
    #[test]
    fn viscosity_is_positive_finite_and_bounded(g in 0.0f64..1e9, tau in 0.0f64..200.0) {
        let models: Vec<Model> = vec![
            Box::new(move |g| { let m = Cross::bingham(0.1, tau).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
            Box::new(move |g| { let m = BinghamPapanastasiou::new(0.1, tau, 1e3).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
            Box::new(move |g| { let m = HerschelBulkley::new(1.0, 0.4, tau, 1e3, 1e4).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
            Box::new(move |g| { let m = BiViscosity::new(100.0, 0.1, tau).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
            Box::new(|g| { let m = PowerLaw::new(1.0, 1.5, 1e-3, 1e3).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
            Box::new(|g| { let m = CarreauYasuda::new(10.0, 0.0, 1.0, 0.3, 2.0).unwrap(); (m.viscosity(g), m.max_viscosity()) }),
        ];
        for f in &models {
            let (eta, max) = f(g);
            prop_assert!(eta.is_finite() && eta > 0.0 && eta <= max * (1.0 + 1e-12), "eta {} max {}", eta, max);
        }
    }
}
