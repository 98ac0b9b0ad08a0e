//! Run time against error (`sph-verify pareto`): `poiseuille`, `taylor-green`,
//! `bingham-poiseuille` and `dam-break` at three resolutions each, under the baseline
//! [`Scheme`] and each single change of it (f32, Wendland C2, h/d = 1.3, density correction
//! every step, implicit viscosity for the two viscous-limited cases, and there implicit
//! viscosity with h/d = 1.3 as well). Each run's error is the
//! case's main metric against its analytic or experimental reference; the runs that no other
//! run of the case beats in both wall time and error form its Pareto front. Writes
//! `pareto.csv` and one `pareto-<case>.png` (error against wall time, log-log) per case.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sph_sim::post::output::{OutputError, write_text};
use sph_sim::post::plot::Chart;

use crate::cases::{dam_break, poiseuille, taylor_green, viscoplastic};
use crate::scheme::{DensityCorrection, KernelChoice, Precision, Scheme};

/// A case of the runner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParetoCase {
    /// Plane Poiseuille start-up (physics.md §B.3): largest e_inf over the centreline value
    /// at t = 0.0225, 0.225, 1 s; resolution = particles across the gap.
    Poiseuille,
    /// Taylor-Green vortex at Re = 100 (§B.6): relative error of the fitted decay rate;
    /// resolution = particles along the side.
    TaylorGreen,
    /// Bingham slot through the Cross model, eta0 = 100 eta_B (§B.4): e_inf of the profile
    /// over the exact plug velocity at t = 0.05 s; resolution = particles across the
    /// half-width.
    BinghamPoiseuille,
    /// Dam break against Martin & Moyce 1952 (§B.7): largest relative front error for
    /// 1 <= T <= 3; resolution = particles across the column.
    DamBreak,
}

impl ParetoCase {
    /// Every case, in report order.
    pub const ALL: [ParetoCase; 4] = [
        ParetoCase::Poiseuille,
        ParetoCase::TaylorGreen,
        ParetoCase::BinghamPoiseuille,
        ParetoCase::DamBreak,
    ];

    /// The case's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            ParetoCase::Poiseuille => "poiseuille",
            ParetoCase::TaylorGreen => "taylor-green",
            ParetoCase::BinghamPoiseuille => "bingham-poiseuille",
            ParetoCase::DamBreak => "dam-break",
        }
    }

    /// Looks a case up by its name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The three resolutions of the full tier, or of the quick tier (`quick`).
    pub fn resolutions(self, quick: bool) -> [usize; 3] {
        match (self, quick) {
            (ParetoCase::Poiseuille | ParetoCase::DamBreak, false) => [10, 20, 40],
            (ParetoCase::Poiseuille | ParetoCase::DamBreak, true) => [6, 8, 10],
            (ParetoCase::TaylorGreen, false) => [20, 30, 50],
            (ParetoCase::TaylorGreen, true) => [10, 12, 14],
            (ParetoCase::BinghamPoiseuille, false) => [6, 9, 12],
            (ParetoCase::BinghamPoiseuille, true) => [4, 5, 6],
        }
    }

    /// Whether the viscous limit binds dt in this case (so implicit viscosity can pay).
    pub fn viscous_limited(self) -> bool {
        matches!(self, ParetoCase::Poiseuille | ParetoCase::BinghamPoiseuille)
    }

    /// Runs the case at `resolution` with `scheme`: (error, particles, steps).
    fn run(
        self,
        resolution: usize,
        scheme: &Scheme,
    ) -> Result<(f64, usize, u64), Box<dyn std::error::Error>> {
        match self {
            ParetoCase::Poiseuille => poiseuille::pareto_error(resolution, scheme),
            ParetoCase::TaylorGreen => taylor_green::pareto_error(resolution, scheme),
            ParetoCase::BinghamPoiseuille => viscoplastic::pareto_error(resolution, 100.0, scheme),
            ParetoCase::DamBreak => dam_break::pareto_error(resolution, scheme),
        }
    }
}

/// The schemes run for `case`: the baseline, each single change of it, and for a
/// viscous-limited case implicit viscosity with h/d = 1.3.
pub fn schemes(case: ParetoCase) -> Vec<Scheme> {
    let base = Scheme::default();
    let mut out = vec![
        base,
        Scheme { precision: Precision::F32, ..base },
        Scheme { kernel: KernelChoice::WendlandC2, ..base },
        Scheme { h_ratio: 1.3, ..base },
        Scheme { density: DensityCorrection::EveryStep, ..base },
    ];
    if case.viscous_limited() {
        out.push(Scheme { implicit_viscosity: true, ..base });
        // The one combination: the two choices that help the Bingham slot act on different
        // costs (steps and error at a given resolution).
        out.push(Scheme { implicit_viscosity: true, h_ratio: 1.3, ..base });
    }
    out
}

