//! Tests of the equations of state: reference state, inverse round trip, monotonicity, sound
//! speed as sqrt(dp/drho), the internal-energy identity du/drho = p/rho^2, and errors.

use proptest::prelude::*;
use sph_eos::{EosError, EquationOfState, Linear, Tait, gauss_legendre_internal_energy};

fn central<F: Fn(f64) -> f64>(f: F, x: f64) -> f64 {
    let e = 1e-6 * x;
    (f(x + e) - f(x - e)) / (2.0 * e)
}

#[test]
fn reference_state() {
    let t = Tait::<f64>::new(2600.0, 40.0).unwrap();
    assert_eq!(t.pressure(2600.0), 0.0);
    assert!((t.sound_speed(2600.0) - 40.0).abs() < 1e-12);
    assert!((t.stiffness() - 40.0 * 40.0 * 2600.0 / 7.0).abs() < 1e-6);
    let l = Linear::<f64>::new(1000.0, 14.0).unwrap();
    assert_eq!(l.pressure(1000.0), 0.0);
    assert_eq!(l.sound_speed(1234.0), 14.0);
    // 1 % compression under Tait gives about c0^2 rho0 * 0.01 (linearisation), slightly more.
    let p = t.pressure(2626.0);
    let lin = 40.0 * 40.0 * 26.0;
    assert!(p > lin && p < 1.04 * lin, "{p} vs {lin}");
}

#[test]
fn bad_parameters_are_named() {
    assert_eq!(Tait::<f64>::new(0.0, 1.0).unwrap_err(), EosError::ReferenceDensityNotPositive { rho0: 0.0 });
    assert_eq!(Tait::<f64>::new(1.0, -3.0).unwrap_err(), EosError::SoundSpeedNotPositive { c0: -3.0 });
    assert_eq!(
        Tait::<f64>::with_exponent(1.0, 1.0, 0.5).unwrap_err(),
        EosError::ExponentOutOfRange { gamma: 0.5 }
    );
    assert!(Linear::<f32>::new(f32::NAN, 1.0).is_err());
    let t = Tait::<f64>::new(1000.0, 10.0).unwrap();
    let err = t.density(-1.0e6).unwrap_err();
    assert!(matches!(err, EosError::PressureOutOfRange { .. }), "{err}");
    assert!(t.density(f64::NAN).is_err());
    assert!(Linear::<f64>::new(1000.0, 10.0).unwrap().density(-2.0e5).is_err());
}

