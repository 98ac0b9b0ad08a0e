//! The pair sums of the momentum and continuity equations (physics.md §A.3, Eq. 6).

use sph_core::{Csr, Matrix, NeighborList, Par, Periodicity, Real, Space, Vector, lattice};
use sph_kernels::Kernel;

/// One contributing particle set seen by the fluid: fluid itself or a wall.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SetView<'a, S: Space> {
    pub pos: &'a [S::Vector],
    /// Velocity entering the viscous term (fluid velocity, or the wall's viscous velocity).
    pub vel: &'a [S::Vector],
    pub mass: &'a [S::Real],
    pub density: &'a [S::Real],
    pub pressure: &'a [S::Real],
    /// Fluid targets -> this set.
    pub neighbors: &'a Csr,
    /// Whether this set enters the viscous sum.
    pub viscous: bool,
}

/// Inputs of the acceleration sweep.
pub(crate) struct ForceInputs<'a, S: Space, K> {
    pub kernel: &'a K,
    pub periodic: &'a Periodicity<S>,
    /// Fluid positions (targets), m.
    pub targets: &'a [S::Vector],
    /// Index 0 is the fluid; walls follow.
    pub sets: &'a [SetView<'a, S>],
    /// Dynamic viscosity, Pa s (zero: viscous sum skipped), times the lattice factor; with a
    /// per-particle field, just the lattice factor.
    pub eta: S::Real,
    /// Per-particle viscosity, Pa s (empty: constant `eta`).
    pub eta_field: &'a [S::Real],
    /// Pair average of a per-particle viscosity.
    pub mean: crate::ViscosityMean,
    /// With [`ViscosityMean::PairRate`](crate::ViscosityMean::PairRate) and a viscosity
    /// field: the pair viscosities' inputs (replacing `mean`).
    pub pair: Option<PairRates<'a, S>>,
    /// Morris regulariser 0.01 h^2, m^2.
    pub eps: S::Real,
    /// `alpha c0 h` of the Monaghan artificial viscosity, m^2/s (zero: off).
    pub alpha_ch: S::Real,
    /// Lattice normalisation of the pressure sum.
    pub pressure_factor: S::Real,
    pub gravity: S::Vector,
    /// External force per fluid particle, N (empty: none).
    pub external: &'a [S::Vector],
}

/// What the pair viscosity `eta(gdot_ij)` of
/// [`ViscosityMean::PairRate`](crate::ViscosityMean::PairRate) needs.
#[derive(Clone, Copy)]
pub(crate) struct PairRates<'a, S: Space> {
    /// Velocity gradient of every fluid particle, 1/s.
    pub grads: &'a [S::Matrix],
    /// The fluid velocities the gradients were computed from, m/s.
    pub vel: &'a [S::Vector],
    /// Each wall's viscous velocities at that time, m/s.
    pub walls: &'a [Vec<S::Vector>],
    /// The rheology's viscosity (Pa s) at a shear rate (1/s).
    pub viscosity: &'a (dyn Fn(S::Real) -> S::Real + Sync),
}

impl<S: Space> PairRates<'_, S> {
    /// The viscosity of the pair of fluid particle `i` and particle `j` of set `set` (0: the
    /// fluid, `k > 0`: wall `k - 1`) at displacement `x_ij` (m), Pa s: `eta(gdot_ij)` of
    /// [`sph_rheology::pair_shear_rate`] with the kept velocities and gradients (a wall
    /// particle takes `L_i`).
    #[inline]
    pub fn eta(&self, i: usize, set: usize, j: usize, x_ij: S::Vector) -> S::Real {
        let l_i = &self.grads[i];
        let (l_j, v_j) = if set == 0 { (&self.grads[j], self.vel[j]) } else { (l_i, self.walls[set - 1][j]) };
        (self.viscosity)(sph_rheology::pair_shear_rate(l_i, l_j, self.vel[i] - v_j, x_ij, S::DIM))
    }
}

/// `a_i = -(1/m_i) sum_j (p_i V_i^2 + p_j V_j^2) grad_i W_ij
///        + (eta/m_i) sum_j (V_i^2 + V_j^2) (x_ij . grad_i W_ij / (r^2 + 0.01 h^2)) v_ij
///        - sum_j m_j Pi_ij grad_i W_ij + g + F_ext,i / m_i`
/// (Hu & Adams 2006 volume form of Natsui et al. 2020 Eq. 6; Morris et al. 1997 viscous
/// operator). Pairwise antisymmetric, so fluid-fluid forces conserve linear momentum.
pub(crate) fn accelerations_into<S: Space, K: Kernel<S>>(
    f: &ForceInputs<'_, S, K>,
    par: Par,
    acc: &mut [S::Vector],
) {
    // The displacement's periodic test hoisted out of the pair loop.
    if f.periodic.any() {
        accelerations_with(f, par, acc, |a, b| f.periodic.displacement(a, b));
    } else {
        accelerations_with(f, par, acc, |a, b| a - b);
    }
}

