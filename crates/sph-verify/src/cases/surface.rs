//! Surface tension and wetting (physics.md §B.8, §C.3): Laplace pressure, oscillating drop,
//! static contact angle and a strong-cohesion stability run, each for the Kondo potential, the
//! Akinci-type alternative and the line tension along the free surface.

use core::ops::ControlFlow;

use sph_sim::boundary::{WallSet, WallTreatment, Wetting};
use sph_sim::core::{D2, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::post::{Crowding, nearest_distances};
use sph_sim::surface_tension::{Akinci, FreeSurfaceTest, Kondo, LineTension, SurfaceTension};
use sph_sim::{Shifting, Simulation, SimulationBuilder};

use super::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

pub(crate) type S = D2<f64>;
pub(crate) type Sim<T> = Simulation<
    S,
    sph_sim::kernels::WendlandC4<S>,
    sph_sim::eos::Tait<f64>,
    (),
    sph_sim::rheology::Newtonian<f64>,
    T,
>;
type Error = Box<dyn std::error::Error>;

const RHO0: f64 = 1000.0;
/// Surface tension of the reference cases, N/m.
pub(crate) const SIGMA: f64 = 1.0;
/// h/d of the scheme.
const RATIO: f64 = 1.15;

/// The models, run side by side.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Model {
    Kondo,
    Akinci,
    /// [`LineTension`] with its default ratios.
    Line,
}

impl Model {
    const ALL: [Model; 3] = [Model::Kondo, Model::Akinci, Model::Line];
    pub(crate) fn name(self) -> &'static str {
        match self {
            Model::Kondo => "kondo",
            Model::Akinci => "akinci",
            Model::Line => "line",
        }
    }
    /// The `contact-angle` case's floor for the model: dynamic boundary particles for the
    /// pairwise cohesions (an adhesive Adami floor draws their drops in) and an Adami floor
    /// for the line tension (its hold rests the contact line one spacing above the first wall
    /// row, an Adami floor's resting height).
    fn floor(self) -> WallTreatment {
        match self {
            Model::Kondo | Model::Akinci => WallTreatment::Dynamic,
            Model::Line => WallTreatment::Adami2012,
        }
    }
}

/// A model with the scheme its rows run with.
pub(crate) trait CaseModel: SurfaceTension<S> {
    /// The particle shifting of the model's scenes: [`Shifting::Off`] (the paper's scheme)
    /// for the pairwise cohesions; [`LINE_SHIFTING`] for the line tension, which puts no
    /// force between bulk particles and on the plain scheme leaves a quarter of them within
    /// 0.8 d of another (docs/verification.md, "Findings").
    const SHIFTING: Shifting = Shifting::Off;
}
impl CaseModel for Kondo {}
impl CaseModel for Akinci {}
impl CaseModel for LineTension {
    const SHIFTING: Shifting = LINE_SHIFTING;
}

/// The line tension's shifting in every case: the Fickian shift with its free-surface band,
/// A = 2 (Skillen et al. 2013).
pub const LINE_SHIFTING: Shifting = Shifting::FreeSurface { coefficient: 2.0 };

/// `builder` with `model` and the shifting its rows run with ([`CaseModel::SHIFTING`]).
fn with_model<T: CaseModel>(
    builder: SimulationBuilder<S>,
    model: T,
) -> SimulationBuilder<
    S,
    sph_sim::kernels::WendlandC4<S>,
    sph_sim::eos::Tait<f64>,
    (),
    sph_sim::rheology::Newtonian<f64>,
    T,
> {
    builder.shifting(T::SHIFTING).surface_tension(model)
}

/// Runs `f` with the model's concrete type.
macro_rules! with_model {
    ($model:expr, $sigma:expr, |$m:ident| $body:expr) => {
        match $model {
            Model::Kondo => {
                let $m = Kondo::new($sigma)?;
                $body
            }
            Model::Akinci => {
                let $m = Akinci::new($sigma)?;
                $body
            }
            Model::Line => {
                let $m = LineTension::new($sigma)?;
                $body
            }
        }
    };
}

/// A builder for a zero-gravity drop scene with sound speed `c` (m/s) and viscosity `eta`.
fn scene(d: f64, c: f64, eta: f64, fluid: &[DVec2]) -> SimulationBuilder<S> {
    SimulationBuilder::<S>::new(d)
        .smoothing_ratio(RATIO)
        .reference_density(RHO0)
        .sound_speed(c)
        .viscosity(eta)
        .fluid_positions(fluid)
}

fn centroid(p: &[DVec2]) -> DVec2 {
    p.iter().copied().sum::<DVec2>() / p.len() as f64
}

/// Runs `sim` to `t_end` (s) and returns the time average, over the second half of the run
/// (every 10th step), of the mean virial pressure (Pa, [`Simulation::virial_pressure`]) of the
/// particles `inside` selects.
fn averaged_pressure<T: SurfaceTension<S>>(
    sim: &mut Sim<T>,
    t_end: f64,
    inside: impl Fn(DVec2, DVec2) -> bool,
) -> Result<f64, Error> {
    sim.run_until(0.5 * t_end, |_, _| ControlFlow::Continue(()))?;
    let (mut sum, mut samples) = (0.0, 0usize);
    while sim.time() < t_end {
        sim.step()?;
        if sim.steps() % 10 == 0 {
            let p = sim.virial_pressure().ok_or("the model provides no virial pressure")?;
            let f = sim.fluid();
            let c = centroid(f.pos());
            let (mut s, mut n) = (0.0, 0usize);
            for (x, p) in f.pos().iter().zip(&p) {
                if inside(*x, c) {
                    s += p;
                    n += 1;
                }
            }
            if n > 0 {
                sum += s / n as f64;
                samples += 1;
            }
        }
    }
    crate::note_state(sim.state_hash());
    if samples == 0 {
        return Err("no interior particle to average".into());
    }
    Ok(sum / samples as f64)
}

