//! Tests of the equations of state: reference state, inverse round trip, monotonicity, sound
//! speed as sqrt(dp/drho), the internal-energy identity du/drho = p/rho^2, and errors.

use proptest::prelude::*;
use sph_eos::{EosError, EquationOfState, Linear, Tait};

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
    }
}

/// An exponent a hair above 1 must give the gamma = 1 limit `B [ln(rho/rho0)/rho0 + 1/rho -
/// 1/rho0]` to the physical difference (about 1e-9 relative here). Computing
/// `(rho/rho0)^(gamma-1) - 1` directly and dividing by `gamma - 1` was 1.3e-3 off.
#[test]
fn internal_energy_near_gamma_one_meets_the_logarithmic_limit() {
    let (rho0, c0, ratio) = (1.0_f64, 0.1_f64, 1.007_738_694_627_9_f64);
    let rho = ratio * rho0;
    let limit = c0 * c0 * rho0 * (ratio.ln() / rho0 + rho.recip() - rho0.recip());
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
