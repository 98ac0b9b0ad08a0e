//! A viscosity model that is not in the crate, in one small `impl`: the Casson fluid
//! (`sqrt(tau) = sqrt(tau_y) + sqrt(eta_c gdot)`, Casson 1959), run in a plane slot driven by
//! a body force, and compared with its exact steady profile.
//!
//! ```sh
//! cargo run --release --example custom_rheology
//! ```
//!
//! The slot is 2H = 10 mm wide (d = H/8, periodic along x), water-like density, G = 1e4 Pa/m,
//! tau_y = 10 Pa, eta_c = 1 Pa s. It prints the SPH and exact velocity across the slot after
//! 0.05 s (steady) and the largest difference over the centre-line velocity.

use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::{D2, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::prelude::*;
use sph_sim::rheology::Rheology;

type S = D2<f64>;

/// Casson fluid, regularised at low shear by a viscosity cap.
#[derive(Clone, Copy, Debug)]
struct Casson {
    /// Yield stress, Pa.
    tau_y: f64,
    /// Casson viscosity, Pa s.
    eta_c: f64,
    /// Cap at vanishing shear, Pa s.
    eta_max: f64,
}

impl Rheology<f64> for Casson {
    fn viscosity(&self, gdot: f64) -> f64 {
        if gdot <= 0.0 {
            return self.eta_max;
        }
        ((self.tau_y / gdot).sqrt() + self.eta_c.sqrt()).powi(2).min(self.eta_max)
    }
    fn max_viscosity(&self) -> f64 {
        self.eta_max
    }
}

const H: f64 = 5e-3;
const G: f64 = 1e4;

/// Exact steady Casson slot profile: `u(y) = int_|y|^H gdot(G s) ds`, with
/// `gdot(tau) = (sqrt(tau) - sqrt(tau_y))^2 / eta_c` above the yield stress, 0 below.
fn exact(c: &Casson, y: f64) -> f64 {
    let gdot = |tau: f64| if tau > c.tau_y { (tau.sqrt() - c.tau_y.sqrt()).powi(2) / c.eta_c } else { 0.0 };
    let (a, n) = (y.abs(), 2000);
    let step = (H - a) / f64::from(n);
    (0..n).map(|i| gdot(G * (a + (f64::from(i) + 0.5) * step)) * step).sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let casson = Casson { tau_y: 10.0, eta_c: 1.0, eta_max: 100.0 };
    let n = 8; // particles over the half-width
    let d = H / f64::from(n);
    let nx = 8;
    let lx = f64::from(nx) * d;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx as usize, 2 * n as usize, 1], d);
    let layers = layers_for_support(2.3 * d, d)?;
    let faces = Faces { closed: [[false, false], [true, true], [false, false]] };
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(lx, 2.0 * H), d, layers, faces)?;
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(10.0)
        .rheology(casson)
        .gravity(DVec2::new(G / 1000.0, 0.0))
        .periodic(Periodicity::new(DVec2::ZERO, DVec2::new(lx, 1.0), [true, false, false])?)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls)?)
        .build()?;
    println!("viscous dt limit from eta_max: {:.2e} s", sim.limits().viscous);
    sim.run_until(0.05, |_, _| core::ops::ControlFlow::Continue(()))?;
    let f = sim.fluid();
    let mut rows: Vec<(f64, f64)> = f.pos().iter().zip(f.vel()).map(|(x, v)| (x.y - H, v.x)).collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let centre = exact(&casson, 0.0);
    println!("{:>8} {:>10} {:>10}", "y/H", "u_sph m/s", "u_exact");
    for (y, u) in rows.iter().step_by(2 * nx as usize) {
        println!("{:>8.3} {:>10.5} {:>10.5}", y / H, u, exact(&casson, *y));
    }
    let worst = rows.iter().map(|(y, u)| (u - exact(&casson, *y)).abs()).fold(0.0, f64::max) / centre;
    println!("{} steps; largest |u_sph - u_exact| / u_centre = {:.2} %", sim.steps(), 100.0 * worst);
    Ok(())
}