// ----- Laplace ---------------------------------------------------------------------------

/// Square side L of the Laplace drop, m (R = L / sqrt(pi) = 5.64 mm).
const LAPLACE_SIDE: f64 = 0.01;
const LAPLACE_NU: f64 = 1e-4;
const LAPLACE_C: f64 = 20.0;
/// Run time of the Laplace drop and film, s; the pressure is averaged over its second half.
/// At R/d = 10 the Kondo drop's interior pressure over 0.05-0.1 s (174 Pa) is not yet the
/// settled one (214 Pa over 0.15-0.3 s, 213 Pa over 0.3-0.6 s).
const LAPLACE_T: f64 = 0.3;

/// Interior virial pressure (the virial of the pressure and cohesion pair forces,
/// [`Simulation::virial_pressure`], time-averaged over the second half of the run) of the
/// relaxed square drop and of a flat periodic film of the same model and resolution, Pa; the
/// drop's radius R, m.
///
/// The virial pressure is the mechanical pressure of the particle system: a drop at rest in
/// vacuum has `sum_i V_i P_i = 0`, so its interior carries `sigma_eff / R`, with `sigma_eff`
/// the surface tension its pair forces produce; the jump is the interior value itself (the
/// outside is empty). The film's interior has no jump to carry: its virial pressure is the
/// in-plane stress that the periodic box and the particle arrangement leave in the film,
/// the structural noise of the measure, reported beside the jump.
fn laplace_one<T: CaseModel + Clone>(
    model: T,
    side_particles: usize,
) -> Result<(f64, f64, f64, usize, u64), Error> {
    let d = LAPLACE_SIDE / side_particles as f64;
    let h = RATIO * d;
    let square = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [side_particles, side_particles, 1], d);
    let radius = LAPLACE_SIDE / core::f64::consts::PI.sqrt();
    let mut drop = with_model(scene(d, LAPLACE_C, LAPLACE_NU * RHO0, &square), model.clone()).build()?;
    let p_drop = averaged_pressure(&mut drop, LAPLACE_T, |x, c| (x - c).length() < radius - 2.0 * h)?;
    // Film: periodic in x (12 d), 2R thick in y.
    let (nx, ny) = (12, (2.0 * radius / d).round() as usize);
    let film_pos = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], d);
    let periodic = Periodicity::<S>::new(DVec2::ZERO, DVec2::new(nx as f64 * d, 1.0), [true, false, false])?;
    let mut film =
        with_model(scene(d, LAPLACE_C, LAPLACE_NU * RHO0, &film_pos).periodic(periodic), model).build()?;
    let half = 0.5 * ny as f64 * d;
    let p_film = averaged_pressure(&mut film, LAPLACE_T, |x, c| (x.y - c.y).abs() < half - 2.0 * h)?;
    Ok((p_drop, p_film, radius, drop.fluid().len(), drop.steps() + film.steps()))
}

/// The `laplace` case: the pressure jump of a relaxed 2D drop within 10 % of sigma / R at
/// R/d = n (default 20); R/d = n/2 and 2n are reported alongside with the full tier.
pub(crate) fn laplace(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(20).clamp(5, 80);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    let sweep: Vec<usize> = if n >= 20 { vec![n / 2, n, 2 * n] } else { vec![n] };
    for model in Model::ALL {
        for &r_over_d in &sweep {
            let side = (r_over_d as f64 * core::f64::consts::PI.sqrt()).round() as usize;
            let res = (|| -> Result<_, Error> { with_model!(model, SIGMA, |m| laplace_one(m, side)) })();
            match res {
                Ok((p_drop, p_film, radius, np, ns)) => {
                    let want = SIGMA / radius;
                    let metric = format!("pressure_jump_rel_error_{}_R{}d", model.name(), r_over_d);
                    // The issue targets R/d >= 20; R/d = 10 is held to the same 10 %.
                    let tol = 0.10;
                    out.push(relative(CASE_LAPLACE, &metric, p_drop, want, tol));
                    out.push(CaseResult::reported(
                        CASE_LAPLACE,
                        &format!("film_virial_over_sigma_R_{}_R{}d_reported", model.name(), r_over_d),
                        p_film / want,
                    ));
                    particles = particles.max(np);
                    steps += ns;
                }
                Err(e) => {
                    out.extend(failure(CASE_LAPLACE, &format!("{} R/d = {r_over_d}", model.name()), &*e));
                }
            }
        }
    }
    stamp(out, particles, steps)
}

pub(crate) const CASE_LAPLACE: &str = "laplace";

/// `|measured - reference| / |reference|` against `tolerance`, with both values recorded.
pub(crate) fn relative(
    case: &str,
    metric: &str,
    measured: f64,
    reference: f64,
    tolerance: f64,
) -> CaseResult {
    let mut r = CaseResult::new(case, metric, (measured - reference).abs() / reference.abs(), tolerance);
    r.reference = Some(reference);
    r.measured = Some(measured);
    r
}

// ----- Oscillating drop ------------------------------------------------------------------

pub(crate) const CASE_OSCILLATION: &str = "oscillating-drop";
const DROP_R: f64 = 0.01;
const DROP_E: f64 = 0.1;
const DROP_NU: f64 = 1e-5;
const DROP_C: f64 = 20.0;

/// Rayleigh's 2D mode-2 period `2 pi / omega`, `omega^2 = 6 sigma / (rho R^3)`, s.
fn rayleigh_period(sigma: f64, rho: f64, r: f64) -> f64 {
    2.0 * core::f64::consts::PI / (6.0 * sigma / (rho * r * r * r)).sqrt()
}

