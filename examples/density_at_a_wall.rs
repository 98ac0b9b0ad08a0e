//! The foundation end to end: a 2D tank of fluid at rest with sampled walls, its neighbor
//! lists, and the density from the plain sum and from the MLS correction.
//!
//! ```sh
//! cargo run --release --example density_at_a_wall
//! ```
//!
//! It prints, per row of particles from the bottom (next to the floor) to the top (the free
//! surface), the mean density of the plain sum and of the MLS estimate against rho0: the plain
//! sum is 2.3 % high in the bulk, walls included, and about 16 % low in the surface row (0.82
//! of the bulk value away from the side walls); the MLS density is rho0 everywhere.

use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::glam::DVec2;
use sph_sim::core::{Csr, D2, Par, Particles, Periodicity, lattice};
use sph_sim::kernels::{
    DensityMethod, Kernel, MlsConfig, Neighborhood, SourceSet, WendlandC2, mls_density_into,
    summation_density_into,
};
use sph_sim::neighbors::CellGrid;

type S = D2<f64>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rho0 = 1000.0; // kg/m^3 (per unit depth in 2D: kg/m^2)
    let d = 0.002; // particle spacing, m
    let (nx, ny) = (50, 20); // 0.1 m x 0.04 m of water
    let kernel = WendlandC2::<S>::new(1.15 * d)?;
    let layers = layers_for_support(kernel.support_radius(), d)?;

    let hi = DVec2::new(nx as f64 * d, ny as f64 * d);
    let mut fluid = Particles::<S>::new();
    fluid.try_extend_uniform(
        &lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], d),
        rho0 * d * d,
        rho0,
    )?;
    // Walls up to twice the water depth, open at the top.
    let wall_pos =
        box_walls::<S>(DVec2::ZERO, DVec2::new(hi.x, 2.0 * hi.y), d, layers, Faces::open_top::<S>())?;
    let mut wall = Particles::<S>::new();
    wall.try_extend_uniform(&wall_pos, rho0 * d * d, rho0)?;

    // Neighbor lists: fluid against fluid (rebuilt as the fluid moves) and fluid against the
    // static wall (its grid is built once).
    let periodic = Periodicity::none();
    let mut fluid_grid = CellGrid::<S>::new(kernel.support_radius(), periodic)?;
    let mut wall_grid = CellGrid::<S>::new(kernel.support_radius(), periodic)?;
    fluid_grid.rebuild(fluid.pos())?;
    wall_grid.rebuild(wall.pos())?;
    let (mut ff, mut fw) = (Csr::new(), Csr::new());
    fluid_grid.query_into(fluid.pos(), Par::Rayon, &mut ff)?;
    wall_grid.query_into(fluid.pos(), Par::Rayon, &mut fw)?;

    let previous = fluid.density().to_vec();
    let sources = [
        SourceSet { pos: fluid.pos(), mass: fluid.mass(), density: &previous, neighbors: &ff },
        SourceSet { pos: wall.pos(), mass: wall.mass(), density: wall.density(), neighbors: &fw },
    ];
    let hood = Neighborhood { targets: fluid.pos(), sources: &sources, periodic: &periodic };
    let mut plain = vec![0.0; fluid.len()];
    summation_density_into(&kernel, &hood, Par::Rayon, &mut plain)?;
    let mut mls = previous.clone();
    let mut method = vec![DensityMethod::Mls; fluid.len()];
    mls_density_into(&kernel, &hood, &MlsConfig::default(), Par::Rayon, &mut mls, &mut method)?;

    println!("{} fluid and {} wall particles ({layers} wall layers), h/d = 1.15", fluid.len(), wall.len());
    println!("{:>4} {:>10} {:>14} {:>14}", "row", "height_m", "plain/rho0", "mls/rho0");
    for row in 0..ny {
        let cols = row * nx..(row + 1) * nx;
        let mean = |v: &[f64]| v[cols.clone()].iter().sum::<f64>() / nx as f64 / rho0;
        println!("{row:>4} {:>10.4} {:>14.6} {:>14.12}", (row as f64 + 0.5) * d, mean(&plain), mean(&mls));
    }
    let fallbacks = method.iter().filter(|m| **m != DensityMethod::Mls).count();
    let worst = mls.iter().map(|r| (r - rho0).abs() / rho0).fold(0.0, f64::max);
    println!("MLS: largest relative error {worst:.2e}, {fallbacks} Shepard fallbacks");
    // Write access for embedders: the store's columns are plain slices.
    fluid.split_mut().density.copy_from_slice(&mls);
    Ok(())
}
