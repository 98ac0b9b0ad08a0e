//! Steady non-Newtonian slot flows: Bingham (through the Cross regularisation) and power-law
//! Poiseuille (physics.md §B.4, §B.5).

use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{D2, Periodicity, Real, Space, lattice};
use sph_sim::eos::Tait;
use sph_sim::glam::DVec2;
use sph_sim::kernels::{FromSmoothingLength, WendlandC4};
use sph_sim::rheology::{Cross, CrossMapping, PowerLaw, Rheology};
use sph_sim::{Simulation, SimulationBuilder, TimeStep, ViscosityMean, ViscousIntegration};

use super::flow::{failure, stamp};
use crate::scheme::{Scheme, comp, dispatch_2d, vec2};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;

/// Slot half-width H, m (walls at y = +-H).
const H: f64 = 5e-3;
const RHO0: f64 = 1000.0;
/// Body force per unit mass along x, m/s^2: G = rho g_x = 1e4 Pa/m.
const GX: f64 = 10.0;
const G: f64 = RHO0 * GX;
/// Bingham plastic viscosity, Pa s, and yield stress, Pa (xi = tau_B / (G H) = 0.5).
const ETA_B: f64 = 1.0;
const TAU_B: f64 = 25.0;
/// eta0 / eta_B of the Cross regularisation (physics.md §B.4 quotes u(0) = 0.03416 m/s).
const RATIO: f64 = 100.0;

/// Shear rate of the Cross (m = 1) fluid at shear stress `tau` (Pa), 1/s: the positive root of
/// `tau = gdot (eta0 + K eta_inf gdot) / (1 + K gdot)`.
fn cross_shear_rate(tau: f64, eta0: f64, eta_inf: f64, k: f64) -> f64 {
    let b = k * tau - eta0;
    (b + (b * b + 4.0 * k * eta_inf * tau).sqrt()) / (2.0 * k * eta_inf)
}

/// Exact steady profile `u(y) = int_|y|^H gdot(G s) ds` of a fluid with shear rate `gdot(tau)`
/// (Simpson's rule, 4000 intervals), m/s.
fn slot_profile(y: f64, gdot: impl Fn(f64) -> f64) -> f64 {
    let a = y.abs().min(H);
    let n = 4000;
    let step = (H - a) / f64::from(n);
    let mut sum = gdot(G * a) + gdot(G * H);
    for i in 1..n {
        let s = a + step * f64::from(i);
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * gdot(G * s);
    }
    sum * step / 3.0
}

/// (centred y m, x velocity m/s, shear rate 1/s) per fluid particle.
type Rows = Vec<(f64, f64, f64)>;

/// Runs the slot (8 particles long) with `model` at `n` particles across the half-width to
/// `t_end` (s) with `scheme` and the pair viscosity `mean`; returns the centred y (m), x
/// velocity (m/s), shear rate (1/s) of every fluid particle, particles, steps.
fn run_slot<S: Space, K: FromSmoothingLength<S>, R: Rheology<S::Real>>(
    model: R,
    n: usize,
    t_end: f64,
    scheme: &Scheme,
    mean: ViscosityMean,
) -> Result<(Rows, usize, u64), Box<dyn std::error::Error>> {
    let mut sim = slot_builder::<S, K, R>(n, 8, model, TimeStep::default(), scheme, 0.0)?
        .viscosity_mean(mean)
        .build()?;
    sim.run_until(t_end, |_, _| core::ops::ControlFlow::Continue(()))?;
    crate::note_state(sim.state_hash());
    let f = sim.fluid();
    let rows = f
        .pos()
        .iter()
        .zip(f.vel())
        .zip(sim.shear_rates())
        .map(|((x, v), g)| (comp::<S>(*x, 1) - H, comp::<S>(*v, 0), g.to_f64()))
        .collect();
    let particles = f.len() + sim.wall(0).map_or(0, sph_sim::core::Particles::len);
    Ok((rows, particles, sim.steps()))
}

/// [`run_slot`] of the Bingham slot (Cross m = 1, eta0 = `ratio` eta_B, matched K, yield
/// stress `tau_b`, Pa) in the scheme's precision with the pair viscosity `mean`.
fn run_bingham<S: Space, K: FromSmoothingLength<S>>(
    n: usize,
    ratio: f64,
    tau_b: f64,
    t_end: f64,
    scheme: &Scheme,
    mean: ViscosityMean,
) -> Result<(Rows, usize, u64), Box<dyn std::error::Error>> {
    let real = S::Real::from_f64;
    let model = Cross::bingham_with(real(ETA_B), real(tau_b), real(ratio), CrossMapping::Matched)?;
    run_slot::<S, K, _>(model, n, t_end, scheme, mean)
}

/// The pair viscosity of `bingham-poiseuille`: the model's viscosity at the pair's own shear
/// rate ([`ViscosityMean::PairRate`]). With the geometric (the library default) and harmonic
/// means the plug edge sits 1.5 d and 2.5 d inside tau_B / G at every resolution, with the
/// arithmetic mean 0.5 d but the plug 11.6 % slow; with the pair rate 0.5 d, the plug within
/// 1.2 % (docs/verification.md).
const BINGHAM_MEAN: ViscosityMean = ViscosityMean::PairRate;

/// Resolution (particles across the half-width) of the converged implicit run that the full
/// tier of `bingham-poiseuille` adds: with the pair-rate viscosity the plug is 1.19 % fast at
/// H/12 (the target 1 %), 0.80 % at H/24 and 0.72 % at H/36.
const CONVERGED_N: usize = 36;

/// eta0 / eta_B of the run behind the default plug-width metric. The criterion (gdot below
/// 0.01 tau_B / eta_B) marks the plug of the exact regularised solution at |y| = 1.27 mm for
/// eta0 = 100 eta_B and 2.30 mm for 1e3, but at 2.5003 mm (tau_B / G to 6e-4 d at H/12) for
/// 1e4: only there does the metric measure the SPH rather than the regularisation.
const WIDTH_RATIO: f64 = 1e4;