/// Rayleigh's mode-2 period of the `oscillating-drop` case's drop, s (0.0811 s).
pub fn drop_period() -> f64 {
    rayleigh_period(SIGMA, RHO0, DROP_R)
}

/// The `oscillating-drop` scene without its surface tension: the ellipse `a = R(1+e)`,
/// `b = R/(1+e)` (R = 10 mm, e = 0.1) cut from a lattice at R/d = `n`, at rest, zero gravity,
/// c = 20 m/s, viscosity `eta` (Pa s; the case's 0.01).
pub fn ellipse_scene(n: usize, eta: f64) -> SimulationBuilder<S> {
    let d = DROP_R / n as f64;
    let (a, b) = (DROP_R * (1.0 + DROP_E), DROP_R / (1.0 + DROP_E));
    let m = (a / d).ceil() as usize + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-(m as f64) * d), [2 * m, 2 * m, 1], d);
    let fluid: Vec<DVec2> =
        block.into_iter().filter(|x| (x.x / a).powi(2) + (x.y / b).powi(2) < 1.0).collect();
    scene(d, DROP_C, eta, &fluid)
}

/// The surface energy the `oscillating-drop` ellipse holds above the circle of equal area,
/// `sigma (P_ellipse - 2 pi R)`, J/m (Ramanujan's perimeter; 4.28e-4 J/m).
pub(crate) fn drop_excess_surface_energy() -> f64 {
    let (a, b) = (DROP_R * (1.0 + DROP_E), DROP_R / (1.0 + DROP_E));
    let perimeter = core::f64::consts::PI * (3.0 * (a + b) - ((3.0 * a + b) * (a + 3.0 * b)).sqrt());
    SIGMA * (perimeter - 2.0 * core::f64::consts::PI * DROP_R)
}

/// The `oscillating-drop` case's viscosity, Pa s.
pub const DROP_ETA: f64 = DROP_NU * RHO0;

/// The zero crossings of a sampled signal `q(t)` (the mode-2 moment of the `oscillating-drop`
/// case, say), each time linearly interpolated between the two samples either side, and the
/// period they give.
#[derive(Clone, Debug)]
pub struct ZeroCrossings {
    t_prev: f64,
    q_prev: f64,
    extreme: f64,
    times: Vec<f64>,
}

impl ZeroCrossings {
    /// Starts at the sample `q0` at time `t0` (s).
    pub fn new(t0: f64, q0: f64) -> Self {
        Self { t_prev: t0, q_prev: q0, extreme: 0.0, times: Vec::new() }
    }

    /// Adds the sample `q` at time `t` (s, after the last one). Where `q` changed sign since
    /// the last sample, returns the interpolated crossing time (s) and the largest `|q|`
    /// sample (signed) since the crossing before.
    pub fn observe(&mut self, t: f64, q: f64) -> Option<(f64, f64)> {
        let mut crossed = None;
        if q.signum() != self.q_prev.signum() {
            let t_cross = self.t_prev + (t - self.t_prev) * self.q_prev / (self.q_prev - q);
            self.times.push(t_cross);
            crossed = Some((t_cross, self.extreme));
            self.extreme = 0.0;
        }
        if q.abs() > self.extreme.abs() {
            self.extreme = q;
        }
        (self.t_prev, self.q_prev) = (t, q);
        crossed
    }

    /// The crossing times so far, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The last sample.
    pub fn last(&self) -> f64 {
        self.q_prev
    }

    /// The period, s: twice the mean time between crossings; `None` with fewer than two.
    pub fn period(&self) -> Option<f64> {
        (self.times.len() >= 2).then(|| {
            let half_periods: Vec<f64> = self.times.windows(2).map(|w| w[1] - w[0]).collect();
            2.0 * half_periods.iter().sum::<f64>() / half_periods.len() as f64
        })
    }
}

/// Follows an oscillating mode and prints what it does: `step` advances the run by one step
/// and returns its time (s), the mode's moment (its unit) and the steps taken so far. Until
/// the time reaches `t_end` (s), each zero crossing of the moment is printed in units of the
/// reference `period` (s) with the extreme since the crossing before as a fraction of the
/// starting moment `q0`; then the measured period ([`ZeroCrossings::period`]) against
/// `period`, or that there were fewer than two crossings. Returns the measured period, s.
pub fn print_mode_crossings<E>(
    q0: f64,
    period: f64,
    t_end: f64,
    mut step: impl FnMut() -> Result<(f64, f64, u64), E>,
) -> Result<Option<f64>, E> {
    let mut crossings = ZeroCrossings::new(0.0, q0);
    let (mut t, mut steps) = (0.0, 0);
    while t < t_end {
        let (time, q, taken) = step()?;
        (t, steps) = (time, taken);
        if let Some((t_cross, extreme)) = crossings.observe(t, q) {
            println!(
                "mode-2 moment crosses zero at t = {:.3} T (extreme since the last crossing: {:+.2} of the start)",
                t_cross / period,
                extreme / q0
            );
        }
    }
    let measured = crossings.period();
    match measured {
        Some(m) => {
            println!(
                "period {:.2} ms, {:+.1} % of Rayleigh's ({steps} steps)",
                1e3 * m,
                100.0 * (m / period - 1.0)
            );
        }
        None => println!("fewer than two zero crossings: no period"),
    }
    Ok(measured)
}