/// One run of the runner; one CSV row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// The case.
    pub case: ParetoCase,
    /// The scheme's label ([`Scheme::label`]).
    pub scheme: String,
    /// Resolution (the case's particles along its reference length).
    pub resolution: usize,
    /// Fluid and wall particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the run (build included), s.
    pub wall_s: f64,
    /// The case's error (dimensionless; see [`ParetoCase`]); infinite when the run failed.
    pub error: f64,
    /// Whether no other run of the case has both less wall time and less error.
    pub pareto: bool,
    /// Why the run failed, if it did.
    pub failure: Option<String>,
}

/// Runs `case` over its resolutions and [`schemes`], calling `progress` after each run, and
/// marks the Pareto front.
pub fn run_case(case: ParetoCase, quick: bool, progress: impl FnMut(&ParetoPoint)) -> Vec<ParetoPoint> {
    run_schemes(case, quick, &schemes(case), progress)
}

/// [`run_case`] with the given schemes.
pub fn run_schemes(
    case: ParetoCase,
    quick: bool,
    schemes: &[Scheme],
    mut progress: impl FnMut(&ParetoPoint),
) -> Vec<ParetoPoint> {
    let mut points = Vec::new();
    for &scheme in schemes {
        for resolution in case.resolutions(quick) {
            let start = Instant::now();
            let outcome = case.run(resolution, &scheme);
            let wall_s = start.elapsed().as_secs_f64();
            let point = match outcome {
                Ok((error, particles, steps)) => ParetoPoint {
                    case,
                    scheme: scheme.label(),
                    resolution,
                    particles,
                    steps,
                    wall_s,
                    error,
                    pareto: false,
                    failure: None,
                },
                Err(e) => ParetoPoint {
                    case,
                    scheme: scheme.label(),
                    resolution,
                    particles: 0,
                    steps: 0,
                    wall_s,
                    error: f64::INFINITY,
                    pareto: false,
                    failure: Some(e.to_string()),
                },
            };
            progress(&point);
            points.push(point);
        }
    }
    mark_front(&mut points);
    points
}

/// Errors within this fraction of each other count as equal on the Pareto front (runs that
/// differ only at round-off, such as f32 and f64 on a discretisation-limited case).
pub const EQUAL_ERROR: f64 = 1e-3;

/// Marks the Pareto front: a finite point that no other point beats, i.e. none is no slower
/// and no less accurate (errors within [`EQUAL_ERROR`] counting as equal) and strictly better
/// in one of the two.
pub fn mark_front(points: &mut [ParetoPoint]) {
    let coords: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_s, p.error)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (t, e) = coords[i];
        p.pareto = e.is_finite()
            && !coords.iter().enumerate().any(|(j, &(t2, e2))| {
                let no_worse = t2 <= t && e2 <= e * (1.0 + EQUAL_ERROR);
                let better = t2 < t || e2 < e * (1.0 - EQUAL_ERROR);
                j != i && e2.is_finite() && no_worse && better
            });
    }
}

/// Marks the front of each case separately.
pub fn mark_fronts(points: &mut [ParetoPoint]) {
    for case in ParetoCase::ALL {
        let mut of_case: Vec<ParetoPoint> = points.iter().filter(|p| p.case == case).cloned().collect();
        mark_front(&mut of_case);
        let mut marked = of_case.into_iter();
        for p in points.iter_mut().filter(|p| p.case == case) {
            if let Some(m) = marked.next() {
                p.pareto = m.pareto;
            }
        }
    }
}

/// Reads the rows of a `pareto.csv` written by [`write_outputs`] (its `pareto` column is
/// recomputed by the caller with [`mark_fronts`] if wanted).
pub fn from_csv(text: &str) -> Result<Vec<ParetoPoint>, csv::Error> {
    csv::Reader::from_reader(text.as_bytes()).deserialize().collect()
}

