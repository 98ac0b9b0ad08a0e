//! Implicit (backward-Euler) viscosity: accuracy against the analytic decay of a shear wave
//! far above the explicit limit, momentum conservation, refusals and reported failures.

use sph_sim::core::{D2, ParticleInit, Periodicity, lattice};
use sph_sim::glam::{DVec2, Vec2};
use sph_sim::rheology::{Cross, CrossMapping};
use sph_sim::{BuildError, Limit, SimulationBuilder, StepError, ViscosityMean, ViscousIntegration};

use crate::S;

/// Spacing, m, and the periodic box: 6 particles along x, `NY` along y.
const DS: f64 = 1e-3;
const NY: usize = 128;
const RHO0: f64 = 1000.0;
/// eta = 290 Pa s: the explicit viscous limit is 1/40 of the acoustic one at c = 10 m/s.
const ETA: f64 = 290.0;
/// Shear-wave amplitude, m/s.
const U: f64 = 1e-3;

/// A lattice particle at `x` moving at `v`.
fn init_at(x: DVec2, v: DVec2) -> ParticleInit<S> {
    ParticleInit { pos: x, vel: v, mass: RHO0 * DS * DS, density: RHO0 }
}

fn wave_number() -> f64 {
    2.0 * std::f64::consts::PI / (NY as f64 * DS)
}

/// A periodic box with the shear wave `u_x = U sin(k y)`.
fn shear_wave(integration: ViscousIntegration) -> SimulationBuilder<S> {
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [6, NY, 1], DS);
    let periodic =
        Periodicity::new(DVec2::ZERO, DVec2::new(6.0 * DS, NY as f64 * DS), [true, true, false]).unwrap();
    let k = wave_number();
    let init: Vec<_> = fluid.iter().map(|&x| init_at(x, DVec2::new(U * (k * x.y).sin(), 0.0))).collect();
    SimulationBuilder::<S>::new(DS)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .viscosity(ETA)
        .periodic(periodic)
        .viscous_integration(integration)
        .fluid_particles(&init)
}

/// The wave's amplitude: `2/N sum_i u_x,i sin(k y_i)`, m/s.
fn amplitude(pos: &[DVec2], vel: &[DVec2]) -> f64 {
    let k = wave_number();
    2.0 / pos.len() as f64 * pos.iter().zip(vel).map(|(x, v)| v.x * (k * x.y).sin()).sum::<f64>()
}

#[test]
fn a_shear_wave_decays_at_the_analytic_rate_at_forty_times_the_explicit_limit() {
    let mut sim = shear_wave(ViscousIntegration::implicit()).build().unwrap();
    let explicit_limit = sim.viscous_coefficient() * sim.smoothing_length().powi(2) / (ETA / RHO0);
    assert_eq!(sim.limits().viscous, f64::INFINITY, "implicit viscosity has no viscous limit");
    let a0 = amplitude(sim.fluid().pos(), sim.fluid().vel());
    let t_end = 1.4e-3;
    let mut max_iterations = 0;
    while sim.time() < t_end {
        let r = sim.step().unwrap();
        assert_eq!(r.limit, Limit::Acoustic);
        max_iterations = max_iterations.max(r.viscous_iterations);
        assert!(r.viscous_residual <= 1e-6, "residual {}", r.viscous_residual);
    }
    let dt = sim.time() / sim.steps() as f64;
    assert!(dt > 35.0 * explicit_limit, "dt {dt} s vs the explicit limit {explicit_limit} s");
    let nu = ETA / RHO0;
    let exact = (-nu * wave_number().powi(2) * sim.time()).exp();
    let measured = amplitude(sim.fluid().pos(), sim.fluid().vel()) / a0;
    // Backward Euler's own error here is (lambda dt)/2 lambda t, about 1 %.
    assert!((measured / exact - 1.0).abs() < 0.02, "decay {measured} vs exp(-nu k^2 t) = {exact}");
    assert!(max_iterations > 0 && max_iterations < 10, "iterations {max_iterations}");
}