/// Measured mode-2 period (s) of an ellipse `a = R(1+e)`, `b = R/(1+e)` released at rest,
/// from the zero crossings of `Q = sum (x - x_c)^2 - (y - y_c)^2` over 2.3 Rayleigh periods
/// (`None` with fewer than two crossings), and the last `Q / Q(0)`.
fn oscillation_one<T: CaseModel>(model: T, n: usize) -> Result<(Option<f64>, f64, usize, u64), Error> {
    let mut sim = with_model(ellipse_scene(n, DROP_NU * RHO0), model).build()?;
    let t_theory = drop_period();
    let q = |s: &Sim<T>| {
        let p = s.fluid().pos();
        let c = centroid(p);
        p.iter().map(|x| (x.x - c.x).powi(2) - (x.y - c.y).powi(2)).sum::<f64>()
    };
    let q0 = q(&sim);
    let mut crossings = ZeroCrossings::new(0.0, q0);
    while sim.time() < 2.3 * t_theory {
        sim.step()?;
        crossings.observe(sim.time(), q(&sim));
    }
    crate::note_state(sim.state_hash());
    Ok((crossings.period(), crossings.last() / q0, sim.fluid().len(), sim.steps()))
}

/// The `oscillating-drop` case: mode-2 period within 10 % of Rayleigh's at R/d = n (default
/// 20); the effective sigma `sigma (T_theory / T_sim)^2` is reported as the calibration factor.
pub(crate) fn oscillating_drop(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(20).clamp(5, 80);
    let t_theory = drop_period();
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for model in Model::ALL {
        let res = (|| -> Result<_, Error> { with_model!(model, SIGMA, |m| oscillation_one(m, n)) })();
        match res {
            Ok((period, retained, np, ns)) => {
                // No period (a drop that does not swing back) fails with an infinite error.
                let mut r = relative(
                    CASE_OSCILLATION,
                    &format!("period_rel_error_{}_R{n}d", model.name()),
                    period.unwrap_or(f64::INFINITY),
                    t_theory,
                    0.10,
                );
                r.measured = period;
                out.push(r);
                if let Some(period) = period {
                    out.push(CaseResult::reported(
                        CASE_OSCILLATION,
                        &format!("sigma_eff_over_sigma_{}_R{n}d_reported", model.name()),
                        (t_theory / period).powi(2),
                    ));
                }
                out.push(CaseResult::reported(
                    CASE_OSCILLATION,
                    &format!("mode2_moment_retained_{}_R{n}d_reported", model.name()),
                    retained,
                ));
                particles = particles.max(np);
                steps += ns;
            }
            Err(e) => out.extend(failure(CASE_OSCILLATION, model.name(), &*e)),
        }
    }
    stamp(out, particles, steps)
}

// ----- Contact angle ---------------------------------------------------------------------

pub(crate) const CASE_CONTACT: &str = "contact-angle";
/// Requested angles, degrees (physics.md §B.8(c)).
pub const ANGLES: [f64; 5] = [60.0, 90.0, 120.0, 150.0, 160.0];
/// Radius of the initial half-disc, m.
pub const CAP_R: f64 = 0.005;
const CAP_NU: f64 = 1e-4;
const CAP_C: f64 = 20.0;
/// The `contact-angle` case's run time, s.
pub const CAP_T: f64 = 0.15;

/// One contact-angle drop's end state, as [`contact_angle`] reports it.
struct ContactRun {
    /// The angle of the circle the free surface lies on ([`drop_angle`]), degrees.
    fitted: f64,
    /// That circle's rms distance from the surface particles over d (0 when the drop let go).
    rms_over_d: f64,
    /// The cap measure [`cap_angle`], degrees.
    cap: f64,
    particles: usize,
    steps: u64,
}

/// Runs the block of the half-disc's area (radius R, R/d = n) released on the case's floor
/// with wetting `theta` (degrees), zero gravity, for [`CAP_T`], and measures its static angle
/// by [`drop_angle`] (the case's metric) and by [`cap_angle`] (reported); an error when the
/// drop broke up.
fn contact_one<T: CaseModel>(
    model: T,
    floor: WallTreatment,
    n: usize,
    theta: f64,
) -> Result<ContactRun, Error> {
    let d = CAP_R / n as f64;
    let mut sim = with_model(cap_scene_on(n, theta, floor)?, model).build()?;
    sim.run_until(CAP_T, |_, _| ControlFlow::Continue(()))?;
    crate::note_state(sim.state_hash());
    let cap = cap_angle(sim.fluid().pos(), d);
    let fit = drop_angle(&sim);
    let Some((fitted, rms_over_d)) = fit.filter(|_| !cap.is_nan()) else {
        return Err(format!("the drop broke up by {CAP_T} s (no cap to measure)").into());
    };
    let particles = sim.fluid().len() + sim.wall(0).map_or(0, sph_sim::core::Particles::len);
    Ok(ContactRun { fitted, rms_over_d, cap, particles, steps: sim.steps() })
}

/// The contact angle of a 2D drop resting on the wall y = 0, degrees, and the fit's rms
/// distance over d, measured on the drop itself: the largest set of particles linked within
/// 2h (`sph_post::droplets`; satellites left out). [`fitted_cap_angle`] through its
/// particles the default [`FreeSurfaceTest`] finds on the free surface
/// ([`Simulation::free_surface`]), with its area `N d^2`; 180 (rms 0) when none of its
/// particles is within d of the wall (the drop let go); `None` when the drop broke up (its
/// largest set holds less than 90 % of the particles) or the fit fails.
fn drop_angle<T: SurfaceTension<S>>(sim: &Sim<T>) -> Option<(f64, f64)> {
    let fl = sim.fluid();
    let (pos, d) = (fl.pos(), sim.spacing());
    let volume: Vec<f64> = fl.mass().iter().zip(fl.density()).map(|(m, rho)| m / rho).collect();
    let sets =
        sph_sim::post::droplets::<S>(pos, &volume, 2.0 * sim.smoothing_length(), sim.periodicity()).ok()?;
    let main = sets.droplets.first()?;
    if 10 * main.particles < 9 * pos.len() {
        return None;
    }
    // The largest droplet comes first: label 0.
    let in_drop = |k: usize| sets.label[k] == 0;
    if !(0..pos.len()).any(|k| in_drop(k) && pos[k].y < d) {
        return Some((180.0, 0.0));
    }
    let surface: Vec<DVec2> = sim
        .free_surface(&FreeSurfaceTest::default())
        .iter()
        .enumerate()
        .filter(|&(k, n)| n.is_some() && in_drop(k))
        .map(|(k, _)| pos[k])
        .collect();
    let fit = fitted_cap_angle(&surface, d, main.particles as f64 * d * d)?;
    Some((fit.angle, fit.rms / d))
}