/// The `bingham-poiseuille` case (physics.md §B.4): Cross m = 1, eta0 = 100 eta_B (or
/// `--eta-ratio`), matched K; metric names carry `_r{ratio}` off the default and `_implicit`
/// with implicit viscosity; every run takes the pair viscosity [`BINGHAM_MEAN`]. Without
/// `--eta-ratio` the plug-width metric comes from a run at eta0 = [`WIDTH_RATIO`] eta_B with
/// implicit viscosity (a few seconds) at the same resolution. The full tier (no
/// `--resolution`, explicit) also runs H/36 with implicit viscosity (about 40 s; explicit, by
/// the step and particle counts, about 15 minutes) for the profile, plug-velocity and
/// plug-width metrics. Every tier also runs the no-flow repeat ([`no_flow_metric`]) at the
/// case's resolution, ratio and scheme.
pub(crate) fn bingham(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "bingham-poiseuille";
    let n = opts.resolution.unwrap_or(12).clamp(6, 80);
    let ratio = opts.eta_ratio.unwrap_or(RATIO);
    let scheme = Scheme { implicit_viscosity: opts.implicit_viscosity, ..Scheme::default() };
    let (main, mut particles, mut steps) = match bingham_metrics(n, ratio, &scheme) {
        Ok(r) => r,
        Err(e) => return failure(CASE, "simulation", &*e),
    };
    let implicit = Scheme { implicit_viscosity: true, ..Scheme::default() };
    // Without `--eta-ratio` the width comes from the WIDTH_RATIO run at the same resolution.
    let width = if opts.eta_ratio.is_none() {
        match bingham_metrics(n, WIDTH_RATIO, &implicit) {
            Ok((m, p, s)) => {
                particles = particles.max(p);
                steps += s;
                m.width
            }
            Err(e) => return failure(CASE, "plug-width simulation", &*e),
        }
    } else {
        main.width
    };
    let mut out = vec![main.profile, main.plug, width];
    match no_flow_metric(n, ratio, &scheme) {
        Ok((m, p, s)) => {
            out.push(m);
            particles = particles.max(p);
            steps += s;
        }
        Err(e) => return failure(CASE, "no-flow simulation", &*e),
    }
    if opts.resolution.is_none() && !opts.implicit_viscosity {
        match bingham_metrics(CONVERGED_N, ratio, &implicit) {
            Ok((m, p, s)) => {
                out.extend([m.profile, m.plug]);
                particles = particles.max(p);
                steps += s;
            }
            Err(e) => return failure(CASE, "converged simulation", &*e),
        }
        // The plug width at the converged resolution too, so that all three targets are
        // checked at one resolution and scheme.
        match bingham_metrics(CONVERGED_N, WIDTH_RATIO, &implicit) {
            Ok((m, p, s)) => {
                out.push(m.width);
                particles = particles.max(p);
                steps += s;
            }
            Err(e) => return failure(CASE, "converged plug-width simulation", &*e),
        }
    }
    stamp(out, particles, steps)
}

/// The suffix of a `bingham-poiseuille` metric: `n{n}`, then `_r{ratio}` off the default
/// ratio and `_implicit` with implicit viscosity.
fn slot_tag(n: usize, ratio: f64, scheme: &Scheme) -> String {
    format!(
        "n{n}{}{}",
        if ratio == RATIO { String::new() } else { format!("_r{ratio}") },
        if scheme.implicit_viscosity { "_implicit" } else { "" }
    )
}

/// The three `bingham-poiseuille` metrics of one run.
struct BinghamMetrics {
    /// Profile e_inf over the exact plug velocity.
    profile: CaseResult,
    /// Plug velocity over the exact one.
    plug: CaseResult,
    /// Plug half-width error over d.
    width: CaseResult,
}

/// The `bingham-poiseuille` metrics at `n` particles across the half-width with
/// eta0 = `ratio` eta_B under `scheme`; also (particles, steps).
fn bingham_metrics(
    n: usize,
    ratio: f64,
    scheme: &Scheme,
) -> Result<(BinghamMetrics, usize, u64), Box<dyn std::error::Error>> {
    const CASE: &str = "bingham-poiseuille";
    let tag = slot_tag(n, ratio, scheme);
    let model = Cross::bingham_with(ETA_B, TAU_B, ratio, CrossMapping::Matched)?;
    let (eta0, eta_inf, k) = (model.eta0(), model.eta_inf(), model.k());
    let gdot = |tau: f64| cross_shear_rate(tau, eta0, eta_inf, k);
    let plug_exact = slot_profile(0.0, gdot);
    // Steady by t = 0.05 s: at H/10 the profile at 0.08 s and 0.16 s agree to 2e-4 of u_p.
    let (rows, particles, steps) =
        dispatch_2d!(scheme, run_bingham(n, ratio, TAU_B, 0.05, scheme, BINGHAM_MEAN))?;
    let d = H / n as f64;
    let e_inf =
        rows.iter().map(|(y, u, _)| (u - slot_profile(*y, gdot)).abs()).fold(0.0, f64::max) / plug_exact;
    // Plug velocity: mean over the particles within y0/2 of the centre line.
    let y0 = TAU_B / G;
    let core: Vec<f64> = rows.iter().filter(|(y, _, _)| y.abs() < 0.5 * y0).map(|r| r.1).collect();
    let plug = core.iter().sum::<f64>() / core.len() as f64;
    // Plug edge: the largest |y| where the shear rate is below 0.01 tau_B / eta_B.
    let threshold = 0.01 * TAU_B / ETA_B;
    let edge = rows.iter().filter(|(_, _, g)| *g < threshold).map(|r| r.0.abs()).fold(0.0, f64::max);
    let mut profile = CaseResult::new(CASE, &format!("profile_e_inf_over_plug_{tag}"), e_inf, 0.02);
    profile.reference = Some(plug_exact);
    let plug_r = CaseResult::compare(CASE, &format!("plug_velocity_rel_{tag}"), plug / plug_exact, 1.0, 0.01);
    let mut width =
        CaseResult::new(CASE, &format!("plug_half_width_error_over_d_{tag}"), (edge - y0).abs() / d, 1.0);
    width.measured = Some(edge);
    width.reference = Some(y0);
    Ok((BinghamMetrics { profile, plug: plug_r, width }, particles, steps))
}

/// Yield stress of the no-flow repeat of `bingham-poiseuille`, Pa: twice the wall stress G H
/// (physics.md §B.4: "repeat with tau_B >= G H", which must not flow).
const NO_FLOW_TAU_B: f64 = 2.0 * G * H;

