//! Kernel properties (physics.md §A.1, §B.1): normalisation, positivity, compact support,
//! odd gradient, radial derivative, and the lattice sums at h/d = 1.15.

use proptest::prelude::*;
use sph_core::testing::tol;
use sph_core::{D2, D3, Real, Space, Vector, for_each_space, real};
use sph_kernels::{CubicSpline, Kernel, WendlandC2, WendlandC4, lattice_sums, radial_integral};

fn check_normalisation<S: Space, K: Kernel<S>>(k: &K, name: &str) {
    let integral = radial_integral::<S, K>(k);
    let t = tol::<S>(1e-10, 1e-5);
    assert!((integral - 1.0).abs() < t, "{name} {}: integral {integral}", S::NAME);
}

fn normalisation<S: Space>() {
    for h in [1e-3, 0.37, 2.0] {
        check_normalisation::<S, _>(&WendlandC2::<S>::new(real::<S>(h)).unwrap(), "C2");
        check_normalisation::<S, _>(&WendlandC4::<S>::new(real::<S>(h)).unwrap(), "C4");
        check_normalisation::<S, _>(&CubicSpline::<S>::new(real::<S>(h)).unwrap(), "cubic");
    }
}
for_each_space!(normalisation);

/// dW/dr against a central finite difference, relative 1e-6 (f64).
fn check_derivative<S: Space, K: Kernel<S>>(k: &K) {
    let h = k.smoothing_length().to_f64();
    for step in 1..40 {
        let r = 0.05 * h * step as f64;
        if (r - h).abs() < 1e-3 * h || r >= 2.0 * h * 0.999 {
            continue; // the cubic spline's second derivative jumps at q = 1
        }
        let e = 1e-6 * h;
        let fd = (k.w(real::<S>(r + e)).to_f64() - k.w(real::<S>(r - e)).to_f64()) / (2.0 * e);
        let an = k.dw_dr(real::<S>(r)).to_f64();
        let scale = an.abs().max(1e-3 * k.w(real::<S>(0.0)).to_f64() / h);
        assert!((fd - an).abs() <= 1e-6 * scale, "{}: r/h = {} fd {fd} analytic {an}", S::NAME, r / h);
        // grad_factor is (1/r) dW/dr.
        let gf = k.grad_factor(real::<S>(r)).to_f64() * r;
        assert!((gf - an).abs() <= 1e-12 * an.abs().max(1.0 / h.powi(4)), "grad factor at r/h {}", r / h);
    }
}

#[test]
fn radial_derivative_matches_finite_difference() {
    for h in [0.01, 1.0] {
        check_derivative::<D2<f64>, _>(&WendlandC2::new(h).unwrap());
        check_derivative::<D3<f64>, _>(&WendlandC2::new(h).unwrap());
        check_derivative::<D2<f64>, _>(&WendlandC4::new(h).unwrap());
        check_derivative::<D3<f64>, _>(&WendlandC4::new(h).unwrap());
        check_derivative::<D2<f64>, _>(&CubicSpline::new(h).unwrap());
        check_derivative::<D3<f64>, _>(&CubicSpline::new(h).unwrap());
    }
}

/// dW/dq vanishes at q = 0 and at the support edge; W(2h) = 0.
fn edges<S: Space>() {
    let h = real::<S>(0.5);
    let two_h = real::<S>(1.0);
    let c2 = WendlandC2::<S>::new(h).unwrap();
    let c4 = WendlandC4::<S>::new(h).unwrap();
    let cs = CubicSpline::<S>::new(h).unwrap();
    for (w0, dw0, w2, dw2) in [
        (c2.w(S::Real::ZERO), c2.dw_dr(S::Real::ZERO), c2.w(two_h), c2.dw_dr(two_h)),
        (c4.w(S::Real::ZERO), c4.dw_dr(S::Real::ZERO), c4.w(two_h), c4.dw_dr(two_h)),
        (cs.w(S::Real::ZERO), cs.dw_dr(S::Real::ZERO), cs.w(two_h), cs.dw_dr(two_h)),
    ] {
        assert!(w0 > S::Real::ZERO);
        assert_eq!(dw0, S::Real::ZERO);
        assert_eq!(w2, S::Real::ZERO);
        assert_eq!(dw2, S::Real::ZERO);
    }
    assert_eq!(c2.grad_w(S::Vector::ZERO), S::Vector::ZERO);
}
for_each_space!(edges);