/// The contact-angle scene without its surface-tension model: a block of the half-disc's area
/// (radius [`CAP_R`], R/d = n, water density, c = 20 m/s, nu = 1e-4 m^2/s) on a dynamic-boundary
/// floor (y < 0, 4 R either side) with wetting `theta` (degrees), zero gravity.
pub fn cap_scene(n: usize, theta: f64) -> Result<SimulationBuilder<S>, Error> {
    cap_scene_on(n, theta, WallTreatment::Dynamic)
}

/// [`cap_scene`] with the floor's wall treatment `treatment` (the case's is
/// [`WallTreatment::Dynamic`]).
pub fn cap_scene_on(n: usize, theta: f64, treatment: WallTreatment) -> Result<SimulationBuilder<S>, Error> {
    let d = CAP_R / n as f64;
    let h = RATIO * d;
    let layers = (2.0 * h / d).ceil() as usize;
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec2::new(-(m as f64) * d, 0.0), [2 * m, m, 1], d);
    let side = CAP_R * (core::f64::consts::PI / 2.0).sqrt();
    let fluid: Vec<DVec2> = block.into_iter().filter(|x| x.x.abs() < 0.5 * side && x.y < side).collect();
    // The floor spans 4 R either side.
    let wide = 4 * n;
    let floor = lattice::cell_centred_lattice::<S>(
        DVec2::new(-(wide as f64) * d, -(layers as f64) * d),
        [2 * wide, layers, 1],
        d,
    );
    let wall = WallSet::new(floor)?.with_wetting(Wetting::ContactAngle(theta))?.with_treatment(treatment);
    Ok(scene(d, CAP_C, CAP_NU * RHO0, &fluid).wall(wall))
}

/// The static contact angle `2 atan(h_c / b)`, degrees, of particles at spacing `d` (m)
/// resting on the wall y = 0 (exact for a circular cap): the cap height `h_c` is the top
/// particle's centre plus d/2, the base half-width `b` half the spread of the particles
/// within d of the wall plus d/2; 180 when no particle is within d of the wall (the drop let
/// go); NaN when the particles do not form one drop ([`drop_broke_up`]), whose cap this
/// measure would misread (a spray spread along the wall and up reads as any angle). Past
/// 90 deg it reads low: the bottom layer's centres sit d/2 up a surface that overhangs the
/// base, where it is wider by `(d/2) cot(pi - theta)`; [`fitted_cap_angle`] does not.
pub fn cap_angle(pos: &[DVec2], d: f64) -> f64 {
    if drop_broke_up(pos, d) {
        return f64::NAN;
    }
    let top = pos.iter().map(|x| x.y).fold(f64::MIN, f64::max) + 0.5 * d;
    let base: Vec<f64> = pos.iter().filter(|x| x.y < d).map(|x| x.x).collect();
    if base.is_empty() {
        return 180.0;
    }
    let lo = base.iter().copied().fold(f64::MAX, f64::min);
    let hi = base.iter().copied().fold(f64::MIN, f64::max);
    let b = 0.5 * (hi - lo) + 0.5 * d;
    2.0 * (top / b).atan().to_degrees()
}

/// True when the particles (spacing `d`, m) do not form one drop: their bounding box covers
/// more than 4 times their own area `N d^2`. A circular cap of 60-160 deg fills 0.6-0.8 of
/// its box, so this flags spray and drops that broke up, not shapes.
pub fn drop_broke_up(pos: &[DVec2], d: f64) -> bool {
    let lo = pos.iter().fold(DVec2::splat(f64::MAX), |a, x| a.min(*x));
    let hi = pos.iter().fold(DVec2::splat(f64::MIN), |a, x| a.max(*x));
    let size = (hi - lo).max(DVec2::ZERO);
    !pos.is_empty() && size.x * size.y > 4.0 * pos.len() as f64 * d * d
}

/// A drop's free surface fitted by a circle (2D) or sphere (3D), and the contact angle that
/// fit makes with the wall, from [`fitted_cap_angle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapFit {
    /// Height of the centre above the wall, m.
    pub centre_height: f64,
    /// Radius of the least-squares circle or sphere through the surface particles' centres, m.
    pub fitted: f64,
    /// Root-mean-square distance of those particles from it, m.
    pub rms: f64,
    /// Radius of the circle or sphere about the same centre whose cap above the wall holds
    /// the liquid's volume, m.
    pub liquid: f64,
    /// The contact angle `acos(-z_c / R_l)` of that circle or sphere, degrees.
    pub angle: f64,
}