#[test]
fn an_f32_scene_converges_with_the_default_tolerance() {
    type S32 = D2<f32>;
    let fluid = lattice::cell_centred_lattice::<S32>(Vec2::ZERO, [6, 64, 1], DS as f32);
    let periodic =
        Periodicity::new(Vec2::ZERO, Vec2::new(6.0 * DS as f32, 64.0 * DS as f32), [true, true, false])
            .unwrap();
    let k = 2.0 * std::f32::consts::PI / (64.0 * DS as f32);
    let init: Vec<_> = fluid
        .iter()
        .map(|&x| ParticleInit::<S32> {
            pos: x,
            vel: Vec2::new(1e-3 * (k * x.y).sin(), 0.0),
            mass: (RHO0 * DS * DS) as f32,
            density: RHO0 as f32,
        })
        .collect();
    let mut sim = SimulationBuilder::<S32>::new(DS)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .viscosity(ETA)
        .periodic(periodic)
        .viscous_integration(ViscousIntegration::implicit())
        .fluid_particles(&init)
        .build()
        .unwrap();
    for _ in 0..20 {
        let r = sim.step().unwrap();
        assert!(r.viscous_iterations < 100);
    }
}

/// A periodic 24 x 24 (576 particles, enough for the pool to split the per-particle sweeps) box of Cross fluid (eta from 0.1 to 100 Pa s) with a random velocity
/// field of +-1 cm/s.
fn random_box(
    integration: ViscousIntegration,
) -> sph_sim::Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), Cross<f64>> {
    random_box_with(integration, sph_sim::core::Par::Rayon)
}

/// A pseudo-random velocity component in [-1, 1) cm/s per call (a linear congruential
/// sequence with Knuth's MMIX constants from `seed`, the same every run).
fn velocity_noise(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
    }
}

/// [`random_box`] with the given parallelism.
fn random_box_with(
    integration: ViscousIntegration,
    par: sph_sim::core::Par,
) -> sph_sim::Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), Cross<f64>> {
    random_box_mean(integration, par, ViscosityMean::default())
}

/// [`random_box_with`] with the pair viscosity `mean`.
fn random_box_mean(
    integration: ViscousIntegration,
    par: sph_sim::core::Par,
    mean: ViscosityMean,
) -> sph_sim::Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), Cross<f64>> {
    let cross = Cross::bingham_with(0.1, 20.0, 1000.0, CrossMapping::Matched).unwrap();
    let mut noise = velocity_noise(0x2545_f491_4f6c_dd1d);
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [24, 24, 1], DS);
    let init: Vec<_> = fluid.iter().map(|&x| init_at(x, DVec2::new(noise(), noise()))).collect();
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::splat(24.0 * DS), [true, true, false]).unwrap();
    SimulationBuilder::<S>::new(DS)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .rheology(cross)
        .periodic(periodic)
        .viscous_integration(integration)
        .viscosity_mean(mean)
        .par(par)
        .fluid_particles(&init)
        .build()
        .unwrap()
}

#[test]
fn the_implicit_solve_is_bitwise_the_same_on_one_thread_and_on_the_pool() {
    // Matrix-vector products are per-particle gathers and inner products run in a fixed
    // order, so the thread count changes nothing.
    let mut seq = random_box_with(ViscousIntegration::implicit(), sph_sim::core::Par::Seq);
    let mut pool = random_box_with(ViscousIntegration::implicit(), sph_sim::core::Par::Rayon);
    for _ in 0..10 {
        let (a, b) = (seq.step().unwrap(), pool.step().unwrap());
        assert_eq!(a.viscous_iterations, b.viscous_iterations);
    }
    assert_eq!(seq.state_hash(), pool.state_hash());
}

#[test]
fn the_solve_conserves_momentum_with_a_varying_viscosity() {
    // The (geometric) pair viscosity is symmetric, so m_i c_ij = m_j c_ji and the solve
    // exchanges momentum in pairs.
    let mut sim = random_box(ViscousIntegration::Implicit { tolerance: 1e-12, max_iterations: 500 });
    let momentum = |f: &sph_sim::core::Particles<S>| {
        f.vel().iter().zip(f.mass()).fold(DVec2::ZERO, |p, (v, m)| p + *v * *m)
    };
    let total = |f: &sph_sim::core::Particles<S>| -> f64 {
        f.vel().iter().zip(f.mass()).map(|(v, m)| v.length() * m).sum()
    };
    let (p0, scale) = (momentum(sim.fluid()), total(sim.fluid()));
    for _ in 0..5 {
        let r = sim.step().unwrap();
        assert!(r.viscous_iterations > 0);
    }
    let drift = (momentum(sim.fluid()) - p0).length() / scale;
    assert!(drift < 1e-9, "momentum drift {drift:e} of sum m|v|");
    // The solve damped the random field (eta0 = 100 Pa s, dt nu0 / h^2 of order 10).
    let after = total(sim.fluid());
    assert!(after < 0.5 * scale, "sum m|v| {after} vs {scale} before");
}

