//! The backward-Euler viscous solve of
//! [`ViscousIntegration::Implicit`](crate::ViscousIntegration::Implicit) (physics.md §A.6).
//!
//! The system, per fluid particle `i` and velocity component (the same scalar operator acts
//! on every component):
//!
//! ```text
//! v_i (1 + dt sum_j c_ij + dt sum_k c_ik) - dt sum_j c_ij v_j + dt sum_k c_ik t_k(v)
//!     = v_i** + dt sum_k c_ik g_k
//! t_k(v) = sum_f beta_kf v_f,  beta_kf = W_kf / sum_f W_kf     (Adami walls)
//! g_k = 2 v_wall (Adami wall particle with fluid in its support), v_wall otherwise
//! ```
//!
//! with `c_ij` the Morris coefficients of the explicit operator (fluid pairs `j`, no-slip wall
//! particles `k`), so that `v_w = g_k - t_k(v)` is the no-slip wall velocity of Adami et al.
//! (2012) evaluated at the new velocities. The coefficients are computed once per step and
//! stored per pair; each BiCGSTAB iteration then costs two sweeps over the stored pairs.

use sph_boundary::{Slip, WallTreatment};
use sph_core::{Csr, NeighborList, Par, Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::StepError;
use crate::forces::pair_viscosity;
use crate::sim::Simulation;

/// One wall set's part of the implicit operator.
#[derive(Debug)]
pub(crate) struct WallSystem<S: Space> {
    /// `dt c_ik` per fluid-to-wall pair, aligned with the wall's `from_fluid` list (empty for a
    /// free-slip wall, which does not enter the viscous term).
    coef: Vec<S::Real>,
    /// Fluid particle (row) of each fluid-to-wall pair.
    rows: Vec<u32>,
    /// `beta_kf` per wall-to-fluid pair, aligned with `to_fluid` (empty unless extrapolated).
    beta: Vec<S::Real>,
    /// Wall particle (row) of each wall-to-fluid pair.
    beta_rows: Vec<u32>,
    /// `sum_f W_kf` per wall particle.
    weight: Vec<S::Real>,
    /// `g_k` per wall particle, m/s.
    fixed: Vec<S::Vector>,
    /// `t_k` of the current iterate per wall particle, m/s.
    tilde: Vec<S::Vector>,
    /// Whether the wall velocity is extrapolated from the fluid (Adami walls).
    extrapolated: bool,
}

impl<S: Space> Default for WallSystem<S> {
    fn default() -> Self {
        Self {
            coef: Vec::new(),
            rows: Vec::new(),
            beta: Vec::new(),
            beta_rows: Vec::new(),
            weight: Vec::new(),
            fixed: Vec::new(),
            tilde: Vec::new(),
            extrapolated: false,
        }
    }
}

/// The assembled operator and the BiCGSTAB vectors, kept between steps so that a step
/// allocates nothing once the sizes have settled.
#[derive(Debug)]
pub(crate) struct ImplicitSystem<S: Space> {
    /// `dt c_ij` per fluid pair, aligned with the fluid neighbor list.
    coef: Vec<S::Real>,
    /// Row of each fluid pair.
    rows: Vec<u32>,
    /// Diagonal `1 + dt sum_j c_ij + dt sum_k c_ik` per fluid particle.
    diag: Vec<S::Real>,
    walls: Vec<WallSystem<S>>,
    krylov: Krylov<S::Vector>,
    /// The last solve's velocity change `v - v**` per fluid particle (the next solve's warm
    /// start); empty after particles were added or removed.
    previous: Vec<S::Vector>,
    /// `v**` of the current solve.
    start: Vec<S::Vector>,
}

impl<S: Space> ImplicitSystem<S> {
    /// Drops the warm start (the particle set changed).
    pub(crate) fn forget(&mut self) {
        self.previous.clear();
    }
}

impl<S: Space> Default for ImplicitSystem<S> {
    fn default() -> Self {
        Self {
            coef: Vec::new(),
            rows: Vec::new(),
            diag: Vec::new(),
            walls: Vec::new(),
            krylov: Krylov::default(),
            previous: Vec::new(),
            start: Vec::new(),
        }
    }
}

/// BiCGSTAB work vectors.
#[derive(Debug)]
struct Krylov<V> {
    b: Vec<V>,
    r: Vec<V>,
    rhat: Vec<V>,
    p: Vec<V>,
    v: Vec<V>,
    phat: Vec<V>,
    shat: Vec<V>,
    t: Vec<V>,
}

impl<V> Default for Krylov<V> {
    fn default() -> Self {
        Self {
            b: Vec::new(),
            r: Vec::new(),
            rhat: Vec::new(),
            p: Vec::new(),
            v: Vec::new(),
            phat: Vec::new(),
            shat: Vec::new(),
            t: Vec::new(),
        }
    }
}

impl<V: Vector> Krylov<V> {
    fn resize(&mut self, n: usize) {
        for x in [
            &mut self.b,
            &mut self.r,
            &mut self.rhat,
            &mut self.p,
            &mut self.v,
            &mut self.phat,
            &mut self.shat,
            &mut self.t,
        ] {
            // Every entry is written before it is read (b, r, t by the sweeps; rhat, p, v at
            // the start of the solve; phat, shat before use): only the length matters.
            x.resize(n, V::ZERO);
        }
    }
}

/// The row index of every pair of `list`, in pair order.
fn fill_rows(list: &Csr, rows: &mut Vec<u32>) {
    rows.clear();
    for (i, w) in list.offsets().windows(2).enumerate() {
        rows.extend(core::iter::repeat_n(i as u32, w[1] - w[0]));
    }
}

/// Inputs of one pair coefficient that do not change within a step.
struct PairScale<S: Space> {
    /// dt (s) times the lattice factor kappa_v.
    dt_kappa: S::Real,
    /// Morris regulariser 0.01 h^2, m^2.
    eps: S::Real,
}

impl<S: Space> PairScale<S> {
    /// `dt c_ij = -dt kappa_v eta_ij (V_i^2 + V_j^2) F_ij r^2 / ((r^2 + eps) m_i)` (1), zero
    /// for coincident particles, as in the explicit sum.
    #[inline]
    fn coefficient<K: Kernel<S>>(
        &self,
        kernel: &K,
        x_ij: S::Vector,
        vv_i: S::Real,
        vv_j: S::Real,
        m_i: S::Real,
        eta: S::Real,
    ) -> S::Real {
        let r2 = x_ij.length_squared();
        if r2 == S::Real::ZERO {
            return S::Real::ZERO;
        }
        let fac = kernel.grad_factor(r2.sqrt());
        -(self.dt_kappa * eta * (vv_i + vv_j) * fac * r2 / (r2 + self.eps)) / m_i
    }
}

/// `2`-norm squared over all components, accumulated in f64.
fn norm2<V: Vector>(a: &[V]) -> f64 {
    a.iter().map(|x| x.length_squared().to_f64()).sum()
}

/// Inner product over all components, accumulated in f64.
fn dot<V: Vector>(a: &[V], b: &[V]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(*y).to_f64()).sum()
}

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: sph_core::Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    /// The implicit part of a step (a no-op for explicit viscosity): the viscous solve, then
    /// the shear rates and viscosities of the solved velocities (lagged into the next step's
    /// solve; the wall velocities are extrapolated from them first), so that a steady state
    /// is the explicit scheme's. Returns the iterations and the relative residual.
    pub(crate) fn implicit_viscous_step(&mut self, step: u64, dt: f64) -> Result<(u32, f64), StepError> {
        if self.params.implicit.is_none() {
            return Ok((0, 0.0));
        }
        let clock = std::time::Instant::now();
        let solved = self.solve_viscous(step, dt)?;
        self.stage_times.viscous_solve += clock.elapsed().as_secs_f64();
        if !R::CONSTANT {
            let clock = std::time::Instant::now();
            self.update_walls();
            self.update_viscosity();
            self.stage_times.viscosity += clock.elapsed().as_secs_f64();
        }
        Ok(solved)
    }

    /// Solves the backward-Euler viscous step of length `dt` (s) for the fluid velocities in
    /// place (a no-op for explicit viscosity). Returns the iterations and the relative
    /// residual reached.
    fn solve_viscous(&mut self, step: u64, dt: f64) -> Result<(u32, f64), StepError> {
        let Some((tolerance, max_iterations)) = self.params.implicit else {
            return Ok((0, 0.0));
        };
        let n = self.fluid.len();
        if n == 0 {
            return Ok((0, 0.0));
        }
        self.assemble_viscous(dt);
        let par = self.params.par;
        let mut sys = core::mem::take(&mut self.implicit);
        let ImplicitSystem { coef, diag, walls: wall_systems, krylov, previous, start, .. } = &mut sys;
        krylov.resize(n);
        let walls = &self.walls;
        let neighbors = &self.neighbors;
        // b = v** + dt sum_k c_ik g_k.
        {
            let vel = self.fluid.vel();
            let ws = &*wall_systems;
            par.for_each_mut(&mut krylov.b, |i, b| {
                let mut sum = vel[i];
                for (w, sys) in walls.iter().zip(ws) {
                    if sys.coef.is_empty() {
                        continue;
                    }
                    let start = w.from_fluid.offsets()[i];
                    for (q, &k) in w.from_fluid.neighbors(i).iter().enumerate() {
                        sum += sys.fixed[k as usize] * sys.coef[start + q];
                    }
                }
                *b = sum;
            });
        }
        let mut apply = |x: &[S::Vector], ws: &mut [WallSystem<S>], y: &mut [S::Vector]| {
            for (w, sys) in walls.iter().zip(ws.iter_mut()) {
                if !sys.extrapolated || sys.coef.is_empty() {
                    continue;
                }
                let (beta, to_fluid) = (&sys.beta, &w.to_fluid);
                par.for_each_mut(&mut sys.tilde, |k, t| {
                    let start = to_fluid.offsets()[k];
                    let mut sum = S::Vector::ZERO;
                    for (q, &f) in to_fluid.neighbors(k).iter().enumerate() {
                        sum += x[f as usize] * beta[start + q];
                    }
                    *t = sum;
                });
            }
            let ws = &*ws;
            par.for_each_mut(y, |i, out| {
                let start = neighbors.offsets()[i];
                let mut sum = x[i] * diag[i];
                for (q, &j) in neighbors.neighbors(i).iter().enumerate() {
                    sum -= x[j as usize] * coef[start + q];
                }
                for (w, sys) in walls.iter().zip(ws) {
                    if !sys.extrapolated || sys.coef.is_empty() {
                        continue;
                    }
                    let start = w.from_fluid.offsets()[i];
                    for (q, &k) in w.from_fluid.neighbors(i).iter().enumerate() {
                        sum += sys.tilde[k as usize] * sys.coef[start + q];
                    }
                }
                *out = sum;
            });
        };
        let cols = self.fluid.split_mut();
        // The reference residual |b - A v**| (the step's viscous impulse), then the warm
        // start v** + (v - v**) of the last solve: near a steady state that is nearly the
        // answer.
        apply(cols.vel, wall_systems, &mut krylov.t);
        let reference = krylov
            .b
            .iter()
            .zip(&krylov.t)
            .map(|(b, t)| (*b - *t).length_squared().to_f64())
            .sum::<f64>()
            .sqrt();
        start.clear();
        start.extend_from_slice(cols.vel);
        if previous.len() == n {
            par.for_each_mut(cols.vel, |i, v| *v += previous[i]);
        }
        let outcome = bicgstab(
            par,
            &mut apply,
            wall_systems,
            diag,
            krylov,
            cols.vel,
            Stop { tolerance, reference, max_iterations },
        );
        previous.clear();
        previous.extend(cols.vel.iter().zip(start.iter()).map(|(v, s)| *v - *s));
        self.implicit = sys;
        match outcome {
            Solve::Converged { iterations, residual } => Ok((iterations, residual)),
            Solve::Failed { iterations, residual } => {
                Err(StepError::ViscousSolveFailed { step, iterations, residual, tolerance })
            }
        }
    }

    /// The coefficients, diagonal and wall terms of the implicit operator at the current
    /// positions, densities and viscosities.
    fn assemble_viscous(&mut self, dt: f64) {
        let n = self.fluid.len();
        let par = self.params.par;
        let h = self.params.h;
        let scale = PairScale::<S> {
            dt_kappa: S::Real::from_f64(dt * self.params.viscous_factor),
            eps: S::Real::from_f64(0.01 * h * h),
        };
        let constant = R::CONSTANT.then(|| self.rheology.max_viscosity());
        let mean = self.params.viscosity_mean;
        let sys = &mut self.implicit;
        sys.walls.resize_with(self.walls.len(), WallSystem::default);
        let (kernel, periodic, fl, eta) = (&self.kernel, &self.params.periodic, &self.fluid, &self.eta);
        let eta_of = |i: usize| constant.unwrap_or_else(|| eta[i]);
        let rheology = self.rheology;
        let viscosity = move |g: S::Real| rheology.viscosity(g);
        let pair = crate::state::pair_rates::<S, R>(mean, &self.pair_state, n, &self.walls, &viscosity);
        let vv = |i: usize| {
            let vol = fl.mass()[i] / fl.density()[i];
            vol * vol
        };
        // Fluid pairs.
        fill_rows(&self.neighbors, &mut sys.rows);
        sys.coef.resize(sys.rows.len(), S::Real::ZERO);
        {
            let (rows, idx) = (&sys.rows, self.neighbors.indices());
            par.for_each_mut(&mut sys.coef, |q, c| {
                let (i, j) = (rows[q] as usize, idx[q] as usize);
                let x_ij = periodic.displacement(fl.pos()[i], fl.pos()[j]);
                let eta_ij = match (constant, pair) {
                    (Some(e), _) => e,
                    (None, Some(pair)) => pair.eta(i, 0, j, x_ij),
                    (None, None) => pair_viscosity(mean, eta[i], eta[j]),
                };
                *c = scale.coefficient(kernel, x_ij, vv(i), vv(j), fl.mass()[i], eta_ij);
            });
        }
        // Wall pairs and the wall velocity extrapolation.
        for (set, (w, ws)) in self.walls.iter().zip(sys.walls.iter_mut()).enumerate() {
            ws.coef.clear();
            ws.beta.clear();
            if w.slip != Slip::NoSlip {
                continue;
            }
            let wp = &w.particles;
            fill_rows(&w.from_fluid, &mut ws.rows);
            ws.coef.resize(ws.rows.len(), S::Real::ZERO);
            let (rows, idx) = (&ws.rows, w.from_fluid.indices());
            par.for_each_mut(&mut ws.coef, |q, c| {
                let (i, k) = (rows[q] as usize, idx[q] as usize);
                let x_ik = periodic.displacement(fl.pos()[i], wp.pos()[k]);
                let vol_k = wp.mass()[k] / wp.density()[k];
                // Walls take the receiving particle's viscosity (or gradient), as in the
                // explicit sum.
                let eta_ik = match (constant, pair) {
                    (None, Some(pair)) => pair.eta(i, set + 1, k, x_ik),
                    _ => eta_of(i),
                };
                *c = scale.coefficient(kernel, x_ik, vv(i), vol_k * vol_k, fl.mass()[i], eta_ik);
            });
            let m = wp.len();
            ws.extrapolated = w.treatment != WallTreatment::Dynamic;
            ws.fixed.resize(m, S::Vector::ZERO);
            ws.tilde.resize(m, S::Vector::ZERO);
            ws.weight.resize(m, S::Real::ZERO);
            if !ws.extrapolated {
                ws.fixed.fill(w.velocity);
                continue;
            }
            let to_fluid = &w.to_fluid;
            par.for_each_mut2(&mut ws.weight, &mut ws.fixed, |k, sum, g| {
                let mut s = S::Real::ZERO;
                for &f in to_fluid.neighbors(k) {
                    s += kernel.w(periodic.displacement(wp.pos()[k], fl.pos()[f as usize]).length());
                }
                *sum = s;
                // 2 v_wall - v~ with fluid in the support; v_wall (t_k = 0) without.
                *g = if s > S::Real::ZERO { w.velocity * S::Real::TWO } else { w.velocity };
            });
            fill_rows(to_fluid, &mut ws.beta_rows);
            ws.beta.resize(ws.beta_rows.len(), S::Real::ZERO);
            let (rows, idx, weight) = (&ws.beta_rows, to_fluid.indices(), &ws.weight);
            par.for_each_mut(&mut ws.beta, |q, b| {
                let (k, f) = (rows[q] as usize, idx[q] as usize);
                let s = weight[k];
                *b = if s > S::Real::ZERO {
                    kernel.w(periodic.displacement(wp.pos()[k], fl.pos()[f]).length()) / s
                } else {
                    S::Real::ZERO
                };
            });
        }
        // Diagonal.
        sys.diag.resize(n, S::Real::ZERO);
        let (coef, ws, walls, neighbors) = (&sys.coef, &sys.walls, &self.walls, &self.neighbors);
        par.for_each_mut(&mut sys.diag, |i, d| {
            let o = neighbors.offsets();
            let mut sum = S::Real::ONE + coef[o[i]..o[i + 1]].iter().fold(S::Real::ZERO, |a, &c| a + c);
            for (w, s) in walls.iter().zip(ws) {
                if !s.coef.is_empty() {
                    let o = w.from_fluid.offsets();
                    sum += s.coef[o[i]..o[i + 1]].iter().fold(S::Real::ZERO, |a, &c| a + c);
                }
            }
            *d = sum;
        });
    }
}