/// Run time of the no-flow repeat, s, for a creeping fluid whose lowest viscosity (at the
/// walls) is `eta_wall` (Pa s): 25 times the slowest viscous decay time of the start-up,
/// `4 H^2 rho / (pi^2 eta_wall)` (the lowest viscosity decays slowest), and at least 5 ms.
/// At eta0 = 100 eta_B, eta_wall = 0.51 eta0 and the decay time is 2.0e-4 s: 5 ms.
fn no_flow_time(eta_wall: f64) -> f64 {
    (25.0 * 4.0 * H * H * RHO0 / (core::f64::consts::PI.powi(2) * eta_wall)).max(5e-3)
}

/// The no-flow repeat of `bingham-poiseuille` (physics.md §B.4): yield stress
/// [`NO_FLOW_TAU_B`] = 2 G H, so the stress `G |y|` stays below tau_B across the slot and a
/// Bingham plastic does not flow; the regularised model creeps, with the centre velocity of
/// order `G H^2 / (2 eta0)`. The metric: e_inf of the SPH profile against the exact creep
/// profile of the regularised model (the quadrature of the main case), over the exact creep
/// centre velocity, within 2 % (the main case's profile target); the exact centre velocity and
/// the measured one are recorded as `reference` and `measured`. Also (particles, steps).
fn no_flow_metric(
    n: usize,
    ratio: f64,
    scheme: &Scheme,
) -> Result<(CaseResult, usize, u64), Box<dyn std::error::Error>> {
    const CASE: &str = "bingham-poiseuille";
    let tag = slot_tag(n, ratio, scheme);
    let model = Cross::bingham_with(ETA_B, NO_FLOW_TAU_B, ratio, CrossMapping::Matched)?;
    let (eta0, eta_inf, k) = (model.eta0(), model.eta_inf(), model.k());
    let gdot = |tau: f64| cross_shear_rate(tau, eta0, eta_inf, k);
    let centre = slot_profile(0.0, gdot);
    let t_end = no_flow_time(G * H / gdot(G * H));
    let (rows, particles, steps) =
        dispatch_2d!(scheme, run_bingham(n, ratio, NO_FLOW_TAU_B, t_end, scheme, BINGHAM_MEAN))?;
    let e_inf = rows.iter().map(|(y, u, _)| (u - slot_profile(*y, gdot)).abs()).fold(0.0, f64::max) / centre;
    let u_max = rows.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
    let mut r = CaseResult::new(CASE, &format!("no_flow_tau2GH_profile_e_inf_over_creep_{tag}"), e_inf, 0.02);
    r.reference = Some(centre);
    r.measured = Some(u_max);
    Ok((r, particles, steps))
}

/// The `power-law-poiseuille` case (physics.md §B.5), n = 0.5 and 1.5, k for u_max = 0.05 m/s,
/// and the Cross slots [`CROSS_SLOTS`] (run for [`CROSS_T`]) against the exact quadrature.
pub(crate) fn power_law(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "power-law-poiseuille";
    let res = opts.resolution.unwrap_or(16).clamp(6, 80);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for (index, t_end) in [(0.5, 0.08), (1.5, 0.08)] {
        // u_max = n/(n+1) (G/k)^(1/n) H^((n+1)/n) = 0.05 m/s.
        let k = G / (0.05 * (index + 1.0) / index / H.powf((index + 1.0) / index)).powf(index);
        let wall_rate = (G * H / k).powf(1.0 / index);
        let eta_wall = k * wall_rate.powf(index - 1.0);
        // n < 1 diverges at the centre line: cap at 20x the wall value (the capped core is
        // 5 % of H wide and changes u_max by 1e-4); n > 1 vanishes there: floor at 1e-3x.
        let (eta_min, eta_max) =
            if index < 1.0 { (1e-3 * eta_wall, 20.0 * eta_wall) } else { (1e-3 * eta_wall, eta_wall) };
        let model = match PowerLaw::new(k, index, eta_min, eta_max) {
            Ok(m) => m,
            Err(e) => return failure(CASE, "model", &e),
        };
        let exact = |y: f64| {
            let p = (index + 1.0) / index;
            index / (index + 1.0) * (G / k).powf(1.0 / index) * (H.powf(p) - y.abs().powf(p))
        };
        let (rows, p, s) = match run_slot::<S, WendlandC4<S>, _>(
            model,
            res,
            t_end,
            &Scheme::default(),
            ViscosityMean::default(),
        ) {
            Ok(r) => r,
            Err(e) => return failure(CASE, "simulation", &*e),
        };
        let u_max = exact(0.0);
        let e_inf = rows.iter().map(|(y, u, _)| (u - exact(*y)).abs()).fold(0.0, f64::max) / u_max;
        let mut r = CaseResult::new(CASE, &format!("profile_e_inf_n{index}_res{res}"), e_inf, 0.02);
        r.reference = Some(u_max);
        out.push(r);
        particles = p;
        steps += s;
    }
    // The Cross slots of physics.md §B.5 (general exponent m, not a Bingham regularisation).
    for (eta0, eta_inf, k, m) in CROSS_SLOTS {
        let model = match Cross::new(eta0, eta_inf, k, m) {
            Ok(c) => c,
            Err(e) => return failure(CASE, "Cross model", &e),
        };
        let (rows, p, s) = match run_slot::<S, WendlandC4<S>, _>(
            model,
            res,
            CROSS_T,
            &Scheme::default(),
            ViscosityMean::default(),
        ) {
            Ok(r) => r,
            Err(e) => return failure(CASE, "Cross simulation", &*e),
        };
        let gdot = |tau: f64| cross_shear_rate_general(tau, eta0, eta_inf, k, m);
        let u_max = slot_profile(0.0, gdot);
        let e_inf =
            rows.iter().map(|(y, u, _)| (u - slot_profile(*y, gdot)).abs()).fold(0.0, f64::max) / u_max;
        let mut r = CaseResult::new(CASE, &format!("profile_e_inf_cross_m{m}_res{res}"), e_inf, 0.02);
        r.reference = Some(u_max);
        out.push(r);
        particles = particles.max(p);
        steps += s;
    }
    stamp(out, particles, steps)
}

/// The Cross slots of `power-law-poiseuille` (physics.md §B.5): `(eta0, eta_inf, K, m)` in
/// Pa s, Pa s, s, 1. Each is shear-thinning from eta0 = 5 Pa s at the centre line to about a
/// tenth of it at the walls (0.61 Pa s for m = 1, 0.50 Pa s for m = 0.5), centre velocity
/// 0.175 and 0.187 m/s.
const CROSS_SLOTS: [(f64, f64, f64, f64); 2] = [(5.0, 0.5, 0.5, 1.0), (5.0, 0.05, 1.0, 0.5)];