#[test]
fn bad_implicit_settings_are_refused_with_the_value() {
    for (tolerance, max_iterations) in [(0.0, 10), (f64::NAN, 10), (0.5, 10), (1e-6, 0)] {
        let err = shear_wave(ViscousIntegration::Implicit { tolerance, max_iterations }).build().unwrap_err();
        match err {
            BuildError::ImplicitViscosityInvalid { tolerance: t, max_iterations: m } => {
                assert!(t.to_bits() == tolerance.to_bits() && m == max_iterations);
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn a_solve_that_runs_out_of_iterations_is_reported() {
    // A random field needs many iterations (a shear wave on a lattice is an eigenvector of
    // the operator and converges in one).
    let mut sim = random_box(ViscousIntegration::Implicit { tolerance: 1e-10, max_iterations: 1 });
    match sim.step() {
        Err(StepError::ViscousSolveFailed { step: 1, iterations: 1, residual, tolerance }) => {
            assert!(residual > tolerance && residual.is_finite(), "residual {residual}");
        }
        other => panic!("expected a failed solve, got {other:?}"),
    }
}

#[test]
fn explicit_and_implicit_agree_on_a_shear_wave_below_the_explicit_limit() {
    // The same operator: with dt at the explicit limit both integrate the same decay.
    let mut explicit = shear_wave(ViscousIntegration::Explicit).build().unwrap();
    let dt = explicit.limits().min().0;
    let mut implicit =
        shear_wave(ViscousIntegration::implicit()).time_step(sph_sim::TimeStep::Fixed(dt)).build().unwrap();
    for _ in 0..200 {
        explicit.step().unwrap();
        implicit.step().unwrap();
    }
    let a = amplitude(explicit.fluid().pos(), explicit.fluid().vel());
    let b = amplitude(implicit.fluid().pos(), implicit.fluid().vel());
    assert!((a / b - 1.0).abs() < 1e-3, "explicit {a} vs implicit {b}");
}

/// A periodic slot 8 d long and 16 d high between a fixed bottom and a top wall moving at
/// 1 cm/s, driven by a body force along x, with the given wall treatment and slip.
fn slot(
    integration: ViscousIntegration,
    treatment: sph_sim::boundary::WallTreatment,
    slip: sph_sim::boundary::Slip,
    ts: sph_sim::TimeStep,
) -> sph_sim::Simulation<S> {
    use sph_sim::boundary::WallSet;
    use sph_sim::boundary::sample::{Faces, box_walls};
    let (nx, ny) = (8, 16);
    let (lx, ly) = (nx as f64 * DS, ny as f64 * DS);
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], DS);
    let face = |bottom: bool| Faces { closed: [[false, false], [bottom, !bottom], [false, false]] };
    let bottom = box_walls::<S>(DVec2::ZERO, DVec2::new(lx, ly), DS, 3, face(true)).unwrap();
    let top = box_walls::<S>(DVec2::ZERO, DVec2::new(lx, ly), DS, 3, face(false)).unwrap();
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::new(lx, 1.0), [true, false, false]).unwrap();
    let wall = |w: Vec<DVec2>| WallSet::new(w).unwrap().with_treatment(treatment).with_slip(slip);
    SimulationBuilder::<S>::new(DS)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .viscosity(20.0)
        .gravity(DVec2::new(20.0, 0.0))
        .periodic(periodic)
        .time_step(ts)
        .viscous_integration(integration)
        .fluid_positions(&fluid)
        .wall(wall(bottom))
        .wall(wall(top).with_velocity(DVec2::new(0.01, 0.0)).unwrap())
        .build()
        .unwrap()
}

#[test]
fn implicit_and_explicit_agree_with_every_wall_treatment() {
    use sph_sim::boundary::{Slip, WallTreatment};
    // At the explicit limit both integrate the same operator with the same walls (Adami
    // extrapolated or dynamic no-slip velocities, free-slip walls outside the viscous sum, a
    // moving wall): the velocity fields after 300 steps agree to 1 % of their peak (measured:
    // 0.2 % with no-slip walls, the splitting's first-order difference; 2e-6 free-slip).
    for (treatment, slip) in [
        (WallTreatment::Adami2012, Slip::NoSlip),
        (WallTreatment::Dynamic, Slip::NoSlip),
        (WallTreatment::Adami2012, Slip::FreeSlip),
    ] {
        let probe = slot(ViscousIntegration::Explicit, treatment, slip, sph_sim::TimeStep::default());
        assert_eq!(probe.limits().min().1, Limit::Viscous);
        let dt = 0.9 * probe.limits().min().0;
        let fixed = sph_sim::TimeStep::Fixed(dt);
        let mut explicit = slot(ViscousIntegration::Explicit, treatment, slip, fixed);
        let mut implicit = slot(ViscousIntegration::implicit(), treatment, slip, fixed);
        for _ in 0..300 {
            explicit.step().unwrap();
            implicit.step().unwrap();
        }
        let peak = max_length(explicit.fluid().vel());
        let diff = max_difference(explicit.fluid().vel(), implicit.fluid().vel());
        assert!(peak > 1e-3, "{treatment:?} {slip:?}: the slot flows ({peak} m/s)");
        assert!(diff < 1e-2 * peak, "{treatment:?} {slip:?}: |v_exp - v_imp| {diff:e} of peak {peak:e}");
    }
}

/// The largest length of `v`.
fn max_length(v: &[DVec2]) -> f64 {
    v.iter().map(|x| x.length()).fold(0.0, f64::max)
}

/// The largest `|a_i - b_i|`.
fn max_difference(a: &[DVec2], b: &[DVec2]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (*x - *y).length()).fold(0.0, f64::max)
}