proptest! {
    #[test]
    fn tait_round_trip_and_derivatives(
        rho0 in 1.0f64..1e4,
        c0 in 0.1f64..500.0,
        gamma in 1.0f64..8.0,
        ratio in 0.8f64..1.2,
    ) {
        let t = Tait::with_exponent(rho0, c0, gamma).unwrap();
        let rho = ratio * rho0;
        let p = t.pressure(rho);
        let back = t.density(p).unwrap();
        prop_assert!((back - rho).abs() <= 1e-10 * rho);
        // Monotonic: denser means higher pressure.
        prop_assert!(t.pressure(rho * 1.001) > p);
        // c^2 = dp/drho.
        let dp = central(|x| t.pressure(x), rho);
        let c = t.sound_speed(rho);
        prop_assert!((c * c - dp).abs() <= 1e-6 * dp);
        // du/drho = p / rho^2 (physics.md A.4).
        let du = central(|x| t.internal_energy(x), rho);
        let scale = (t.stiffness() / (rho * rho)) * (ratio - 1.0).abs().max(1e-3);
        prop_assert!((du - p / (rho * rho)).abs() <= 1e-5 * scale, "du {du} p/rho2 {}", p / (rho * rho));
        prop_assert!(t.internal_energy(rho) >= -1e-9 * t.stiffness() / rho0);
    }

    #[test]
    fn linear_round_trip(rho0 in 1.0f64..1e4, c0 in 0.1f64..500.0, ratio in 0.5f64..1.5) {
        let l = Linear::new(rho0, c0).unwrap();
        let rho = ratio * rho0;
        let back = l.density(l.pressure(rho)).unwrap();
        prop_assert!((back - rho).abs() <= 1e-10 * rho);
        let dp = central(|x| l.pressure(x), rho);
        prop_assert!((dp - c0 * c0).abs() <= 1e-6 * c0 * c0);
        // du/drho = p / rho^2 and u >= 0 (physics.md A.4).
        let du = central(|x| l.internal_energy(x), rho);
        let p = l.pressure(rho);
        let scale = (c0 * c0 / rho) * (ratio - 1.0).abs().max(1e-3);
        prop_assert!((du - p / (rho * rho)).abs() <= 1e-5 * scale, "du {du} p/rho2 {}", p / (rho * rho));
        prop_assert!(l.internal_energy(rho) >= 0.0);
    }

    /// The default quadrature of `int p/s^2 ds` (for equations of state without a closed
    /// form) against the Tait and linear closed forms, within 1e-12 relative (plus the closed
    /// forms' round-off) for densities within 20 % of rho0.
    #[test]
    fn default_internal_energy_matches_the_closed_forms(
        rho0 in 1.0f64..1e4,
        c0 in 0.1f64..500.0,
        ratio in 0.8f64..1.2,
    ) {
        let t = Tait::new(rho0, c0).unwrap();
        let l = Linear::new(rho0, c0).unwrap();
        let rho = ratio * rho0;
        for (quad, exact) in [
            (gauss_legendre_internal_energy(&t, rho), t.internal_energy(rho)),
            (gauss_legendre_internal_energy(&l, rho), l.internal_energy(rho)),
        ] {
            // The closed forms cancel terms of order c0^2 |x| (x = rho/rho0 - 1) down to
            // c0^2 x^2, so their own round-off is about eps c0^2 |x|.
            let round_off = 1e-15 * c0 * c0 * (ratio - 1.0).abs();
            prop_assert!((quad - exact).abs() <= 1e-12 * exact.abs() + round_off,
                "quadrature {quad} vs closed form {exact} at rho/rho0 = {ratio}");
        }
    }
}

/// An exponent a hair above 1 must give the gamma = 1 limit `B [ln(rho/rho0)/rho0 + 1/rho -
/// 1/rho0]` (here `B = c0^2 rho0`) to the physical difference (about 1e-9 relative here). Computing
/// `(rho/rho0)^(gamma-1) - 1` directly and dividing by `gamma - 1` was 1.3e-3 off.
#[test]
fn internal_energy_near_gamma_one_meets_the_logarithmic_limit() {
    let (rho0, c0, ratio) = (1.0_f64, 0.1_f64, 1.007_738_694_627_9_f64);
    let rho = ratio * rho0;
    // c0^2 [ln(1 + x) - x/(1 + x)] = c0^2 sum_{k>=2} (-1)^k (k-1)/k x^k, summed as a series
    // (the direct difference of the logarithm and the reciprocals loses about eps / x^2).
    let x = ratio - 1.0;
    let series: f64 = (2..40).map(|k| (-1f64).powi(k) * f64::from(k - 1) / f64::from(k) * x.powi(k)).sum();
    let limit = c0 * c0 * series;
    let near = Tait::with_exponent(rho0, c0, 1.0 + 1e-9).unwrap().internal_energy(rho);
    assert!((near - limit).abs() <= 1e-6 * limit, "{near} vs {limit}");
    let one = Tait::with_exponent(rho0, c0, 1.0).unwrap().internal_energy(rho);
    assert!((one - limit).abs() <= 1e-12 * limit, "{one} vs {limit}");
}

#[test]
fn f32_tait_is_usable() {
    let t = Tait::<f32>::new(1000.0, 20.0).unwrap();
    let rho = t.density(5000.0).unwrap();
    assert!((t.pressure(rho) - 5000.0).abs() < 5.0);
}
