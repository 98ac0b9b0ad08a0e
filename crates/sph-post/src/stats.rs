//! Small statistics: log-binned histograms, a fit through the origin, convex-hull area.

use crate::error::{PostError, positive};

/// One histogram bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bin {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Number of values in `[lo, hi)`.
    pub count: usize,
    /// Sum of those values.
    pub sum: f64,
}

/// Histogram of `values` on `bins` logarithmically spaced bins from `lo` to `hi` (both > 0;
/// the paper's Fig. 8 droplet volumes); values outside `[lo, hi)` are not counted.
///
/// Errors: [`PostError::NotPositive`] (`lo`, `hi`, or `hi <= lo`), [`PostError::NoBins`].
pub fn log_histogram(values: &[f64], lo: f64, hi: f64, bins: usize) -> Result<Vec<Bin>, PostError> {
    positive("histogram lower edge", lo)?;
    positive("histogram upper edge", hi)?;
    positive("histogram range hi - lo", hi - lo)?;
    if bins == 0 {
        return Err(PostError::NoBins);
    }
    let (l0, l1) = (lo.ln(), hi.ln());
    let step = (l1 - l0) / bins as f64;
    let mut out: Vec<Bin> = (0..bins)
        .map(|k| Bin {
            lo: (l0 + k as f64 * step).exp(),
            hi: (l0 + (k + 1) as f64 * step).exp(),
            count: 0,
            sum: 0.0,
        })
        .collect();
    for &v in values {
        if v >= lo && v < hi {
            let k = (((v.ln() - l0) / step) as usize).min(bins - 1);
            out[k].count += 1;
            out[k].sum += v;
        }
    }
    Ok(out)
}

/// Least-squares slope of `y = k x` through the origin, `k = sum(x y) / sum(x^2)` (the paper's
/// Fig. 9 fit of droplet volume against projected coke area); `None` when `sum(x^2) = 0` or
/// the lengths differ.
pub fn fit_through_origin(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() {
        return None;
    }
    let sxx: f64 = x.iter().map(|a| a * a).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| a * b).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Area of the convex hull of 2D points (m^2 for points in m; Andrew's monotone chain): the
/// projected area of a convex coke piece from its particles projected on the horizontal plane.
/// Fewer than three points, or collinear points, give 0.
pub fn convex_hull_area(points: &[[f64; 2]]) -> f64 {
    let mut p: Vec<[f64; 2]> =
        points.iter().copied().filter(|q| q[0].is_finite() && q[1].is_finite()).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return 0.0;
    }
    let cross =
        |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> =
            if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let n = hull.len();
    let twice: f64 = (0..n)
        .map(|k| {
            let (a, b) = (hull[k], hull[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    0.5 * twice.abs()
}