/// Steps an implicit scene three times, optionally cell-sorts it, removes every seventh
/// particle, steps three times, replaces the particles near one point by one added particle
/// and steps three more times: every solve runs and converges, and the velocities stay finite.
fn change_particles_and_step<R: sph_sim::rheology::Rheology<f64>>(
    sim: &mut sph_sim::Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), R>,
    sort: bool,
) {
    for _ in 0..3 {
        sim.step().unwrap();
    }
    if sort {
        let _ = sim.sort_fluid_by_cell().unwrap();
    }
    let removed = sim.remove_fluid(|i, _| i % 7 == 0);
    assert!(removed > 0);
    for _ in 0..3 {
        assert!(sim.step().unwrap().viscous_iterations > 0);
    }
    let extra = [init_at(DVec2::new(12.5 * DS, 12.5 * DS), DVec2::ZERO)];
    let _ = sim.remove_fluid(|_, x| (x - extra[0].pos).length() < 0.6 * DS);
    sim.add_fluid(&extra).unwrap();
    for _ in 0..3 {
        let r = sim.step().unwrap();
        assert!(r.viscous_residual <= 1e-6);
    }
    assert!(sim.fluid().vel().iter().all(|v| v.is_finite()));
}

#[test]
fn the_warm_start_survives_removed_and_added_particles() {
    // The solve starts from the last step's velocity change; after the particle set changes
    // that guess is dropped, and stepping goes on.
    change_particles_and_step(&mut random_box(ViscousIntegration::implicit()), false);
}

#[test]
fn the_pair_rate_viscosity_conserves_momentum_and_ignores_the_thread_count() {
    // gdot_ij is symmetric in the pair, so the pair viscosities are, and the pair forces of
    // the explicit sum and the coefficients of the implicit solve exchange momentum in pairs.
    let momentum = |f: &sph_sim::core::Particles<S>| {
        f.vel().iter().zip(f.mass()).fold(DVec2::ZERO, |p, (v, m)| p + *v * *m)
    };
    let total = |f: &sph_sim::core::Particles<S>| -> f64 {
        f.vel().iter().zip(f.mass()).map(|(v, m)| v.length() * m).sum()
    };
    let tight = ViscousIntegration::Implicit { tolerance: 1e-12, max_iterations: 500 };
    for integration in [ViscousIntegration::Explicit, tight] {
        let mut seq = random_box_mean(integration, sph_sim::core::Par::Seq, ViscosityMean::PairRate);
        let mut pool = random_box_mean(integration, sph_sim::core::Par::Rayon, ViscosityMean::PairRate);
        let (p0, scale) = (momentum(seq.fluid()), total(seq.fluid()));
        for _ in 0..5 {
            seq.step().unwrap();
            pool.step().unwrap();
        }
        assert_eq!(seq.state_hash(), pool.state_hash(), "{integration:?}");
        let drift = (momentum(seq.fluid()) - p0).length() / scale;
        assert!(drift < 1e-9, "{integration:?}: momentum drift {drift:e} of sum m|v|");
    }
}

