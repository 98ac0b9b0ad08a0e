//! # sph-verify
//!
//! The reference cases of physics.md §B, each with its exact or experimental answer and a
//! stated tolerance, and a runner that prints the measured error against each:
//!
//! ```text
//! cargo run --release -p sph-verify -- [CASE...] [--resolution N] [--quick] [--json | --markdown] [--list]
//! ```
//!
//! With `--json` every result is one JSON object per line with the keys `case`, `metric`,
//! `value`, `tolerance`, `passed`, `particles`, `steps`, `wall_s` (plus `reference` and
//! `measured` where the metric compares a quantity with a reference value). In the plain and
//! Markdown tables a reported row (a metric ending in `_reported`, with no bound) shows its
//! measured figure in the value column and `reported` as its tolerance.
//!
//! The cases: the kernel and operator checks of §B.1 (no time stepping), and the flow cases
//! of the WCSPH solver: `poiseuille`, `couette` (§B.3), `taylor-green` (§B.6), `hydrostatic`
//! and `hydrostatic-3d` (§B.2), `dam-break` against Martin & Moyce 1952 (§B.7) and
//! `momentum` (§B.10); `kolmogorov`, the viscous start-up of a periodic Kolmogorov flow, with
//! reported rows that show whether a particle arrangement under pressure or cohesion flows
//! under a small shear stress. Each case is a plain function, so the tests run the quick
//! tier with the same code as the binary.
//!
//! Also: the stress tests of §C (`sph-verify stress`), the throughput bench of the peers'
//! scene ([`throughput`], `sph-verify throughput`), and run time against error
//! ([`pareto`], `sph-verify pareto`) over the numerical choices of [`scheme::Scheme`].

use std::time::Instant;

use serde::Serialize;

pub mod cases;
pub mod pareto;
pub mod scheme;
mod stress;
pub mod throughput;

/// One line of a verification report: a metric, its measured error, and its tolerance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    /// Case name, e.g. `"lattice-sums"`.
    pub case: String,
    /// What is measured, e.g. `"density_sum_c2_2d"`.
    pub metric: String,
    /// The measured error (absolute or relative, as the metric's name and docs say).
    pub value: f64,
    /// The largest accepted `value`.
    pub tolerance: f64,
    /// `value <= tolerance` (and finite).
    pub passed: bool,
    /// Particles in the case.
    pub particles: usize,
    /// Time steps run (0 for static checks).
    pub steps: usize,
    /// Wall-clock time of the case, s.
    pub wall_s: f64,
    /// The reference value, where the metric compares against one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<f64>,
    /// The measured quantity, where the metric compares against a reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<f64>,
    /// 64-bit FNV-1a hash (16 hex digits) of the final states of every simulation the case
    /// ran ([`sph_sim::Simulation::state_hash`], in order), or, for a case without a
    /// simulation, of its computed values: equal across runs and thread counts when the
    /// computation is deterministic. Set by [`run_case`].
    pub state_hash: String,
}

impl CaseResult {
    /// A result whose error `value` passes when finite and at most `tolerance`.
    pub fn new(case: &str, metric: &str, value: f64, tolerance: f64) -> Self {
        Self {
            case: case.to_owned(),
            metric: metric.to_owned(),
            value,
            tolerance,
            passed: value.is_finite() && value <= tolerance,
            particles: 0,
            steps: 0,
            wall_s: 0.0,
            reference: None,
            measured: None,
            state_hash: String::new(),
        }
    }

    /// A result comparing `measured` with `reference`: `value = |measured - reference|`.
    pub fn compare(case: &str, metric: &str, measured: f64, reference: f64, tolerance: f64) -> Self {
        let mut r = Self::new(case, metric, (measured - reference).abs(), tolerance);
        r.reference = Some(reference);
        r.measured = Some(measured);
        r
    }

    /// A reported figure with no bound (`value` 0, tolerance infinite, always passing):
    /// `measured` is the figure; metric names end in `_reported` by convention.
    pub fn reported(case: &str, metric: &str, measured: f64) -> Self {
        let mut r = Self::new(case, metric, 0.0, f64::INFINITY);
        r.measured = Some(measured);
        r
    }

    /// Sets the particle count.
    pub fn with_particles(mut self, particles: usize) -> Self {
        self.particles = particles;
        self
    }
}

/// Options shared by every case.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Resolution: particles along the case's reference length (cases document their use);
    /// `None` takes each case's default.
    pub resolution: Option<usize>,
    /// Steps of the long-run stress tests (`long-run`; default 1e5); `None` takes the default.
    pub steps: Option<u64>,
    /// Solves the viscous term implicitly
    /// ([`ViscousIntegration::implicit`](sph_sim::ViscousIntegration::implicit)) in the cases
    /// that support it (`poiseuille`, `bingham-poiseuille`, `viscous-stiffness`); others ignore it.
    pub implicit_viscosity: bool,
    /// eta0 / eta_B of the Cross regularisation in `bingham-poiseuille` (default 100, the
    /// value physics.md §B.4 quotes); `None` takes the default.
    pub eta_ratio: Option<f64>,
}

/// A named reference case.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Name used on the command line.
    pub name: &'static str,
    /// One-line description with the physics.md section.
    pub description: &'static str,
    /// Runs the case and returns one result per metric.
    pub run: fn(&RunOptions) -> Vec<CaseResult>,
    /// Resolution of the quick tier (`cargo test`, `--quick`); `None` runs the default.
    pub quick: Option<usize>,
}

/// Every registered case, in report order.
pub fn registry() -> &'static [Case] {
    cases::ALL
}

/// Looks a case up by name.
pub fn find(name: &str) -> Option<&'static Case> {
    registry().iter().find(|c| c.name == name)
}

/// Every stress test of physics.md §C (`sph-verify stress`), in report order. `yield-stress-sweep`,
/// `viscous-stiffness` and `cohesion-stability` are verification cases as well.
pub fn stress_registry() -> &'static [Case] {
    stress::ALL
}

/// Looks a stress test up by name.
pub fn find_stress(name: &str) -> Option<&'static Case> {
    stress_registry().iter().find(|c| c.name == name)
}

/// Runs `case`, filling in the wall time of each of its results.
pub fn run_case(case: &Case, options: &RunOptions) -> Vec<CaseResult> {
    STATES.with(|s| s.borrow_mut().clear());
    let start = Instant::now();
    let mut results = (case.run)(options);
    let wall = start.elapsed().as_secs_f64();
    let mut bytes: Vec<u8> = STATES.with(|s| s.borrow().iter().flat_map(|h| h.to_le_bytes()).collect());
    if bytes.is_empty() {
        bytes = results.iter().flat_map(|r| r.value.to_bits().to_le_bytes()).collect();
    }
    let h = sph_sim::core::Fnv1a::hash(&bytes);
    for r in &mut results {
        r.wall_s = wall;
        r.state_hash = format!("{h:016x}");
    }
    results
}

thread_local! {
    /// Final-state hashes of the simulations the running case has finished.
    static STATES: std::cell::RefCell<Vec<u64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Records the final-state hash of a simulation the running case finished.
pub(crate) fn note_state(hash: u64) {
    STATES.with(|s| s.borrow_mut().push(hash));
}