/// The contact angle of a drop resting on the wall `x[D-1] = 0` (y = 0 in 2D, z = 0 in 3D)
/// from the circle or sphere its free surface lies on: the least-squares fit (Kasa's
/// algebraic fit, `|x|^2 = 2 c . x + k`) through the surface particles `points` (m) more
/// than 1.5 spacings `d` (m) above the wall gives the centre height `z_c`; the liquid's
/// circle or sphere is the one about that centre whose cap above the wall holds the
/// liquid's `volume` (m^2 in 2D, m^3 in 3D), radius `R_l`; the angle is `acos(-z_c / R_l)`.
/// The surface particles' centres lie inside the liquid's surface (0.5-1 d in the
/// examples' drops), so the fitted radius itself would read the angle too high past 90 deg;
/// and [`cap_angle`]'s base, taken from the bottom layer's centres d/2 up a surface that
/// overhangs it, reads it too low there. `None` with fewer than 10 points or a singular fit.
pub fn fitted_cap_angle<V: sph_sim::core::Vector<Real = f64>>(
    points: &[V],
    d: f64,
    volume: f64,
) -> Option<CapFit> {
    let dim = V::DIM;
    let up = dim - 1;
    let above: Vec<[f64; 3]> = points.iter().map(|p| p.to_components()).filter(|p| p[up] > 1.5 * d).collect();
    if above.len() < 10 {
        return None;
    }
    // Normal equations of (2 x, 1) . (c, k) = |x|^2, an (D + 1)-square system.
    let n = dim + 1;
    let mut a = [[0.0f64; 5]; 4];
    for p in &above {
        let mut row = [1.0; 4];
        for k in 0..dim {
            row[k] = 2.0 * p[k];
        }
        let y: f64 = p.iter().map(|v| v * v).sum();
        for r in 0..n {
            for c in 0..n {
                a[r][c] += row[r] * row[c];
            }
            a[r][n] += row[r] * y;
        }
    }
    // Gaussian elimination with partial pivoting.
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        a.swap(col, pivot);
        if a[col][col].abs() <= f64::MIN_POSITIVE {
            return None;
        }
        for r in 0..n {
            if r != col {
                let f = a[r][col] / a[col][col];
                for c in col..=n {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
    }
    let mut centre = [0.0; 3];
    for k in 0..dim {
        centre[k] = a[k][n] / a[k][k];
    }
    let k = a[dim][n] / a[dim][dim];
    let fitted = (k + centre.iter().map(|c| c * c).sum::<f64>()).sqrt();
    let distance = |p: &[f64; 3]| p.iter().zip(&centre).map(|(p, c)| (p - c).powi(2)).sum::<f64>().sqrt();
    let rms = (above.iter().map(|p| (distance(p) - fitted).powi(2)).sum::<f64>() / above.len() as f64).sqrt();
    let z_c = centre[up];
    // The area (2D) or volume (3D) above the wall of the circle or sphere of radius r about
    // the centre; it grows with r.
    let cap = |r: f64| {
        let t = z_c.clamp(-r, r);
        if dim == 2 {
            r * r * (-t / r).acos() + t * (r * r - t * t).sqrt()
        } else {
            let h = r + t;
            core::f64::consts::PI * h * h * (3.0 * r - h) / 3.0
        }
    };
    let (mut lo, mut hi) = (0.0, z_c.abs() + 4.0 * fitted);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cap(mid) < volume {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let liquid = 0.5 * (lo + hi);
    (fitted.is_finite() && liquid > 0.0).then(|| CapFit {
        centre_height: z_c,
        fitted,
        rms,
        liquid,
        angle: (-z_c / liquid).clamp(-1.0, 1.0).acos().to_degrees(),
    })
}

/// The `contact-angle` case: for theta = 60..160 deg the measured static angle within 10 deg
/// of the requested one at R/d = n (default 20); the table is the models' calibration curve.
pub(crate) fn contact_angle(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(20).clamp(5, 80);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for model in Model::ALL {
        for theta in ANGLES {
            let res = (|| -> Result<_, Error> {
                with_model!(model, SIGMA, |m| contact_one(m, model.floor(), n, theta))
            })();
            match res {
                Ok(run) => {
                    let tag = format!("{}_theta{theta}_R{n}d", model.name());
                    let mut r = CaseResult::new(
                        CASE_CONTACT,
                        &format!("angle_error_deg_{tag}"),
                        (run.fitted - theta).abs(),
                        10.0,
                    );
                    r.reference = Some(theta);
                    r.measured = Some(run.fitted);
                    out.push(r);
                    out.push(CaseResult::reported(
                        CASE_CONTACT,
                        &format!("fit_rms_over_d_{tag}_reported"),
                        run.rms_over_d,
                    ));
                    out.push(CaseResult::reported(
                        CASE_CONTACT,
                        &format!("cap_measure_deg_{tag}_reported"),
                        run.cap,
                    ));
                    particles = particles.max(run.particles);
                    steps += run.steps;
                }
                Err(e) => out.extend(failure(CASE_CONTACT, &format!("{} theta {theta}", model.name()), &*e)),
            }
        }
    }
    stamp(out, particles, steps)
}

// ----- Stability -------------------------------------------------------------------------

pub(crate) const CASE_STABILITY: &str = "cohesion-stability";
/// Strong cohesion (sigma x 10, 10 N/m; c = 60 m/s keeps the cohesive compression near
/// 2 %): the smallest pair distance over 0.05 s, in d, and the final fraction of particles
/// with a neighbour closer than 0.8 d.
fn strong_one<T: CaseModel>(model: T, n: usize) -> Result<(f64, f64, usize, u64), Error> {
    let d = DROP_R / n as f64;
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-(m as f64) * d), [2 * m, 2 * m, 1], d);
    let fluid: Vec<DVec2> = block.into_iter().filter(|x| x.length() < DROP_R).collect();
    let mut sim = with_model(scene(d, 60.0, 1e-4 * RHO0, &fluid), model).build()?;
    let crowding = |pos: &[DVec2]| -> Result<Crowding, Error> {
        Ok(Crowding::new(&nearest_distances::<S>(pos, 2.0 * d, &Periodicity::none())?, 0.8 * d))
    };
    let mut min = f64::MAX;
    for k in 1..=10 {
        sim.run_until(0.005 * k as f64, |_, _| ControlFlow::Continue(()))?;
        min = min.min(crowding(sim.fluid().pos())?.smallest);
    }
    let crowded = crowding(sim.fluid().pos())?.fraction_closer;
    crate::note_state(sim.state_hash());
    Ok((min / d, crowded, sim.fluid().len(), sim.steps()))
}

/// A circular drop (sigma = 1 N/m, R/d = n) at rest for `steps` steps, with the
/// re-initialisation skipped at rest by the motion fraction `motion` (0: never skipped): the
/// largest kinetic energy over the second half, over the surface energy `2 pi R sigma` (J/m
/// in 2D).
fn resting_one<T: CaseModel>(model: T, n: usize, steps: u64, motion: f64) -> Result<(f64, usize), Error> {
    let d = DROP_R / n as f64;
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-(m as f64) * d), [2 * m, 2 * m, 1], d);
    let fluid: Vec<DVec2> = block.into_iter().filter(|x| x.length() < DROP_R).collect();
    let mut sim =
        with_model(scene(d, DROP_C, 1e-4 * RHO0, &fluid), model).reinit_after_motion(motion).build()?;
    let mut worst = 0.0f64;
    for k in 0..steps {
        sim.step()?;
        if k >= steps / 2 && k % 50 == 0 {
            let f = sim.fluid();
            let ke: f64 = f.vel().iter().zip(f.mass()).map(|(v, m)| 0.5 * m * v.length_squared()).sum();
            worst = worst.max(ke);
        }
    }
    crate::note_state(sim.state_hash());
    Ok((worst / (2.0 * core::f64::consts::PI * DROP_R * SIGMA), sim.fluid().len()))
}