#[test]
fn the_pair_rate_viscosity_is_the_particle_viscosity_in_a_linear_shear() {
    // v = (S y, 0) on a block: every corrected gradient is S e_x e_y^T, each pair's velocity
    // difference is what that gradient predicts (alpha = 1), so every pair carries eta(S) and
    // the accelerations are those of any mean of the (equal) particle viscosities.
    let cross = Cross::bingham_with(0.1, 20.0, 1000.0, CrossMapping::Matched).unwrap();
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [16, 16, 1], DS);
    let shear = 3.0;
    let init: Vec<_> = fluid.iter().map(|&x| init_at(x, DVec2::new(shear * x.y, 0.0))).collect();
    let build = |mean: ViscosityMean| {
        SimulationBuilder::<S>::new(DS)
            .reference_density(RHO0)
            .sound_speed(10.0)
            .rheology(cross)
            .viscosity_mean(mean)
            .fluid_particles(&init)
            .build()
            .unwrap()
    };
    let (geometric, pair) = (build(ViscosityMean::Geometric), build(ViscosityMean::PairRate));
    let peak = max_length(geometric.fluid().acc());
    let diff = max_difference(geometric.fluid().acc(), pair.fluid().acc());
    // The free surface's truncated sums give the block's edge a viscous acceleration.
    assert!(peak > 1e-3, "peak {peak} m/s^2");
    assert!(diff < 1e-9 * peak, "|a_geometric - a_pair| {diff:e} of {peak:e}");
}

#[test]
fn the_pair_rate_viscosity_survives_sorted_removed_and_added_particles() {
    // The kept gradients and velocities follow the particles through a cell sort and a
    // removal, and are recomputed after particles are added.
    let mut sim =
        random_box_mean(ViscousIntegration::implicit(), sph_sim::core::Par::Rayon, ViscosityMean::PairRate);
    change_particles_and_step(&mut sim, true);
}

#[test]
fn the_pair_rate_viscosity_runs_in_3d_and_conserves_momentum() {
    // The same rule in 3D: a periodic 8^3 box of the Cross fluid with a random velocity field,
    // explicit and implicit; the viscosities stay within [eta_B, eta0].
    use sph_sim::core::D3;
    use sph_sim::glam::DVec3;
    type S3 = D3<f64>;
    let cross = Cross::bingham_with(0.1, 20.0, 1000.0, CrossMapping::Matched).unwrap();
    let mut noise = velocity_noise(0x9e37_79b9_7f4a_7c15);
    let fluid = lattice::cell_centred_lattice::<S3>(DVec3::ZERO, [8, 8, 8], DS);
    let init: Vec<_> = fluid
        .iter()
        .map(|&x| ParticleInit::<S3> {
            pos: x,
            vel: DVec3::new(noise(), noise(), noise()),
            mass: RHO0 * DS.powi(3),
            density: RHO0,
        })
        .collect();
    let periodic = Periodicity::new(DVec3::ZERO, DVec3::splat(8.0 * DS), [true; 3]).unwrap();
    let momentum = |f: &sph_sim::core::Particles<S3>| {
        f.vel().iter().zip(f.mass()).fold(DVec3::ZERO, |p, (v, m)| p + *v * *m)
    };
    // Solved tightly: the implicit solve conserves momentum to its tolerance.
    let tight = ViscousIntegration::Implicit { tolerance: 1e-12, max_iterations: 500 };
    for integration in [ViscousIntegration::Explicit, tight] {
        let mut sim = SimulationBuilder::<S3>::new(DS)
            .reference_density(RHO0)
            .sound_speed(10.0)
            .rheology(cross)
            .viscosity_mean(ViscosityMean::PairRate)
            .viscous_integration(integration)
            .periodic(periodic)
            .fluid_particles(&init)
            .build()
            .unwrap();
        let scale: f64 = sim.fluid().vel().iter().zip(sim.fluid().mass()).map(|(v, m)| v.length() * m).sum();
        let p0 = momentum(sim.fluid());
        for _ in 0..5 {
            sim.step().unwrap();
        }
        let drift = (momentum(sim.fluid()) - p0).length() / scale;
        assert!(drift < 1e-9, "{integration:?}: momentum drift {drift:e} of sum m|v|");
        assert!(sim.viscosities().iter().all(|e| (0.1..=100.0 * (1.0 + 1e-12)).contains(e)));
    }
}