/// Run time of the Cross slots, s: ten times the slowest viscous decay time
/// `4 H^2 / (pi^2 nu)` with the walls' viscosity (0.017 and 0.020 s for nu = 0.61e-3 and
/// 0.50e-3 m^2/s), which the start-up from rest is bound by (at 0.02 s the H/8 profiles are
/// still 36 % and 40 % off; at 0.05 s, 7.5 % and 12 % at H/16).
const CROSS_T: f64 = 0.2;

/// Shear rate of the Cross fluid `eta = eta_inf + (eta0 - eta_inf) / (1 + (K gdot)^m)` at
/// shear stress `tau` (Pa), 1/s: the root of `tau = gdot eta(gdot)` by bisection (the stress
/// increases with gdot for `0 < m <= 1`), to 1e-14 relative.
fn cross_shear_rate_general(tau: f64, eta0: f64, eta_inf: f64, k: f64, m: f64) -> f64 {
    let stress = |g: f64| g * (eta_inf + (eta0 - eta_inf) / (1.0 + (k * g).powf(m)));
    if tau <= 0.0 {
        return 0.0;
    }
    // The root lies between the Newtonian eta0 and eta_inf rates.
    let (mut lo, mut hi) = (tau / eta0, tau / eta_inf);
    while hi - lo > 1e-14 * hi {
        let mid = 0.5 * (lo + hi);
        if stress(mid) < tau {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A slot scene in space `S2` with kernel `K` and rheology `R`.
type SlotOf<S2, K, R> = Simulation<S2, K, Tait<<S2 as Space>::Real>, (), R>;

/// The builder of a [`SlotOf`] scene.
type SlotBuilder<S2, K, R> = SimulationBuilder<S2, K, Tait<<S2 as Space>::Real>, (), R>;

/// A slot scene with rheology `R` (f64, Wendland C4).
type Slot<R> = SlotOf<S, WendlandC4<S>, R>;

/// Builds the Bingham slot at `n` particles over the half-width with eta0 = `ratio` eta_B and
/// time-step control `ts`.
fn stiff_slot(
    n: usize,
    ratio: f64,
    ts: TimeStep,
    integration: ViscousIntegration,
) -> Result<Slot<Cross<f64>>, Box<dyn std::error::Error>> {
    let model = Cross::bingham_with(ETA_B, TAU_B, ratio, CrossMapping::Matched)?;
    slot_with(n, 6, model, ts, integration)
}

/// The periodic slot, `n` particles over the half-width and `nx` along x, with any rheology,
/// c = 10 m/s, driven by G (f64, Wendland C4, h/d = 1.15).
fn slot_with<R: Rheology<f64>>(
    n: usize,
    nx: usize,
    model: R,
    ts: TimeStep,
    integration: ViscousIntegration,
) -> Result<Slot<R>, Box<dyn std::error::Error>> {
    let scheme =
        Scheme { implicit_viscosity: integration != ViscousIntegration::Explicit, ..Scheme::default() };
    slot_scheme::<S, WendlandC4<S>, R>(n, nx, model, ts, &scheme)
}

/// [`slot_with`] in any precision, kernel and scheme.
fn slot_scheme<S: Space, K: FromSmoothingLength<S>, R: Rheology<S::Real>>(
    n: usize,
    nx: usize,
    model: R,
    ts: TimeStep,
    scheme: &Scheme,
) -> Result<SlotOf<S, K, R>, Box<dyn std::error::Error>> {
    Ok(slot_builder::<S, K, R>(n, nx, model, ts, scheme, 0.0)?.build()?)
}

/// The builder of [`slot_scheme`], for settings the scheme does not carry, with each fluid
/// particle moved off its lattice site by up to `jitter` d along each axis (a fixed
/// pseudo-random sequence, the same every run; 0 keeps the lattice).
fn slot_builder<S: Space, K: FromSmoothingLength<S>, R: Rheology<S::Real>>(
    n: usize,
    nx: usize,
    model: R,
    ts: TimeStep,
    scheme: &Scheme,
    jitter: f64,
) -> Result<SlotBuilder<S, K, R>, Box<dyn std::error::Error>> {
    let d = H / n as f64;
    let lx = nx as f64 * d;
    let zero = vec2::<S>(0.0, 0.0);
    let dr = S::Real::from_f64(d);
    let mut fluid = lattice::cell_centred_lattice::<S>(zero, [nx, 2 * n, 1], dr);
    if jitter != 0.0 {
        // A linear congruential sequence (Knuth's MMIX constants), uniform in [-1, 1).
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        };
        for x in &mut fluid {
            let (jx, jy) = (next(), next());
            *x += vec2::<S>(jitter * d * jx, jitter * d * jy);
        }
    }
    let layers = scheme.wall_layers(d)?;
    let faces = Faces { closed: [[false, false], [true, true], [false, false]] };
    let walls = box_walls::<S>(zero, vec2::<S>(lx, 2.0 * H), dr, layers, faces)?;
    let periodic = Periodicity::new(zero, vec2::<S>(lx, 1.0), [true, false, false])?;
    Ok(SimulationBuilder::<S>::new(d)
        .kernel::<K>()
        .smoothing_ratio(scheme.h_ratio)
        .density_mode(scheme.density_mode(100))
        .reference_density(RHO0)
        .sound_speed(10.0)
        .rheology(model)
        .gravity(vec2::<S>(GX, 0.0))
        .periodic(periodic)
        .time_step(ts)
        .viscous_integration(scheme.viscous_integration())
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls)?))
}