/// Largest accepted kinetic energy of a resting drop over its surface energy.
const RESTING_KE_BOUND: f64 = 1e-4;

/// The `cohesion-stability` case (physics.md §C.3, §C.4): under ten times the cohesion the
/// smallest pair distance stays above 0.5 d and under 1 % of the particles have a neighbour
/// closer than 0.8 d (no pairing); a resting drop's kinetic energy stays below 1e-4 of its
/// surface energy over the second half of 1e5 steps (below 2e-3 over the second half of 2e4
/// steps at the quick resolution, R/d < 10), with the default scheme (its re-initialisation
/// skipped while the drop rests) and (the `_reinit_always` rows) with the re-initialisation
/// every 100 steps whatever moved (`reinit_after_motion(0.0)`).
pub(crate) fn stability(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(10).clamp(5, 40);
    // The quick tier checks that the start-up transient has decayed by 2e4 steps.
    let (steps, bound): (u64, f64) =
        if opts.resolution.is_some_and(|r| r < 10) { (20_000, 2e-3) } else { (100_000, RESTING_KE_BOUND) };
    let mut out = Vec::new();
    let (mut particles, mut total) = (0, 0);
    for model in Model::ALL {
        let strong = (|| -> Result<_, Error> { with_model!(model, 10.0 * SIGMA, |m| strong_one(m, n)) })();
        match strong {
            Ok((min, crowded, np, ns)) => {
                let mut r = CaseResult::new(
                    CASE_STABILITY,
                    &format!("min_pair_distance_over_d_below_0.5_{}_sigma10_R{n}d", model.name()),
                    f64::from(u8::from(min <= 0.5)),
                    0.0,
                );
                r.measured = Some(min);
                out.push(r);
                out.push(CaseResult::new(
                    CASE_STABILITY,
                    &format!("fraction_closer_than_0.8d_{}_sigma10_R{n}d", model.name()),
                    crowded,
                    0.01,
                ));
                particles = particles.max(np);
                total += ns;
            }
            Err(e) => out.extend(failure(CASE_STABILITY, &format!("{} strong cohesion", model.name()), &*e)),
        }
        for (motion, suffix) in [(sph_sim::DEFAULT_REINIT_MOTION, ""), (0.0, "_reinit_always")] {
            let rest =
                (|| -> Result<_, Error> { with_model!(model, SIGMA, |m| resting_one(m, n, steps, motion)) })(
                );
            match rest {
                Ok((ke, _)) => {
                    out.push(CaseResult::new(
                        CASE_STABILITY,
                        &format!(
                            "resting_ke_over_surface_energy_{}_R{n}d_{steps}_steps{suffix}",
                            model.name()
                        ),
                        ke,
                        bound,
                    ));
                    total += steps;
                }
                Err(e) => out.extend(failure(
                    CASE_STABILITY,
                    &format!("{} resting drop{suffix}", model.name()),
                    &*e,
                )),
            }
        }
    }
    stamp(out, particles, total)
}

#[cfg(test)]
mod tests {
    use super::{ZeroCrossings, fitted_cap_angle};
    use sph_sim::glam::{DVec2, DVec3};

    #[test]
    fn a_scattered_drop_has_no_cap_angle() {
        // A half-disc of radius 20 d cut from the lattice reads about 90 deg; one particle
        // thrown 200 d away breaks it up, and the measure says so instead of an angle.
        let d: f64 = 1e-3;
        let mut disc: Vec<DVec2> = sph_sim::core::lattice::cell_centred_lattice::<super::S>(
            DVec2::new(-20.0 * d, 0.0),
            [40, 20, 1],
            d,
        )
        .into_iter()
        .filter(|x| x.length() < 20.0 * d)
        .collect();
        assert!(!super::drop_broke_up(&disc, d));
        assert!((super::cap_angle(&disc, d) - 90.0).abs() < 3.0, "{}", super::cap_angle(&disc, d));
        disc[0] = DVec2::new(150.0 * d, 200.0 * d);
        assert!(super::drop_broke_up(&disc, d) && super::cap_angle(&disc, d).is_nan());
    }