/// How a solve ended.
enum Solve {
    Converged { iterations: u32, residual: f64 },
    Failed { iterations: u32, residual: f64 },
}

/// When a solve stops: at `|b - A x| <= max(tolerance reference, 16 eps |b|)`, or after
/// `max_iterations`.
#[derive(Clone, Copy)]
struct Stop {
    tolerance: f64,
    /// The residual the tolerance is relative to.
    reference: f64,
    max_iterations: u32,
}

/// Jacobi-preconditioned BiCGSTAB (van der Vorst 1992) for `A x = b`, `A` applied by
/// `apply(x, walls, y)`, starting from `x`. Restarts on a breakdown (`rho` or `omega` zero).
/// Residuals are reported relative to `stop.reference`.
fn bicgstab<S: Space>(
    par: Par,
    mut apply: impl FnMut(&[S::Vector], &mut [WallSystem<S>], &mut [S::Vector]),
    walls: &mut [WallSystem<S>],
    diag: &[S::Real],
    k: &mut Krylov<S::Vector>,
    x: &mut [S::Vector],
    stop: Stop,
) -> Solve {
    let Stop { tolerance, reference, max_iterations } = stop;
    let b_norm = norm2(&k.b).sqrt();
    if b_norm == 0.0 {
        x.fill(S::Vector::ZERO);
        return Solve::Converged { iterations: 0, residual: 0.0 };
    }
    // r = b - A x.
    apply(x, walls, &mut k.t);
    {
        let (b, t) = (&k.b, &k.t);
        par.for_each_mut(&mut k.r, |i, r| *r = b[i] - t[i]);
    }
    let mut residual = norm2(&k.r).sqrt();
    // Relative to the residual of v** (the viscous impulse of the step), so that a steady
    // state is not biased by the solve; floored at the precision of |b|.
    let floor = 16.0 * S::Real::EPSILON.to_f64() * b_norm;
    let goal = (tolerance * reference).max(floor);
    let relative = |res: f64| if reference > 0.0 { res / reference } else { 0.0 };
    if residual <= goal {
        return Solve::Converged { iterations: 0, residual: relative(residual) };
    }
    k.rhat.copy_from_slice(&k.r);
    k.p.fill(S::Vector::ZERO);
    k.v.fill(S::Vector::ZERO);
    let (mut rho_old, mut alpha, mut omega) = (1.0f64, 1.0f64, 1.0f64);
    let real = S::Real::from_f64;
    for iteration in 1..=max_iterations {
        let mut rho = dot(&k.rhat, &k.r);
        if rho == 0.0 || !rho.is_finite() || omega == 0.0 {
            // Breakdown: restart from the current residual.
            k.rhat.copy_from_slice(&k.r);
            k.p.fill(S::Vector::ZERO);
            k.v.fill(S::Vector::ZERO);
            rho = norm2(&k.r);
            (rho_old, alpha, omega) = (1.0, 1.0, 1.0);
            if !rho.is_finite() {
                return Solve::Failed { iterations: iteration, residual: f64::NAN };
            }
        }
        let beta = (rho / rho_old) * (alpha / omega);
        {
            let (r, v) = (&k.r, &k.v);
            let (beta, omega) = (real(beta), real(omega));
            par.for_each_mut(&mut k.p, |i, p| *p = r[i] + (*p - v[i] * omega) * beta);
        }
        {
            let p = &k.p;
            par.for_each_mut(&mut k.phat, |i, q| *q = p[i] / diag[i]);
        }
        apply(&k.phat, walls, &mut k.v);
        let rv = dot(&k.rhat, &k.v);
        alpha = if rv == 0.0 { 0.0 } else { rho / rv };
        // s = r - alpha v (into r); x += alpha phat.
        {
            let v = &k.v;
            let a = real(alpha);
            par.for_each_mut(&mut k.r, |i, r| *r -= v[i] * a);
            let phat = &k.phat;
            par.for_each_mut(x, |i, xi| *xi += phat[i] * a);
        }
        residual = norm2(&k.r).sqrt();
        if residual <= goal {
            return Solve::Converged { iterations: iteration, residual: relative(residual) };
        }
        {
            let r = &k.r;
            par.for_each_mut(&mut k.shat, |i, q| *q = r[i] / diag[i]);
        }
        apply(&k.shat, walls, &mut k.t);
        let tt = norm2(&k.t);
        omega = if tt == 0.0 { 0.0 } else { dot(&k.t, &k.r) / tt };
        {
            let (shat, o) = (&k.shat, real(omega));
            par.for_each_mut(x, |i, xi| *xi += shat[i] * o);
            let t = &k.t;
            par.for_each_mut(&mut k.r, |i, r| *r -= t[i] * o);
        }
        residual = norm2(&k.r).sqrt();
        if !residual.is_finite() {
            return Solve::Failed { iterations: iteration, residual: f64::NAN };
        }
        if residual <= goal {
            return Solve::Converged { iterations: iteration, residual: relative(residual) };
        }
        rho_old = rho;
    }
    Solve::Failed { iterations: max_iterations, residual: relative(residual) }
}