/// [`accelerations_into`] with the displacement `disp` (`x_i - x_j`, minimum image on
/// periodic axes).
fn accelerations_with<S, K, D>(f: &ForceInputs<'_, S, K>, par: Par, acc: &mut [S::Vector], disp: D)
where
    S: Space,
    K: Kernel<S>,
    D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
{
    let fluid = &f.sets[0];
    let viscous = f.eta > S::Real::ZERO;
    let artificial = f.alpha_ch > S::Real::ZERO;
    par.for_each_mut(acc, |i, a_out| {
        let m_i = fluid.mass[i];
        let vol_i = m_i / fluid.density[i];
        let me = Receiver {
            i,
            x: f.targets[i],
            v: fluid.vel[i],
            pv: fluid.pressure[i] * vol_i * vol_i,
            vv: vol_i * vol_i,
            eta: if f.eta_field.is_empty() { S::Real::ONE } else { f.eta_field[i] },
            density: fluid.density[i],
        };
        // The pressure, viscous and artificial-viscosity sums.
        let mut sums = [S::Vector::ZERO; 3];
        for (set_index, set) in f.sets.iter().enumerate() {
            let use_visc = viscous && set.viscous;
            let args = (set, set_index, &me, use_visc, &disp);
            match (f.eta_field.is_empty(), artificial, f.pair.is_some()) {
                (true, false, _) => pair_blocks::<S, K, D, false, false, false>(f, args, &mut sums),
                (true, true, _) => pair_blocks::<S, K, D, false, true, false>(f, args, &mut sums),
                (false, false, false) => pair_blocks::<S, K, D, true, false, false>(f, args, &mut sums),
                (false, true, false) => pair_blocks::<S, K, D, true, true, false>(f, args, &mut sums),
                (false, false, true) => pair_blocks::<S, K, D, true, false, true>(f, args, &mut sums),
                (false, true, true) => pair_blocks::<S, K, D, true, true, true>(f, args, &mut sums),
            }
        }
        let [a_p, a_v, a_av] = sums;
        let mut a = (a_v * f.eta - a_p * f.pressure_factor) / m_i - a_av + f.gravity;
        if !f.external.is_empty() {
            a += f.external[i] / m_i;
        }
        *a_out = a;
    });
}

/// Neighbours per block of [`pair_blocks`].
const BLOCK: usize = 32;

/// What the pair sums of [`accelerations_into`] need of the receiving particle `i`.
struct Receiver<S: Space> {
    i: usize,
    x: S::Vector,
    v: S::Vector,
    /// `p_i V_i^2`.
    pv: S::Real,
    /// `V_i^2`.
    vv: S::Real,
    /// Its viscosity (1 without a viscosity field).
    eta: S::Real,
    density: S::Real,
}

/// The pressure, viscous and artificial-viscosity sums of [`accelerations_into`] over the
/// neighbours of `me` in `set` (index `set_index`), with the displacement `disp`: each block
/// of neighbours first has its pair factors computed in a loop without a sum (which the
/// compiler vectorises where `disp` lets it, i.e. without periodic axes), then added in
/// neighbour order, so each sum adds the same terms in the same order as a plain pair loop.
/// `sums` holds the pressure, viscous and artificial sums. `FIELD`: a viscosity field;
/// `ARTIFICIAL`: artificial viscosity on (compiled apart, so the common case carries
/// neither); `PAIR`: the pair viscosities of [`PairRates`] (with `FIELD`). Pairs at zero
/// distance are skipped.
#[inline]
fn pair_blocks<S, K, D, const FIELD: bool, const ARTIFICIAL: bool, const PAIR: bool>(
    f: &ForceInputs<'_, S, K>,
    (set, set_index, me, use_visc, disp): (&SetView<'_, S>, usize, &Receiver<S>, bool, &D),
    sums: &mut [S::Vector; 3],
) where
    S: Space,
    K: Kernel<S>,
    D: Fn(S::Vector, S::Vector) -> S::Vector,
{
    let n = set.pos.len();
    if n == 0 {
        return;
    }
    let (pos, mass, density, pressure, vel) =
        (&set.pos[..n], &set.mass[..n], &set.density[..n], &set.pressure[..n], &set.vel[..n]);
    let (artificial, field) = (ARTIFICIAL, FIELD);
    // The fluid's own viscosities (walls take the receiving particle's).
    let etas = if field && set_index == 0 { &f.eta_field[..n] } else { &[][..] };
    let mut x = [S::Vector::ZERO; BLOCK];
    let mut r2s = [S::Real::ZERO; BLOCK];
    let mut sp = [S::Real::ZERO; BLOCK];
    let mut kv = [S::Real::ZERO; BLOCK];
    let mut av = [S::Real::ZERO; BLOCK];
    let mut approach = [false; BLOCK];
    for block in set.neighbors.neighbors(me.i).chunks(BLOCK) {
        for (q, &j) in block.iter().enumerate() {
            // In range for a valid list; the clamp lets the compiler drop the bounds checks.
            let j = (j as usize).min(n - 1);
            let x_ij = disp(me.x, pos[j]);
            let r2 = x_ij.length_squared();
            let fac = f.kernel.grad_factor(r2.sqrt());
            let vol_j = mass[j] / density[j];
            let vv_j = vol_j * vol_j;
            x[q] = x_ij;
            r2s[q] = r2;
            sp[q] = (me.pv + pressure[j] * vv_j) * fac;
            let mut k = (me.vv + vv_j) * fac * r2 / (r2 + f.eps);
            if field {
                match f.pair {
                    Some(pair) if PAIR => k *= pair.eta(me.i, set_index, j, x_ij),
                    _ => {
                        let eta_j = if etas.is_empty() { me.eta } else { etas[j.min(etas.len() - 1)] };
                        k *= pair_viscosity(f.mean, me.eta, eta_j);
                    }
                }
            }
            kv[q] = k;
            if artificial {
                let vx = (me.v - vel[j]).dot(x_ij);
                // Pi_ij = -alpha c h (v_ij . x_ij) / (rho_mean (r^2 + 0.01 h^2)) >= 0.
                let rho_mean = (me.density + density[j]) * S::Real::HALF;
                let pi = -(f.alpha_ch * vx) / (rho_mean * (r2 + f.eps));
                av[q] = mass[j] * pi * fac;
                approach[q] = vx < S::Real::ZERO;
            }
        }
        for (q, &j) in block.iter().enumerate() {
            if r2s[q] == S::Real::ZERO {
                continue;
            }
            sums[0] += x[q] * sp[q];
            if use_visc {
                sums[1] += (me.v - vel[(j as usize).min(n - 1)]) * kv[q];
            }
            if artificial && approach[q] {
                sums[2] += x[q] * av[q];
            }
        }
    }
}

/// The pair viscosity of [`ViscosityMean`](crate::ViscosityMean), Pa s.
#[inline]
pub(crate) fn pair_viscosity<T: Real>(mean: crate::ViscosityMean, eta_i: T, eta_j: T) -> T {
    match mean {
        crate::ViscosityMean::Own => eta_i,
        crate::ViscosityMean::Harmonic => T::TWO * eta_i * eta_j / (eta_i + eta_j),
        // PairRate without its pair inputs (never in a step) falls back to the default.
        crate::ViscosityMean::Geometric | crate::ViscosityMean::PairRate => (eta_i * eta_j).sqrt(),
        _ => (eta_i + eta_j) * T::HALF,
    }
}

/// `d rho_i / dt = -rho_i (div v)_i`, `(div v)_i = sum_j V_j (v_j - v_i) . (L_i grad_i W_ij)`
/// over fluid and walls (walls at their prescribed velocity), kg/(m^D s).
///
/// `L_i = M_i^-1`, `M_i = sum_j V_j grad_i W_ij (x_j - x_i)^T` (Bonet & Lok 1999), makes the
/// divergence exact for linear velocity fields on any particle arrangement; it falls back to
/// the identity (the plain SPH divergence) when `M_i` is singular or its Frobenius condition
/// exceeds `max_condition`, or when the support is nearly empty (`tr(M_i)/D` below
/// [`CONTINUITY_MIN_SUPPORT`](crate::CONTINUITY_MIN_SUPPORT)). Without the correction a strained, anisotropic neighbourhood (a
/// stagnation point) sees a spurious divergence that at h/d = 1.15 feeds a pressure
/// instability.
///
/// With `diffusion = (delta h c0, 0.01 h^2) ` (m^2/s, m^2) the density diffusion of Molteni &
/// Colagrossi (2009), `delta h c0 sum_j 2 (rho_j - rho_i) (x_ji . grad_i W_ij) / (r^2 + 0.01 h^2)
/// V_j`, is added over fluid pairs.
pub(crate) fn continuity_into<S: Space, K: Kernel<S>>(
    c: &ContinuityInputs<'_, S, K>,
    par: Par,
    out: &mut [S::Real],
) {
    // The displacement's periodic test hoisted out of the pair loop.
    if c.periodic.any() {
        continuity_with(c, par, out, |a, b| c.periodic.displacement(a, b));
    } else {
        continuity_with(c, par, out, |a, b| a - b);
    }
}

/// Inputs of the continuity sweep ([`continuity_into`]).
pub(crate) struct ContinuityInputs<'a, S: Space, K> {
    pub kernel: &'a K,
    pub periodic: &'a Periodicity<S>,
    /// Fluid positions (targets), m.
    pub targets: &'a [S::Vector],
    /// Fluid velocities, m/s.
    pub target_vel: &'a [S::Vector],
    /// Fluid densities, kg/m^D.
    pub target_density: &'a [S::Real],
    /// Each set with its velocities (m/s); index 0 is the fluid, walls follow.
    pub sets: &'a [(SetView<'a, S>, &'a [S::Vector])],
    /// Largest condition number of `M_i` for the corrected divergence (`None`: plain).
    pub max_condition: Option<f64>,
    /// `(delta h c0, 0.01 h^2)` of the density diffusion (m^2/s, m^2), `None`: off.
    pub diffusion: Option<(S::Real, S::Real)>,
    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative): the fluid
    /// masses (kg/m^(3-D)) and the pressure sum's lattice factor `kappa_p`; the rate is then
    /// `kappa_p m_i sum_j (v_i - v_j) . grad_i W_ij` (`max_condition` unused). `None`: the
    /// (corrected) divergence.
    pub adjoint: Option<(&'a [S::Real], S::Real)>,
}

/// [`continuity_into`] with the displacement `disp` (`x_i - x_j`, minimum image on periodic
/// axes).
fn continuity_with<S, K, D>(c: &ContinuityInputs<'_, S, K>, par: Par, out: &mut [S::Real], disp: D)
where
    S: Space,
    K: Kernel<S>,
    D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
{
    let ContinuityInputs {
        kernel,
        targets,
        target_vel,
        target_density,
        sets,
        max_condition,
        diffusion,
        adjoint,
        ..
    } = *c;
    par.for_each_mut(out, |i, d| {
        let me = (targets[i], target_vel[i], target_density[i]);
        // The adjoint form weights every pair by the receiving particle's volume m_i / rho_i.
        let target_vol = adjoint.map(|(mass, _)| mass[i] / target_density[i]);
        // M_i is symmetric (`-sum_j V_j F_ij x_ij x_ij^T`): its upper triangle, row by row.
        let mut sums = ([S::Real::ZERO; 6], S::Matrix::ZERO, S::Real::ZERO);
        for (k, (set, vel)) in sets.iter().enumerate() {
            // Density diffusion over the fluid pairs only.
            let (x_i, v_i, rho_i) = me;
            if let Some((_, eps)) = diffusion.filter(|_| k == 0) {
                continuity_blocks::<S, K, D, true>(
                    kernel,
                    set,
                    vel,
                    i,
                    (x_i, v_i, rho_i, target_vol),
                    eps,
                    &disp,
                    &mut sums,
                );
            } else {
                continuity_blocks::<S, K, D, false>(
                    kernel,
                    set,
                    vel,
                    i,
                    (x_i, v_i, rho_i, target_vol),
                    S::Real::ZERO,
                    &disp,
                    &mut sums,
                );
            }
        }
        let (upper, g, diffuse) = sums;
        let m = symmetric::<S>(&upper);
        let support = (0..S::DIM).map(|a| m.entry(a, a)).fold(S::Real::ZERO, |acc, x| acc + x)
            / S::Real::from_f64(S::DIM as f64);
        let l = max_condition
            .filter(|_| adjoint.is_none() && support.to_f64() >= crate::CONTINUITY_MIN_SUPPORT)
            .and_then(|max| {
                let det = m.determinant();
                if det == S::Real::ZERO || !det.is_finite() {
                    return None;
                }
                let inv = m.inverse();
                let cond = (m.frobenius_norm() * inv.frobenius_norm()).to_f64();
                (inv.is_finite() && cond <= max).then_some(inv)
            })
            .unwrap_or(S::Matrix::IDENTITY);
        // div v = sum_ab (v_j - v_i)_a L_ab grad_b = sum_ab G_ab L^T_ab ... with G = dv (x) grad:
        // (v_j - v_i) . (L grad) = sum_a dv_a sum_b L_ab grad_b = sum_ab L_ab G_ab.
        let mut div = S::Real::ZERO;
        for a in 0..S::DIM {
            for b in 0..S::DIM {
                div += l.entry(a, b) * g.entry(a, b);
            }
        }
        let rate = match adjoint {
            Some((_, kappa_p)) => -kappa_p * target_density[i] * div,
            None => -target_density[i] * div,
        };
        *d = rate + diffusion.map_or(S::Real::ZERO, |(dhc, _)| dhc * diffuse);
    });
}

/// The moment-matrix, velocity-gradient and (with `DIFFUSE`) density-diffusion sums of
/// [`continuity_into`] over the neighbours of `i` in `set` (velocities `vel`), with the
/// displacement `disp`; `x_i`, `v_i`, `rho_i` are the receiving particle's position, velocity
/// and density (with, for the adjoint form, its volume `V_i`, which then weights the
/// velocity-gradient sum in place of `V_j`), `eps` the diffusion's regulariser (m^2). Each block of neighbours first has its pair factors
/// formed in a loop without a sum (which the compiler vectorises where `disp` lets it, i.e.
/// without periodic axes), then added in neighbour order, so each sum adds the same terms in
/// the same order as a plain pair loop.
#[allow(clippy::too_many_arguments)]
#[inline]
fn continuity_blocks<S, K, D, const DIFFUSE: bool>(
    kernel: &K,
    set: &SetView<'_, S>,
    vel: &[S::Vector],
    i: usize,
    (x_i, v_i, rho_i, target_vol): (S::Vector, S::Vector, S::Real, Option<S::Real>),
    eps: S::Real,
    disp: &D,
    (upper, g, diffuse): &mut ([S::Real; 6], S::Matrix, S::Real),
) where
    S: Space,
    K: Kernel<S>,
    D: Fn(S::Vector, S::Vector) -> S::Vector,
{
    let n = set.pos.len().min(vel.len());
    if n == 0 {
        return;
    }
    let (pos, mass, density, vel) = (&set.pos[..n], &set.mass[..n], &set.density[..n], &vel[..n]);
    let mut xs = [S::Vector::ZERO; BLOCK];
    let mut vgrads = [S::Vector::ZERO; BLOCK];
    let mut diffusive = [S::Real::ZERO; BLOCK];
    for block in set.neighbors.neighbors(i).chunks(BLOCK) {
        for (q, &j) in block.iter().enumerate() {
            // In range for a valid list; the clamp lets the compiler drop the bounds checks.
            let j = (j as usize).min(n - 1);
            let x_ij = disp(x_i, pos[j]);
            let r2 = x_ij.length_squared();
            let vol = mass[j] / density[j];
            let grad_factor = kernel.grad_factor(r2.sqrt());
            // V_j grad_i W_ij (V_i for the adjoint form), formed once: M and G take it unscaled.
            let vgrad = x_ij * (grad_factor * target_vol.unwrap_or(vol));
            xs[q] = x_ij;
            vgrads[q] = vgrad;
            if DIFFUSE {
                // 2 (rho_j - rho_i) (x_ji . grad_i W) / (r^2 + eps) V_j.
                let vgrad_j = if target_vol.is_some() { x_ij * (grad_factor * vol) } else { vgrad };
                diffusive[q] = S::Real::TWO * (density[j] - rho_i) * x_ij.dot(vgrad_j) / (r2 + eps);
            }
        }
        for (q, &j) in block.iter().enumerate() {
            let (x_ij, vgrad) = (xs[q], vgrads[q]);
            let mut e = 0;
            for a in 0..S::DIM {
                for b in a..S::DIM {
                    upper[e] -= vgrad[a] * x_ij[b];
                    e += 1;
                }
            }
            *g = *g + S::Matrix::outer(vel[(j as usize).min(n - 1)] - v_i, vgrad);
            if DIFFUSE {
                *diffuse -= diffusive[q];
            }
        }
    }
}

/// The symmetric matrix whose upper triangle, row by row, is `upper` (the first
/// `D (D + 1) / 2` entries).
#[inline]
fn symmetric<S: Space>(upper: &[S::Real; 6]) -> S::Matrix {
    // Entry (a, b), a <= b, sits at a D - a (a - 1) / 2 + (b - a).
    let at = |a: usize, b: usize| {
        let (a, b) = (a.min(b), a.max(b));
        a * S::DIM - a * a.saturating_sub(1) / 2 + (b - a)
    };
    let mut m = S::Matrix::ZERO;
    for a in 0..S::DIM {
        let mut row = S::Vector::ZERO;
        let mut unit = S::Vector::ZERO;
        unit[a] = S::Real::ONE;
        for b in 0..S::DIM {
            row[b] = upper[at(a, b)];
        }
        m = m + S::Matrix::outer(unit, row);
    }
    m
}

/// `(D / (-sum_j V_j F r_j^2), D / (-sum_j V_j F r_j^2 r_j^2/(r_j^2 + 0.01 h^2)))` over the
/// lattice of spacing `d` (m) around a particle, `F = (1/r) dW/dr`: the factors that make the
/// pressure-gradient sum exact for linear fields and the regularised Morris operator exact for
/// quadratic fields on that lattice.
pub(crate) fn lattice_factors<S: Space, K: Kernel<S>>(kernel: &K, spacing: f64) -> (f64, f64) {
    let d = S::Real::from_f64(spacing);
    let n = (kernel.support_radius() / d).to_f64().ceil() as usize + 1;
    let h = kernel.smoothing_length().to_f64();
    let eps = 0.01 * h * h;
    let volume = spacing.powi(S::DIM as i32);
    let (mut grad, mut lap) = (0.0, 0.0);
    for x in lattice::centred_block::<S>(n, d) {
        let r2 = x.length_squared().to_f64();
        if r2 > 0.0 && r2.sqrt() < kernel.support_radius().to_f64() {
            let f = kernel.grad_factor(x.length()).to_f64();
            grad += volume * f * r2;
            lap += volume * f * r2 * r2 / (r2 + eps);
        }
    }
    let dim = S::DIM as f64;
    (dim / -grad, dim / -lap)
}

/// The largest eigenvalue over nu of the (lattice-normalised) Morris viscous operator on the
/// lattice of spacing `d` (m), 1/m^2: `max_k sum_j c_j (1 - cos(k . r_j))` with
/// `c_j = 2 kappa_v d^D |F(r_j)| r_j^2 / (r_j^2 + 0.01 h^2)` (the operator of
/// [`accelerations_into`] for uniform viscosity, `a_i = -nu sum_j c_j (v_i - v_j)`), over wave
/// vectors `k` on a grid of the Brillouin zone `[0, pi/d]^D` (the maximum lies at its corner,
/// the checkerboard mode, for the Wendland kernels). The kick-drift-kick step is stable for
/// this operator while `dt lambda <= 2`.
pub(crate) fn viscous_eigenvalue<S: Space, K: Kernel<S>>(kernel: &K, spacing: f64, kappa_v: f64) -> f64 {
    /// Wave-vector steps per axis of the Brillouin-zone scan.
    const STEPS: usize = 8;
    let d = S::Real::from_f64(spacing);
    let n = (kernel.support_radius() / d).to_f64().ceil() as usize + 1;
    let h = kernel.smoothing_length().to_f64();
    let eps = 0.01 * h * h;
    let volume = spacing.powi(S::DIM as i32);
    let mut terms: Vec<([f64; 3], f64)> = Vec::new();
    for x in lattice::centred_block::<S>(n, d) {
        let r2 = x.length_squared().to_f64();
        if r2 > 0.0 && r2.sqrt() < kernel.support_radius().to_f64() {
            let f = kernel.grad_factor(x.length()).to_f64().abs();
            let mut c = [0.0; 3];
            for (a, v) in x.to_components().iter().enumerate().take(S::DIM) {
                c[a] = v.to_f64();
            }
            terms.push((c, 2.0 * kappa_v * volume * f * r2 / (r2 + eps)));
        }
    }
    let mut best = 0.0f64;
    let total = (STEPS + 1).pow(S::DIM as u32);
    for idx in 0..total {
        let mut k = [0.0; 3];
        let mut rest = idx;
        for ka in k.iter_mut().take(S::DIM) {
            *ka = (rest % (STEPS + 1)) as f64 / STEPS as f64 * core::f64::consts::PI / spacing;
            rest /= STEPS + 1;
        }
        let lambda: f64 =
            terms.iter().map(|(x, c)| c * (1.0 - (k[0] * x[0] + k[1] * x[1] + k[2] * x[2]).cos())).sum();
        best = best.max(lambda);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::{D2, D3};
    use sph_kernels::WendlandC2;

    /// The accelerations as one plain loop over each particle's neighbours (the form before the
    /// blocks): the reference the blocked sweep must equal bitwise.
    fn reference_accelerations<S: Space, K: Kernel<S>>(f: &ForceInputs<'_, S, K>) -> Vec<S::Vector> {
        let fluid = &f.sets[0];
        let viscous = f.eta > S::Real::ZERO;
        let artificial = f.alpha_ch > S::Real::ZERO;
        (0..f.targets.len())
            .map(|i| {
                let x_i = f.targets[i];
                let m_i = fluid.mass[i];
                let v_i = fluid.vel[i];
                let vol_i = m_i / fluid.density[i];
                let pv_i = fluid.pressure[i] * vol_i * vol_i;
                let vv_i = vol_i * vol_i;
                let (mut a_p, mut a_v, mut a_av) = (S::Vector::ZERO, S::Vector::ZERO, S::Vector::ZERO);
                let eta_i = if f.eta_field.is_empty() { S::Real::ONE } else { f.eta_field[i] };
                for (set_index, set) in f.sets.iter().enumerate() {
                    for &j in set.neighbors.neighbors(i) {
                        let j = j as usize;
                        let x_ij = f.periodic.displacement(x_i, set.pos[j]);
                        let r2 = x_ij.length_squared();
                        if r2 == S::Real::ZERO {
                            continue;
                        }
                        let fac = f.kernel.grad_factor(r2.sqrt());
                        let vol_j = set.mass[j] / set.density[j];
                        let vv_j = vol_j * vol_j;
                        a_p += x_ij * ((pv_i + set.pressure[j] * vv_j) * fac);
                        if viscous && set.viscous {
                            let mut k = (vv_i + vv_j) * fac * r2 / (r2 + f.eps);
                            if !f.eta_field.is_empty() {
                                let eta_j = if set_index == 0 { f.eta_field[j] } else { eta_i };
                                k *= pair_viscosity(f.mean, eta_i, eta_j);
                            }
                            a_v += (v_i - set.vel[j]) * k;
                        }
                        if artificial {
                            let vx = (v_i - set.vel[j]).dot(x_ij);
                            if vx < S::Real::ZERO {
                                let rho_mean = (fluid.density[i] + set.density[j]) * S::Real::HALF;
                                let pi = -(f.alpha_ch * vx) / (rho_mean * (r2 + f.eps));
                                a_av += x_ij * (set.mass[j] * pi * fac);
                            }
                        }
                    }
                }
                (a_v * f.eta - a_p * f.pressure_factor) / m_i - a_av + f.gravity
            })
            .collect()
    }

    /// The continuity rate as one plain loop over each particle's neighbours (the form before
    /// the blocks, the moment matrix inverted without a condition limit): the reference the
    /// blocked sweep must equal bitwise.
    fn reference_continuity<S: Space, K: Kernel<S>>(
        kernel: &K,
        periodic: &Periodicity<S>,
        targets: &[S::Vector],
        target_vel: &[S::Vector],
        target_density: &[S::Real],
        sets: &[(SetView<'_, S>, &[S::Vector])],
        diffusion: Option<(S::Real, S::Real)>,
    ) -> Vec<S::Real> {
        (0..targets.len())
            .map(|i| {
                let x_i = targets[i];
                let (mut upper, mut g, mut diffuse) = ([S::Real::ZERO; 6], S::Matrix::ZERO, S::Real::ZERO);
                for (k, (set, vel)) in sets.iter().enumerate() {
                    for &j in set.neighbors.neighbors(i) {
                        let j = j as usize;
                        let x_ij = periodic.displacement(x_i, set.pos[j]);
                        let r2 = x_ij.length_squared();
                        let vol = set.mass[j] / set.density[j];
                        let vgrad = x_ij * (kernel.grad_factor(r2.sqrt()) * vol);
                        let mut e = 0;
                        for a in 0..S::DIM {
                            for b in a..S::DIM {
                                upper[e] -= vgrad[a] * x_ij[b];
                                e += 1;
                            }
                        }
                        g = g + S::Matrix::outer(vel[j] - target_vel[i], vgrad);
                        if let (0, Some((_, eps))) = (k, diffusion) {
                            diffuse -= S::Real::TWO * (set.density[j] - target_density[i]) * x_ij.dot(vgrad)
                                / (r2 + eps);
                        }
                    }
                }
                // The lattice is well conditioned: every particle takes the corrected divergence.
                let l = symmetric::<S>(&upper).inverse();
                let mut div = S::Real::ZERO;
                for a in 0..S::DIM {
                    for b in 0..S::DIM {
                        div += l.entry(a, b) * g.entry(a, b);
                    }
                }
                -target_density[i] * div + diffusion.map_or(S::Real::ZERO, |(dhc, _)| dhc * diffuse)
            })
            .collect()
    }

    /// Particles jittered off a lattice of spacing 1 (h = 1.8, so lists span several blocks),
    /// a second set as a wall below them, and brute-force lists within the support: the blocked
    /// accelerations against the plain reference loop, without periodic axes and through a
    /// periodic box far larger than the set (the same displacements), and the blocked
    /// continuity sweep (no periodic axes) against its plain loop (the periodic box); all must
    /// agree bitwise.
    #[allow(clippy::too_many_lines)] // one scene, two sweeps, each compared
    fn blocked_equals_plain<S: Space>() {
        let h = S::Real::from_f64(1.8);
        let kernel = WendlandC2::<S>::new(h).unwrap();
        let support = kernel.support_radius();
        let mut seed = 12_345u64;
        let mut jitter = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            S::Real::from_f64(((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4)
        };
        let side = if S::DIM == 2 { 14 } else { 8 };
        let mut fluid = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [side, side, side], S::Real::ONE);
        for x in &mut fluid {
            for k in 0..S::DIM {
                x[k] += jitter();
            }
        }
        let mut wall = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [side, side, 2], S::Real::ONE);
        let up = S::DIM - 1;
        for x in &mut wall {
            x[up] -= S::Real::from_f64(2.0);
        }
        let list = |targets: &[S::Vector], sources: &[S::Vector]| {
            let lists: Vec<Vec<u32>> = targets
                .iter()
                .map(|&x| {
                    (0..sources.len() as u32)
                        .filter(|&j| (x - sources[j as usize]).length() < support)
                        .collect()
                })
                .collect();
            Csr::from_lists(&lists)
        };
        let (ff, fw) = (list(&fluid, &fluid), list(&fluid, &wall));
        assert!((0..fluid.len()).any(|i| ff.neighbors(i).len() > BLOCK), "a list spans blocks");
        let n = fluid.len();
        let real = |k: usize, a: f64, b: f64| S::Real::from_f64(a + b * ((k * 7919) % 101) as f64 / 101.0);
        let vel: Vec<S::Vector> = (0..n)
            .map(|k| {
                let mut v = S::Vector::ZERO;
                for a in 0..S::DIM {
                    v[a] = real(k + a, -0.5, 1.0);
                }
                v
            })
            .collect();
        let (mass, density, pressure): (Vec<_>, Vec<_>, Vec<_>) = (0..n)
            .map(|k| (real(k, 1.0, 0.01), real(k + 3, 0.99, 0.02), real(k + 5, -10.0, 100.0)))
            .collect();
        let m = wall.len();
        let wall_vel = vec![S::Vector::ZERO; m];
        let (wall_mass, wall_density, wall_pressure): (Vec<_>, Vec<_>, Vec<_>) =
            (0..m).map(|k| (real(k, 1.0, 0.01), real(k + 1, 0.99, 0.02), real(k + 2, 0.0, 50.0))).collect();
        let sets = [
            SetView {
                pos: &fluid,
                vel: &vel,
                mass: &mass,
                density: &density,
                pressure: &pressure,
                neighbors: &ff,
                viscous: true,
            },
            SetView {
                pos: &wall,
                vel: &wall_vel,
                mass: &wall_mass,
                density: &wall_density,
                pressure: &wall_pressure,
                neighbors: &fw,
                viscous: true,
            },
        ];
        let huge = Periodicity::<S>::new(
            S::Vector::splat(S::Real::from_f64(-1e6)),
            S::Vector::splat(S::Real::from_f64(2e6)),
            [true; 3],
        )
        .unwrap();
        // A viscosity field spanning three decades, as a Bingham fluid's does.
        let field: Vec<S::Real> = (0..n).map(|k| real(k + 11, 0.1, 100.0)).collect();
        let accelerations = |periodic: &Periodicity<S>, eta_field: &[S::Real], alpha: f64| {
            let inputs = ForceInputs {
                kernel: &kernel,
                periodic,
                targets: &fluid,
                sets: &sets,
                eta: S::Real::from_f64(0.1),
                eta_field,
                mean: crate::ViscosityMean::default(),
                pair: None,
                eps: S::Real::from_f64(0.01) * h * h,
                alpha_ch: S::Real::from_f64(alpha),
                pressure_factor: S::Real::ONE,
                gravity: S::Vector::ZERO,
                external: &[],
            };
            let mut acc = vec![S::Vector::ZERO; n];
            accelerations_into(&inputs, Par::Seq, &mut acc);
            (acc, reference_accelerations(&inputs))
        };
        let with_vel = [(sets[0], &vel[..]), (sets[1], &wall_vel[..])];
        let continuity = |periodic: &Periodicity<S>, diffusion: Option<(S::Real, S::Real)>| {
            let mut drho = vec![S::Real::ZERO; n];
            let inputs = ContinuityInputs {
                kernel: &kernel,
                periodic,
                targets: &fluid,
                target_vel: &vel,
                target_density: &density,
                sets: &with_vel,
                max_condition: Some(1e6),
                diffusion,
                adjoint: None,
            };
            continuity_into(&inputs, Par::Seq, &mut drho);
            let reference =
                reference_continuity(&kernel, periodic, &fluid, &vel, &density, &with_vel, diffusion);
            (drho, reference)
        };
        let bits = |v: &[S::Vector]| -> Vec<u64> {
            v.iter().flat_map(|x| (0..S::DIM).map(|k| x[k].to_f64().to_bits()).collect::<Vec<_>>()).collect()
        };
        let first_difference = |a: &[u64], b: &[u64]| a.iter().zip(b).position(|(x, y)| x != y);
        // One viscosity; a viscosity field with artificial viscosity.
        for (eta_field, alpha) in [(&[][..], 0.0), (&field[..], 0.5)] {
            for periodic in [&Periodicity::none(), &huge] {
                let (blocked, plain) = accelerations(periodic, eta_field, alpha);
                assert!(blocked.iter().all(|a| a.is_finite() && a.length() > S::Real::ZERO));
                assert_eq!(
                    first_difference(&bits(&blocked), &bits(&plain)),
                    None,
                    "accelerations, {}, alpha {alpha}, periodic {}",
                    S::NAME,
                    periodic.any()
                );
            }
        }
        let bits: fn(&[S::Real]) -> Vec<u64> = |v| v.iter().map(|x| x.to_f64().to_bits()).collect();
        // Without and with density diffusion (0.1 h c0 for c0 = 10, the 0.01 h^2 regulariser).
        for diffusion in [None, Some((S::Real::from_f64(0.1 * 1.8 * 10.0), S::Real::from_f64(0.01) * h * h))]
        {
            for periodic in [&Periodicity::none(), &huge] {
                let (blocked, plain) = continuity(periodic, diffusion);
                assert!(blocked.iter().any(|d| *d != S::Real::ZERO));
                assert_eq!(
                    first_difference(&bits(&blocked), &bits(&plain)),
                    None,
                    "continuity, {}, diffusion {}, periodic {}",
                    S::NAME,
                    diffusion.is_some(),
                    periodic.any()
                );
            }
        }
    }

    #[test]
    fn blocked_pair_sweeps_equal_the_plain_ones_bitwise() {
        blocked_equals_plain::<D2<f64>>();
        blocked_equals_plain::<D3<f32>>();
        blocked_equals_plain::<D3<f64>>();
    }
}