#[test]
fn invalid_smoothing_length_is_rejected() {
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = WendlandC2::<D2<f64>>::new(h).unwrap_err();
        assert!(err.to_string().contains("smoothing length"), "{err}");
        assert!(WendlandC4::<D3<f32>>::new(h as f32).is_err());
        assert!(CubicSpline::<D3<f64>>::new(h).is_err());
    }
}

/// Plain density sum, gradient consistency and Morris Laplacian at h/d = 1.15 (physics.md
/// §A.1), to 1e-4 (the table's rounding).
#[test]
fn lattice_sums_at_paper_ratio() {
    let d = 1.0e-3;
    let h = 1.15 * d;
    let cases: [(&str, LatticeRow); 4] = [
        ("C2 2D", row::<D2<f64>, _>(&WendlandC2::new(h).unwrap(), d)),
        ("C2 3D", row::<D3<f64>, _>(&WendlandC2::new(h).unwrap(), d)),
        ("C4 2D", row::<D2<f64>, _>(&WendlandC4::new(h).unwrap(), d)),
        ("C4 3D", row::<D3<f64>, _>(&WendlandC4::new(h).unwrap(), d)),
    ];
    let expected = [
        (1.0226, 0.9679, 1.9358, 21),
        (1.0213, 0.9941, 1.9882, 57),
        (1.0167, 0.9667, 1.9334, 21),
        (1.0183, 0.9696, 1.9391, 57),
    ];
    for ((name, got), (rho, grad, lap, n)) in cases.iter().zip(expected) {
        assert!((got.0 - rho).abs() < 1e-4, "{name}: density sum {}", got.0);
        assert!((got.1 - grad).abs() < 1e-4, "{name}: gradient consistency {}", got.1);
        assert!((got.2 - lap).abs() < 1e-4, "{name}: Morris Laplacian {}", got.2);
        assert_eq!(got.3, n, "{name}: neighbors");
    }
}

type LatticeRow = (f64, f64, f64, usize);

fn row<S: Space, K: Kernel<S>>(k: &K, d: f64) -> LatticeRow {
    let s = lattice_sums::<S, K>(k, real::<S>(d));
    (s.density_sum.to_f64(), s.gradient_consistency.to_f64(), s.morris_laplacian_y2.to_f64(), s.neighbors)
}

fn vec_from<S: Space>(c: [f64; 3]) -> S::Vector {
    S::Vector::from_components(c.map(real::<S>))
}

fn property_checks<S: Space, K: Kernel<S>>(k: &K, c: [f64; 3]) -> Result<(), TestCaseError> {
    let x = vec_from::<S>(c);
    let r = x.length();
    let w = k.w(r);
    prop_assert!(w >= S::Real::ZERO && w.is_finite());
    if r >= k.support_radius() {
        prop_assert_eq!(w, S::Real::ZERO);
        prop_assert_eq!(k.grad_w(x), S::Vector::ZERO);
    }
    // Odd gradient: grad W(-x) = -grad W(x), exactly.
    prop_assert_eq!(k.grad_w(-x), -k.grad_w(x));
    // The gradient points inwards (W decreases with r).
    prop_assert!(k.grad_w(x).dot(x) <= S::Real::ZERO);
    Ok(())
}

/// `c` is in units of h, so samples cover the inside and the outside of the support.
fn all_kernels<S: Space>(h: f64, c: [f64; 3]) -> Result<(), TestCaseError> {
    let c = c.map(|v| v * h);
    property_checks::<S, _>(&WendlandC2::<S>::new(real::<S>(h)).unwrap(), c)?;
    property_checks::<S, _>(&WendlandC4::<S>::new(real::<S>(h)).unwrap(), c)?;
    property_checks::<S, _>(&CubicSpline::<S>::new(real::<S>(h)).unwrap(), c)
}

proptest! {
    #[test]
    fn positivity_support_symmetry(
        h in 1e-3f64..10.0,
        c in prop::array::uniform3(-3.0f64..3.0),
    ) {
        all_kernels::<D2<f64>>(h, c)?;
        all_kernels::<D3<f64>>(h, c)?;
        all_kernels::<D2<f32>>(h, c)?;
        all_kernels::<D3<f32>>(h, c)?;
    }
}
