//! A wall set inside a running simulation: its particles, grid and neighbor lists.

use sph_boundary::{Slip, WallSet, WallTreatment, Wetting};
use sph_core::{Csr, Particles, Real, Space};
use sph_kernels::{DensityMethod, SourceSet};
use sph_neighbors::CellGrid;

use crate::BuildError;
use crate::forces::SetView;
use crate::sim::Params;

/// One wall set's state. Columns: `pos`, `vel` (the prescribed wall velocity), `mass`
/// (`rho_w d^D` for Adami walls, `rho0 d^D` for dynamic ones), `density`, `pressure`.
#[derive(Debug)]
pub(crate) struct Wall<S: Space> {
    pub particles: Particles<S>,
    pub velocity: S::Vector,
    pub treatment: WallTreatment,
    pub slip: Slip,
    pub wetting: Wetting,
    pub moving: bool,
    /// Wall-particle grid (sources for fluid targets, and for the wall itself).
    pub grid: CellGrid<S>,
    /// Fluid targets -> this wall's particles.
    pub from_fluid: Csr,
    /// This wall's particles (targets) -> fluid.
    pub to_fluid: Csr,
    /// This wall's particles -> themselves (dynamic walls only).
    pub own: Csr,
    /// Velocity each wall particle carries into the viscous term, m/s.
    pub visc_vel: Vec<S::Vector>,
    /// Density method per particle (dynamic walls only).
    pub method: Vec<DensityMethod>,
    /// Copy of the densities, for dynamic-wall density sweeps.
    pub rho_prev: Vec<S::Real>,
    /// Wide lists of the Verlet scheme (empty when the skin is 0).
    pub skin: crate::lists::WallSkin<S>,
}

impl<S: Space> Wall<S> {
    /// This wall as the continuity equation sees it: prescribed velocities, no viscosity.
    pub fn continuity_view(&self) -> (SetView<'_, S>, &[S::Vector]) {
        let p = &self.particles;
        let view = SetView {
            pos: p.pos(),
            vel: p.vel(),
            mass: p.mass(),
            density: p.density(),
            pressure: p.pressure(),
            neighbors: &self.from_fluid,
            viscous: false,
        };
        (view, p.vel())
    }

    /// This wall as the accelerations see it: viscous velocities, viscous when no-slip.
    pub fn force_view(&self) -> SetView<'_, S> {
        let p = &self.particles;
        SetView {
            pos: p.pos(),
            vel: &self.visc_vel,
            mass: p.mass(),
            density: p.density(),
            pressure: p.pressure(),
            neighbors: &self.from_fluid,
            viscous: self.slip == Slip::NoSlip,
        }
    }

    /// The velocities this wall carries into the velocity gradient and the viscous term, m/s.
    pub fn viscous_velocities(&self) -> &[S::Vector] {
        &self.visc_vel
    }

    pub fn new(
        spec: WallSet<S>,
        params: &Params<S>,
        rho0: S::Real,
        support: S::Real,
    ) -> Result<Self, BuildError> {
        let velocity = spec.velocity();
        let (treatment, slip, moving, wetting) =
            (spec.treatment(), spec.slip(), spec.is_moving(), spec.wetting());
        let positions: Vec<S::Vector> =
            spec.into_positions().into_iter().map(|x| params.periodic.wrap(x)).collect();
        let mass = rho0 * S::Real::from_f64(params.volume);
        let mut particles = Particles::with_capacity(positions.len());
        particles.try_extend_uniform(&positions, mass, rho0)?;
        let n = particles.len();
        {
            let cols = particles.split_mut();
            cols.vel.fill(velocity);
        }
        let mut grid = CellGrid::new(support + S::Real::from_f64(params.skin), params.periodic)?;
        grid.rebuild(particles.pos())?;
        let mut own = Csr::default();
        let mut skin = crate::lists::WallSkin::default();
        if treatment == WallTreatment::Dynamic {
            // At support + skin, then cut to the support (the same list when the skin is 0).
            grid.query_chunked_into(particles.pos(), params.par, &mut skin.own)?;
            let pos = particles.pos();
            sph_neighbors::restrict_into(
                &skin.own,
                pos,
                pos,
                support,
                &params.periodic,
                params.par,
                &mut own,
            )?;
        }
        Ok(Self {
            particles,
            velocity,
            treatment,
            slip,
            wetting,
            moving,
            grid,
            from_fluid: Csr::default(),
            to_fluid: Csr::default(),
            own,
            visc_vel: vec![velocity; n],
            method: vec![DensityMethod::Mls; if treatment == WallTreatment::Dynamic { n } else { 0 }],
            rho_prev: Vec::new(),
            skin,
        })
    }

    /// This wall as a source set for sums over fluid targets.
    pub fn source(&self) -> SourceSet<'_, S> {
        let p = &self.particles;
        SourceSet { pos: p.pos(), mass: p.mass(), density: p.density(), neighbors: &self.from_fluid }
    }

    /// Moves a translating wall by `dt` (s), wrapping periodic axes.
    pub fn advance(&mut self, dt: S::Real, params: &Params<S>) {
        if !self.moving {
            return;
        }
        let v = self.velocity;
        let cols = self.particles.split_mut();
        for x in cols.pos.iter_mut() {
            *x = params.periodic.wrap(*x + v * dt);
        }
    }
}