/// The `bingham-poiseuille` error of `scheme` at `n` particles across the half-width, with
/// eta0 = `ratio` eta_B, for the run-time against error runner: e_inf of the profile over the
/// exact plug velocity at t = 0.05 s, with the library's default pair viscosity (geometric;
/// the case itself takes [`BINGHAM_MEAN`]); also (particles, steps).
pub(crate) fn pareto_error(
    n: usize,
    ratio: f64,
    scheme: &Scheme,
) -> Result<(f64, usize, u64), Box<dyn std::error::Error>> {
    let exact = Cross::bingham_with(ETA_B, TAU_B, ratio, CrossMapping::Matched)?;
    let (eta0, eta_inf, k) = (exact.eta0(), exact.eta_inf(), exact.k());
    let gdot = |tau: f64| cross_shear_rate(tau, eta0, eta_inf, k);
    let plug = slot_profile(0.0, gdot);
    let (rows, particles, steps) =
        dispatch_2d!(scheme, run_bingham(n, ratio, TAU_B, 0.05, scheme, ViscosityMean::default()))?;
    let e = rows.iter().map(|(y, u, _)| (u - slot_profile(*y, gdot)).abs()).fold(0.0, f64::max) / plug;
    Ok((e, particles, steps))
}

/// The `viscous-stiffness` stress case (physics.md §C.2): eta0 / eta_B = 1e3, 1e4, 1e5 with
/// adaptive dt stay stable (no blow-up, eta within [eta_B, eta0], speed bounded by the
/// Newtonian eta_B profile) for `steps` steps; a fixed dt twice the viscous limit is refused by
/// the builder; with the check switched off a Newtonian eta0 fluid blows up (at 2x the limit,
/// the smallest factor tried) and the blow-up is reported. The same three ratios with implicit
/// viscosity ([`ViscousIntegration::implicit`]) stay stable with every step at the acoustic dt.
pub(crate) fn stiffness(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "viscous-stiffness";
    let n = opts.resolution.unwrap_or(6).clamp(4, 40);
    let steps = 3000;
    let mut out = Vec::new();
    let mut total_steps = 0;
    // The fastest any of these slots can flow: the Newtonian eta_B profile's centre value.
    let newtonian_peak = G * H * H / (2.0 * ETA_B);
    for ratio in [1e3, 1e4, 1e5] {
        let mut sim = match stiff_slot(n, ratio, TimeStep::default(), ViscousIntegration::Explicit) {
            Ok(s) => s,
            Err(e) => return failure(CASE, "build", &*e),
        };
        let mut failed = 0.0;
        for _ in 0..steps {
            if sim.step().is_err() {
                failed = 1.0;
                break;
            }
        }
        total_steps += sim.steps();
        crate::note_state(sim.state_hash());
        let (outside, vmax) = slot_bounds(&sim, ratio);
        out.push(CaseResult::new(CASE, &format!("blow_up_ratio_{ratio:e}"), failed, 0.0));
        out.push(CaseResult::new(CASE, &format!("eta_outside_bounds_ratio_{ratio:e}"), outside as f64, 0.0));
        out.push(CaseResult::new(
            CASE,
            &format!("max_speed_over_newtonian_peak_ratio_{ratio:e}"),
            vmax / newtonian_peak,
            1.0,
        ));
    }
    match implicit_stiffness(n, steps, &mut out) {
        Ok(taken) => total_steps += taken,
        Err(e) => return failure(CASE, "build", &*e),
    }
    // Negative control at eta0 = 1e3 eta_B.
    let limit = match stiff_slot(n, 1e3, TimeStep::default(), ViscousIntegration::Explicit) {
        Ok(s) => s.limits().viscous,
        Err(e) => return failure(CASE, "build", &*e),
    };
    let refused = matches!(
        stiff_slot(n, 1e3, TimeStep::Fixed(2.0 * limit), ViscousIntegration::Explicit).map_err(|e| e.to_string()),
        Err(msg) if msg.contains("viscous")
    );
    out.push(CaseResult::new(CASE, "fixed_dt_2x_viscous_limit_accepted", f64::from(u8::from(!refused)), 0.0));
    // With the check off. The Cross fluid does not blow up even at 8x the limit: the unstable
    // short-wave modes shear, which thins the fluid towards eta_B and stabilises them (the
    // run is then merely wrong). A Newtonian fluid at eta0 shows what the limit prevents: the
    // smallest multiple (2, 3, 4, 6, 8) that blows up within 20,000 steps, and whether the
    // blow-up is reported as a `StepError`. The slot is uniform along x, so round-off alone
    // never excites the checkerboard mode that sets the stability bound (only modes across the
    // slot, stable to 3x Morris's 0.125); a 1e-9 m/s random velocity field excites every mode,
    // as any real flow does.
    let newtonian = match sph_sim::rheology::Newtonian::new(ETA_B * 1e3) {
        Ok(m) => m,
        Err(e) => return failure(CASE, "model", &e),
    };
    let mut blew_at = None;
    for factor in [2.0, 3.0, 4.0, 6.0, 8.0] {
        let mut unchecked = match slot_with(
            n,
            6,
            newtonian,
            TimeStep::FixedUnchecked(factor * limit),
            ViscousIntegration::Explicit,
        ) {
            Ok(s) => s,
            Err(e) => return failure(CASE, "build", &*e),
        };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut noise = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e-9
        };
        for v in unchecked.fluid_columns_mut().vel.iter_mut() {
            *v += DVec2::new(noise(), noise());
        }
        let detected = (0..20_000).any(|_| unchecked.step().is_err());
        total_steps += unchecked.steps();
        crate::note_state(unchecked.state_hash());
        if detected {
            blew_at = Some((factor, unchecked.steps()));
            break;
        }
    }
    // The limit is 0.6 of the operator's exact bound (`VISCOUS_SAFETY`), so 2x (1.2 times the
    // bound) must blow up; the metric asks that some factor up to 8 blows up and that the
    // blow-up is reported, and `measured` records the smallest factor that did.
    let mut r = CaseResult::new(
        CASE,
        "newtonian_eta0_2x_limit_unchecked_no_reported_blow_up",
        f64::from(u8::from(blew_at.is_none_or(|(f, _)| f > 2.0))),
        0.0,
    );
    r.measured = blew_at.map(|(f, _)| f);
    out.push(r);
    stamp(out, 0, total_steps)
}

/// The particles of a Bingham slot with eta0 = `ratio` eta_B whose viscosity lies outside
/// [eta_B, eta0] (to 1e-12), and the largest fluid speed, m/s.
fn slot_bounds(sim: &Slot<Cross<f64>>, ratio: f64) -> (usize, f64) {
    let eta0 = ETA_B * ratio;
    let outside = sim
        .viscosities()
        .iter()
        .filter(|&&e| !(e >= ETA_B * (1.0 - 1e-12) && e <= eta0 * (1.0 + 1e-12)))
        .count();
    (outside, sim.fluid().vel().iter().map(|v| v.length()).fold(0.0, f64::max))
}