    #[test]
    fn drop_angle_reads_lattice_caps_through_their_free_surface() {
        // Circular caps of radius 10 d cut from the lattice (centre -R cos(theta) below the
        // wall y = 0), built into the case's scene without a step: the free-surface particles'
        // circle must give theta within 4 deg (the staircase of a lattice cap at R/d = 10);
        // the same cap lifted 2 d off the wall has let go (180).
        let d = super::CAP_R / 10.0;
        let r = 10.0 * d;
        for theta in [60.0f64, 90.0, 120.0, 150.0] {
            let centre = DVec2::new(0.0, -r * theta.to_radians().cos());
            let cap = |lift: f64| -> Vec<DVec2> {
                sph_sim::core::lattice::cell_centred_lattice::<super::S>(
                    DVec2::new(-12.0 * d, 0.0),
                    [24, 24, 1],
                    d,
                )
                .into_iter()
                .filter(|x| (*x - centre).length() < r)
                .map(|x| x + DVec2::new(0.0, lift))
                .collect()
            };
            let build = |fluid: &[DVec2]| {
                super::scene(d, super::CAP_C, super::CAP_NU * super::RHO0, fluid)
                    .surface_tension(super::Kondo::new(super::SIGMA).unwrap())
                    .build()
                    .unwrap()
            };
            let (angle, rms) = super::drop_angle(&build(&cap(0.0))).expect("a cap");
            assert!((angle - theta).abs() < 4.0 && rms < 0.5, "{theta} deg: {angle} (rms {rms} d)");
            assert_eq!(super::drop_angle(&build(&cap(2.0 * d))), Some((180.0, 0.0)));
            // Satellites (here three particles 30 d above) are not the drop: the same reading.
            let mut with = cap(0.0);
            with.extend((0..3).map(|k| DVec2::new(k as f64 * 4.0 * d, 30.0 * d)));
            assert_eq!(super::drop_angle(&build(&with)), Some((angle, rms)));
            // Split in two equal halves 40 d apart: broke up, no angle.
            let halves: Vec<DVec2> = cap(0.0)
                .into_iter()
                .map(|x| if x.x < 0.0 { x - DVec2::new(40.0 * d, 0.0) } else { x })
                .collect();
            assert_eq!(super::drop_angle(&build(&halves)), None);
        }
    }

    #[test]
    fn fitted_cap_angle_recovers_circles_and_spheres_of_known_cap_volume() {
        // Surface points on a circle (2D) or sphere (3D, a Fibonacci lattice) of radius 6 d
        // about a centre z_c above the wall; the liquid's circle or sphere 0.7 d larger and its
        // cap's area or volume: the fit must give back the centre height, both radii and
        // acos(-z_c / R_l), past 90 deg (z_c > 0) and below it.
        let d: f64 = 1e-3;
        let (fitted, liquid) = (6.0 * d, 6.7 * d);
        for z_c in [4.0 * d, -2.0 * d] {
            let want = (-z_c / liquid).acos().to_degrees();
            let check = |fit: Option<super::CapFit>| {
                let f = fit.expect("a fit");
                assert!((f.centre_height - z_c).abs() < 1e-12 && (f.fitted - fitted).abs() < 1e-12);
                assert!((f.liquid - liquid).abs() < 1e-12 && f.rms < 1e-12, "{f:?}");
                assert!((f.angle - want).abs() < 1e-9, "{} against {want}", f.angle);
            };
            let circle: Vec<DVec2> = (0..400)
                .map(|k| DVec2::new(0.3 * d, z_c) + DVec2::from_angle(k as f64 * 0.0157) * fitted)
                .collect();
            let t = z_c;
            let area = liquid * liquid * (-t / liquid).acos() + t * (liquid * liquid - t * t).sqrt();
            check(fitted_cap_angle(&circle, d, area));
            let sphere: Vec<DVec3> = (0..2000)
                .map(|k| {
                    let z = 1.0 - (2 * k + 1) as f64 / 2000.0;
                    let phi = k as f64 * core::f64::consts::PI * (3.0 - 5f64.sqrt());
                    let rho = (1.0 - z * z).sqrt();
                    DVec3::new(0.3 * d, -0.2 * d, z_c)
                        + DVec3::new(rho * phi.cos(), rho * phi.sin(), z) * fitted
                })
                .collect();
            let h = liquid + z_c;
            check(fitted_cap_angle(&sphere, d, core::f64::consts::PI * h * h * (3.0 * liquid - h) / 3.0));
        }
        // Too few points above 1.5 d: none.
        assert!(fitted_cap_angle(&[DVec2::new(0.0, 0.01)], d, 1e-6).is_none());
    }

    #[test]
    fn zero_crossings_give_the_period_of_a_sampled_cosine() {
        // q = cos(2 pi t / T) with T = 0.08 s, sampled every 1e-4 s over 2.3 periods:
        // crossings at T/4 + k T/2, interpolated to O(dt^2) where the curvature vanishes.
        let (period, dt) = (0.08, 1e-4);
        let q = |t: f64| (2.0 * core::f64::consts::PI * t / period).cos();
        let mut crossings = ZeroCrossings::new(0.0, q(0.0));
        let mut extremes = Vec::new();
        for k in 1..=(2.3 * period / dt) as usize {
            let t = k as f64 * dt;
            if let Some((_, extreme)) = crossings.observe(t, q(t)) {
                extremes.push(extreme);
            }
        }
        assert_eq!(crossings.times().len(), 5);
        assert!((crossings.times()[0] - 0.25 * period).abs() < 1e-9);
        assert!((crossings.period().unwrap() - period).abs() < 1e-9 * period);
        // Before the first crossing the largest sample is the start's neighbour (q0 itself
        // is not a sample after the start); between crossings the swing reaches -1, +1, ...
        assert!(extremes[1] < -0.999 && extremes[2] > 0.999);
        assert!(ZeroCrossings::new(0.0, 1.0).period().is_none());
    }
}