/// The CSV text of `points` (header: the fields of [`ParetoPoint`]).
pub fn to_csv(points: &[ParetoPoint]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for p in points {
        w.serialize(p)?;
    }
    let bytes = w.into_inner().map_err(|e| csv::Error::from(e.into_error()))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Writes `pareto.csv` and one `pareto-<case>.png` per case of `points` into `dir`
/// (created if missing), each atomically. Returns the paths written.
pub fn write_outputs(dir: &Path, points: &[ParetoPoint]) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let csv_path = dir.join("pareto.csv");
    write_text(&csv_path, &to_csv(points)?)?;
    written.push(csv_path);
    for case in ParetoCase::ALL {
        let of_case: Vec<&ParetoPoint> = points.iter().filter(|p| p.case == case).collect();
        if of_case.is_empty() {
            continue;
        }
        let path = dir.join(format!("pareto-{}.png", case.name()));
        plot_case(case, &of_case, &path)?;
        written.push(path);
    }
    Ok(written)
}

/// Error against wall time of one case: one joined series per scheme (by resolution) and the
/// Pareto front.
fn plot_case(case: ParetoCase, points: &[&ParetoPoint], path: &Path) -> Result<(), OutputError> {
    let mut chart = Chart::new(
        &format!("{}: error against wall time (2 threads)", case.name()),
        "wall time (s)",
        "error (relative)",
    )
    .log_x()
    .log_y();
    let mut labels: Vec<&str> = Vec::new();
    for p in points {
        if !labels.contains(&p.scheme.as_str()) {
            labels.push(&p.scheme);
        }
    }
    let usable = |p: &&&ParetoPoint| p.error.is_finite() && p.error > 0.0 && p.wall_s > 0.0;
    for label in labels {
        let mut series: Vec<(usize, f64, f64)> = points
            .iter()
            .filter(|p| p.scheme == label)
            .filter(usable)
            .map(|p| (p.resolution, p.wall_s, p.error))
            .collect();
        series.sort_by_key(|s| s.0);
        let xy: Vec<(f64, f64)> = series.iter().map(|s| (s.1, s.2)).collect();
        if !xy.is_empty() {
            chart = chart.line(label, &xy);
        }
    }
    let mut front: Vec<(f64, f64)> =
        points.iter().filter(|p| p.pareto).filter(usable).map(|p| (p.wall_s, p.error)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    if !front.is_empty() {
        chart = chart.points("Pareto front", &front);
    }
    chart.write_png(path, 1000, 650)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(wall_s: f64, error: f64) -> ParetoPoint {
        ParetoPoint {
            case: ParetoCase::Poiseuille,
            scheme: "s".into(),
            resolution: 1,
            particles: 1,
            steps: 1,
            wall_s,
            error,
            pareto: false,
            failure: None,
        }
    }

    #[test]
    fn the_front_holds_exactly_the_undominated_points() {
        let mut pts = vec![
            point(1.0, 0.10),          // front: fastest
            point(2.0, 0.05),          // front
            point(3.0, 0.06),          // dominated by (2, 0.05)
            point(4.0, 0.01),          // front: most accurate
            point(4.0, 0.02),          // dominated by (4, 0.01): equal time, worse error
            point(0.5, f64::INFINITY), // failed: never on the front
            point(5.0, 0.009_999_9),   // slower, same error to round-off: dominated by (4, 0.01)
        ];
        mark_front(&mut pts);
        let front: Vec<bool> = pts.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, true, false, false, false]);
    }

    #[test]
    fn every_case_has_three_increasing_resolutions_and_the_baseline_first() {
        for case in ParetoCase::ALL {
            for quick in [false, true] {
                let r = case.resolutions(quick);
                assert!(r[0] < r[1] && r[1] < r[2], "{case:?} {r:?}");
            }
            let s = schemes(case);
            assert_eq!(s[0], Scheme::default());
            assert_eq!(s.len(), if case.viscous_limited() { 7 } else { 5 });
            assert_eq!(ParetoCase::from_name(case.name()), Some(case));
        }
    }

    #[test]
    fn a_written_csv_reads_back_to_the_same_points() {
        let mut pts = vec![point(1.0, 0.1), point(2.0, 0.05), point(3.0, f64::INFINITY)];
        pts[2].failure = Some("blew up, at step 3".into());
        mark_fronts(&mut pts);
        let back = from_csv(&to_csv(&pts).unwrap()).unwrap();
        assert_eq!(back, pts);
    }

    #[test]
    fn the_csv_has_a_header_and_one_row_per_point() {
        let mut pts = vec![point(1.0, 0.1), point(2.0, f64::INFINITY)];
        pts[1].failure = Some("blew up".into());
        let text = to_csv(&pts).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("case,scheme,resolution,particles,steps,wall_s,error,pareto,failure"));
        assert!(lines[1].starts_with("poiseuille,s,1,1,1,1.0,0.1,false,"));
        assert!(lines[2].ends_with("blew up"));
    }
}