/// The implicit half of `viscous-stiffness`: eta0 / eta_B = 1e3, 1e4, 1e5 with implicit
/// viscosity at the acoustic dt (no viscous limit) for `steps` steps: no blow-up, eta within
/// [eta_B, eta0], speed bounded, every step's dt the acoustic limit. Returns the steps taken.
fn implicit_stiffness(
    n: usize,
    steps: usize,
    out: &mut Vec<CaseResult>,
) -> Result<u64, Box<dyn std::error::Error>> {
    const CASE: &str = "viscous-stiffness";
    let newtonian_peak = G * H * H / (2.0 * ETA_B);
    let mut total_steps = 0;
    for ratio in [1e3, 1e4, 1e5] {
        let mut sim = stiff_slot(n, ratio, TimeStep::default(), ViscousIntegration::implicit())?;
        let (mut failed, mut not_acoustic) = (0.0, 0usize);
        for _ in 0..steps {
            if let Ok(r) = sim.step() {
                not_acoustic += usize::from(r.limit != sph_sim::Limit::Acoustic);
            } else {
                failed = 1.0;
                break;
            }
        }
        total_steps += sim.steps();
        crate::note_state(sim.state_hash());
        let (outside, vmax) = slot_bounds(&sim, ratio);
        out.push(CaseResult::new(CASE, &format!("implicit_blow_up_ratio_{ratio:e}"), failed, 0.0));
        out.push(CaseResult::new(
            CASE,
            &format!("implicit_steps_not_at_acoustic_dt_ratio_{ratio:e}"),
            not_acoustic as f64,
            0.0,
        ));
        out.push(CaseResult::new(
            CASE,
            &format!("implicit_eta_outside_bounds_ratio_{ratio:e}"),
            outside as f64,
            0.0,
        ));
        out.push(CaseResult::new(
            CASE,
            &format!("implicit_max_speed_over_newtonian_peak_ratio_{ratio:e}"),
            vmax / newtonian_peak,
            1.0,
        ));
    }
    Ok(total_steps)
}

/// The `yield-stress-sweep` stress case (physics.md §C.1): a 2D slag block (rho 2600, eta_B
/// 0.1 Pa s, Cross with eta0 = 1000 eta_B, no surface tension) released on a ribbed floor
/// under gravity tilted 30 degrees (an inclined ribbed wall; ribs 3 d square, every 1.5 block
/// widths), for tau_B = 0, 0.2, 2, 20, 50,
/// 200 Pa. Each run must stay finite with eta in [eta_B, eta0]; the retained fraction (fluid
/// still behind the first rib after 0.1 s) must not decrease as tau_B grows.
pub(crate) fn yield_sweep(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "yield-stress-sweep";
    let n = opts.resolution.unwrap_or(12).clamp(4, 60);
    let mut out = Vec::new();
    let mut retained = Vec::new();
    let mut total_steps = 0;
    let mut particles = 0;
    for tau in [0.0, 0.2, 2.0, 20.0, 50.0, 200.0] {
        match ribbed_drop(Ribbed::new(n, tau)) {
            Ok(run) => {
                out.push(CaseResult::new(
                    CASE,
                    &format!("eta_outside_bounds_tau{tau}"),
                    run.outside as f64,
                    0.0,
                ));
                retained.push((tau, run.retained));
                total_steps += run.steps;
                particles = run.particles;
            }
            Err(e) => {
                out.push(CaseResult::new(CASE, &format!("run_failed_tau{tau}: {e}"), f64::INFINITY, 0.0));
            }
        }
    }
    let decreases = retained.windows(2).filter(|w| w[1].1 < w[0].1).count();
    let mut r = CaseResult::new(CASE, "retained_fraction_decreases_with_tau", decreases as f64, 0.0);
    r.measured = retained.last().map(|l| l.1);
    r.reference = retained.first().map(|f| f.1);
    out.push(r);
    stamp(out, particles, total_steps)
}

/// What one ribbed-floor run ([`ribbed_drop`]) measured.
pub(crate) struct RibbedRun {
    /// The smallest step taken, s.
    pub smallest_dt: f64,
    /// Fraction of the fluid still behind the first rib after 0.1 s.
    pub retained: f64,
    /// The front after 0.1 s: the 95th percentile of the fluid's x (single spray particles
    /// left out), m.
    pub front: f64,
    /// Particles with eta outside [eta_B, eta0].
    pub outside: usize,
    /// Fluid particles.
    pub particles: usize,
    /// Steps run.
    pub steps: u64,
    /// The final state's hash.
    pub hash: u64,
    /// Final fluid positions, m.
    pub positions: Vec<DVec2>,
    /// Spacing d, m.
    pub spacing: f64,
}

/// The settings of one ribbed-floor run ([`ribbed_drop`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ribbed {
    /// Particles over the block width.
    pub n: usize,
    /// Yield stress, Pa.
    pub tau_b: f64,
    /// Sound speed, m/s (20 in the sweep).
    pub sound: f64,
    /// Threads.
    pub par: sph_sim::core::Par,
    /// Displacement of the first particle along x, m (0: none).
    pub perturb: f64,
    /// Monaghan artificial viscosity alpha (0.02 in the sweep). Its kinematic viscosity is
    /// about `alpha c h / 8` in 2D, so at a fixed alpha it grows with the sound speed.
    pub artificial: f64,
    /// Upper bound on the adaptive time step, s (`f64::INFINITY` in the sweep): runs at
    /// several sound speeds share one dt with it.
    pub max_dt: f64,
    /// The step's coupling (the default scheme in the sweep).
    pub time_scheme: sph_sim::TimeScheme,
}

impl Ribbed {
    /// The sweep's settings at `n` particles across and yield stress `tau_b` (Pa).
    pub(crate) fn new(n: usize, tau_b: f64) -> Self {
        Self {
            n,
            tau_b,
            sound: 20.0,
            par: sph_sim::core::Par::Rayon,
            perturb: 0.0,
            artificial: 0.02,
            max_dt: f64::INFINITY,
            time_scheme: sph_sim::TimeScheme::KickDriftKick,
        }
    }
}

