//! The modified capillary number of a packed bed and the Ohgusu et al. (1992) static-holdup
//! correlation (physics.md §A.7).

/// `Cp*_m = rho g (phi eps D_p)^2 / (|sigma cos theta| (1 - eps)^2)` (dimensionless): liquid
/// density `rho` (kg/m^3), gravity `g` (m/s^2), piece sphericity `phi` (0..1], bed void
/// fraction `eps` (0..1), piece equivalent diameter `d_p` (m), surface tension `sigma` (N/m) and
/// liquid/solid contact angle `theta_deg` (degrees). Infinite at theta = 90 deg.
/// Example (physics.md): phi 0.7, eps 0.45, D_p 24 mm, theta 120 deg, slag (2600 kg/m^3,
/// 0.5 N/m): 19.3.
pub fn modified_capillary_number(
    rho: f64,
    g: f64,
    phi: f64,
    eps: f64,
    d_p: f64,
    sigma: f64,
    theta_deg: f64,
) -> f64 {
    let num = rho * g * (phi * eps * d_p).powi(2);
    num / ((sigma * theta_deg.to_radians().cos()).abs() * (1.0 - eps).powi(2))
}

/// Static holdup (m^3/m^3) of the Ohgusu et al. (1992) correlation for non-wetting liquids,
/// `h_s = 9.96 (Cp*_m)^(-1.38)`. Example: Cp*_m = 19.3 gives 0.168.
pub fn ohgusu_static_holdup(cp: f64) -> f64 {
    9.96 * cp.powf(-1.38)
}