/// One ribbed-floor run of the slag block (see [`yield_sweep`]).
pub(crate) fn ribbed_drop(spec: Ribbed) -> Result<RibbedRun, Box<dyn std::error::Error>> {
    let Ribbed { n, tau_b, sound, par, perturb, artificial, max_dt, time_scheme } = spec;
    let width = 5e-3;
    let d = width / n as f64;
    let (eta_b, rho) = (0.1, 2600.0);
    let mut block = lattice::cell_centred_lattice::<S>(DVec2::new(0.0, 0.0), [n, n / 2 + 1, 1], d);
    block[0].x += perturb;
    let length = 6.0 * width;
    let floor = box_walls::<S>(
        DVec2::ZERO,
        DVec2::new(length, 4.0 * width),
        d,
        3,
        Faces { closed: [[true, false], [true, false], [false, false]] },
    )?;
    // Ribs: 3 d high and long (solid to the kernel support), every 1.5 block widths.
    let mut ribs = Vec::new();
    let mut x0 = 1.5 * width;
    while x0 + 3.0 * d < length {
        for i in 0..3 {
            for j in 0..3 {
                ribs.push(DVec2::new(x0 + (f64::from(i) + 0.5) * d, (f64::from(j) + 0.5) * d));
            }
        }
        x0 += 1.5 * width;
    }
    let first_rib_end = 1.5 * width + 3.0 * d;
    let model = Cross::bingham_with(eta_b, tau_b, 1000.0, CrossMapping::Matched)?;
    let g = 9.81;
    let angle = 30f64.to_radians();
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(rho)
        .sound_speed(sound)
        .par(par)
        .rheology(model)
        .gravity(DVec2::new(g * angle.sin(), -g * angle.cos()))
        .negative_pressure(sph_sim::NegativePressure::ClampToZero)
        // The impacts on the ribs need it as the dam break does (without it tau_B = 0 blows up
        // at step 5896 at 6 particles across).
        .artificial_viscosity(artificial)
        .time_step(sph_sim::TimeStep::Adaptive { safety: 1.0, max: max_dt })
        .time_scheme(time_scheme)
        .fluid_positions(&block)
        .wall(WallSet::new(floor)?)
        .wall(WallSet::new(ribs)?)
        .build()?;
    let mut smallest_dt = f64::INFINITY;
    sim.run_until(0.1, |_, report| {
        smallest_dt = smallest_dt.min(report.dt);
        core::ops::ControlFlow::Continue(())
    })?;
    let hash = sim.state_hash();
    crate::note_state(hash);
    let f = sim.fluid();
    let kept = f.pos().iter().filter(|x| x.x < first_rib_end).count();
    let eta0 = eta_b * 1000.0;
    let outside = sim
        .viscosities()
        .iter()
        .filter(|&&e| !(e >= eta_b * (1.0 - 1e-12) && e <= eta0 * (1.0 + 1e-12)))
        .count();
    Ok(RibbedRun {
        smallest_dt,
        retained: kept as f64 / f.len() as f64,
        front: {
            let mut x: Vec<f64> = f.pos().iter().map(|x| x.x).collect();
            x.sort_by(f64::total_cmp);
            x[(0.95 * (x.len() - 1) as f64).round() as usize]
        },
        outside,
        particles: f.len(),
        steps: sim.steps(),
        hash,
        positions: f.pos().to_vec(),
        spacing: d,
    })
}

/// The pair-viscosity means of the `viscosity-contrast` stress case and their metric names.
const MEANS: [(ViscosityMean, &str); 5] = [
    (ViscosityMean::Own, "own"),
    (ViscosityMean::Arithmetic, "arithmetic"),
    (ViscosityMean::Harmonic, "harmonic"),
    (ViscosityMean::Geometric, "geometric"),
    (ViscosityMean::PairRate, "pair_rate"),
];

/// eta0 / eta_B of `viscosity-contrast`: the paper's regularisation (physics.md §D.2), a
/// contrast of 1e3 between the plug and the yielded fluid.
const CONTRAST_RATIO: f64 = 1e3;

/// Largest accepted zig-zag of the row profiles of `viscosity-contrast`: log10 eta, decades
/// (0.01: a 2.3 % alternation), and the velocity, over the exact plug velocity (1 %, the plug
/// target of `bingham-poiseuille`).
const ZIGZAG_BOUND: f64 = 0.01;

/// Off-lattice amplitude of the disordered start of `viscosity-contrast`, in d per axis.
const CONTRAST_JITTER: f64 = 0.1;

/// The largest zig-zag of a row profile `(row, value)` (rows in ascending `y`): on each side of
/// the centre line, a row whose value is a local extremum along the rows contributes the
/// smaller of its two steps; a profile monotone on each side gives 0, a checkerboard across
/// rows its amplitude.
fn zigzag(profile: &[(i64, f64)]) -> f64 {
    let mut z = 0.0f64;
    for upper in [false, true] {
        let side: Vec<f64> = profile.iter().filter(|p| (p.0 >= 0) == upper).map(|p| p.1).collect();
        for w in side.windows(3) {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            if a * b < 0.0 {
                z = z.max(a.abs().min(b.abs()));
            }
        }
    }
    z
}

/// Row means of `value` over the particles of `rows` `(y, u, eta)`, by row `floor(y / d)`.
fn row_means(rows: &[(f64, f64, f64)], d: f64, value: impl Fn(&(f64, f64, f64)) -> f64) -> Vec<(i64, f64)> {
    let mut by_row: std::collections::BTreeMap<i64, (f64, usize)> = std::collections::BTreeMap::new();
    for r in rows {
        let e = by_row.entry((r.0 / d).floor() as i64).or_insert((0.0, 0));
        e.0 += value(r);
        e.1 += 1;
    }
    by_row.into_iter().map(|(k, (s, c))| (k, s / c as f64)).collect()
}

/// The `viscosity-contrast` stress case (physics.md §C.7): a plug at eta0 next to yielded
/// fluid at eta_B, in the Bingham slot of `bingham-poiseuille` (tau_B = 25 Pa,
/// eta0 = [`CONTRAST_RATIO`] eta_B, matched K, implicit viscosity, `resolution` particles
/// across the half-width, default 12, steady at 0.05 s), once for each pair-viscosity mean
/// ([`ViscosityMean`]: the paper's own-particle eta_i, arithmetic, harmonic, geometric, and
/// the model's viscosity at the pair's own shear rate), each
/// from the lattice and from a disordered start (each particle off its site by up to
/// [`CONTRAST_JITTER`] d per axis; metrics `..._disordered`). Each run: eta stays within
/// [eta_B, eta0] (count outside, 0 accepted); no checkerboard across the rows: the zig-zag
/// ([`zigzag`]) of the row means of log10 eta (decades) and of the velocity (over the exact
/// plug velocity) below [`ZIGZAG_BOUND`]. Reported beside them: the plug velocity over the
/// exact regularised one, less 1 (signed), and the largest deviation of one particle's log10
/// eta from its row's mean (decades), the particle-scale roughness of the viscosity field.
pub(crate) fn contrast(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "viscosity-contrast";
    let n = opts.resolution.unwrap_or(12).clamp(6, 48);
    let scheme = Scheme { implicit_viscosity: true, ..Scheme::default() };
    let model = match Cross::bingham_with(ETA_B, TAU_B, CONTRAST_RATIO, CrossMapping::Matched) {
        Ok(m) => m,
        Err(e) => return failure(CASE, "model", &e),
    };
    let (eta0, eta_inf, k) = (model.eta0(), model.eta_inf(), model.k());
    let plug_exact = slot_profile(0.0, |tau| cross_shear_rate(tau, eta0, eta_inf, k));
    let d = H / n as f64;
    let y0 = TAU_B / G;
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for (jitter, start) in [(0.0, ""), (CONTRAST_JITTER, "_disordered")] {
        for (mean, name) in MEANS {
            let tag = format!("{name}{start}");
            let run = (|| -> Result<_, Box<dyn std::error::Error>> {
                let mut sim =
                    slot_builder::<S, WendlandC4<S>, _>(n, 8, model, TimeStep::default(), &scheme, jitter)?
                        .viscosity_mean(mean)
                        .build()?;
                sim.run_until(0.05, |_, _| core::ops::ControlFlow::Continue(()))?;
                crate::note_state(sim.state_hash());
                let f = sim.fluid();
                let rows: Vec<(f64, f64, f64)> = f
                    .pos()
                    .iter()
                    .zip(f.vel())
                    .zip(sim.viscosities())
                    .map(|((x, v), e)| (x.y - H, v.x, *e))
                    .collect();
                let count = f.len() + sim.wall(0).map_or(0, sph_sim::core::Particles::len);
                Ok((rows, count, sim.steps()))
            })();
            let (rows, np, ns) = match run {
                Ok(r) => r,
                Err(e) => {
                    out.extend(failure(CASE, &tag, &*e));
                    continue;
                }
            };
            particles = particles.max(np);
            steps += ns;
            // A relative margin of 1e-12 for the round-off of the model's own bounds.
            let inside = |e: f64| e >= eta_inf * (1.0 - 1e-12) && e <= eta0 * (1.0 + 1e-12);
            let outside = rows.iter().filter(|r| !inside(r.2)).count();
            let log_eta = row_means(&rows, d, |r| r.2.log10());
            let speed = row_means(&rows, d, |r| r.1 / plug_exact);
            let core: Vec<f64> = rows.iter().filter(|r| r.0.abs() < 0.5 * y0).map(|r| r.1).collect();
            let plug = core.iter().sum::<f64>() / core.len().max(1) as f64;
            let roughness = rows
                .iter()
                .map(|r| {
                    let row = (r.0 / d).floor() as i64;
                    let m = log_eta.iter().find(|m| m.0 == row).map_or(f64::NAN, |m| m.1);
                    (r.2.log10() - m).abs()
                })
                .fold(0.0, f64::max);
            out.push(CaseResult::new(CASE, &format!("eta_outside_bounds_{tag}"), outside as f64, 0.0));
            out.push(CaseResult::new(
                CASE,
                &format!("eta_row_zigzag_decades_{tag}"),
                zigzag(&log_eta),
                ZIGZAG_BOUND,
            ));
            out.push(CaseResult::new(
                CASE,
                &format!("velocity_row_zigzag_over_plug_{tag}"),
                zigzag(&speed),
                ZIGZAG_BOUND,
            ));
            out.push(CaseResult::reported(
                CASE,
                &format!("plug_velocity_rel_{tag}_reported"),
                plug / plug_exact - 1.0,
            ));
            out.push(CaseResult::reported(
                CASE,
                &format!("eta_particle_roughness_decades_{tag}_reported"),
                roughness,
            ));
        }
    }
    stamp(out, particles, steps)
}

#[cfg(test)]
mod tests {
    use super::{cross_shear_rate, cross_shear_rate_general, zigzag};

    #[test]
    fn the_general_cross_inversion_matches_the_m1_closed_form_and_inverts_the_stress() {
        for tau in [1e-3, 0.5, 25.0, 50.0, 1e4] {
            let closed = cross_shear_rate(tau, 5.0, 0.5, 0.5);
            let general = cross_shear_rate_general(tau, 5.0, 0.5, 0.5, 1.0);
            // The closed form loses digits to cancellation at small tau (its `b = K tau - eta0`
            // is near -eta0 and the root adds sqrt(b^2 + ...) to it): 1e-13 relative at 1e-3 Pa.
            assert!((general - closed).abs() <= 1e-9 * closed, "{tau}: {general} vs {closed}");
            let g = cross_shear_rate_general(tau, 5.0, 0.05, 1.0, 0.5);
            let back = g * (0.05 + (5.0 - 0.05) / (1.0 + g.sqrt()));
            assert!((back - tau).abs() <= 1e-12 * tau, "{tau}: {back}");
        }
        assert_eq!(cross_shear_rate_general(0.0, 5.0, 0.05, 1.0, 0.5), 0.0);
    }

    #[test]
    fn the_zigzag_is_zero_for_monotone_sides_and_the_amplitude_for_a_checkerboard() {
        // A profile peaked at the centre line (rows -3..=2), monotone on each side: 0.
        let peaked: Vec<(i64, f64)> = (-3..=2).map(|k| (k, -((k as f64) + 0.5).abs())).collect();
        assert_eq!(zigzag(&peaked), 0.0);
        // A checkerboard across the rows, +-0.05: every step 0.1, reversing at every row.
        let checker: Vec<(i64, f64)> = (-4..=3).map(|k| (k, if k % 2 == 0 { 0.05 } else { -0.05 })).collect();
        assert!((zigzag(&checker) - 0.1).abs() < 1e-12, "{}", zigzag(&checker));
    }
}
