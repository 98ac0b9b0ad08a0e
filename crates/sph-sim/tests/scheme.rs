//! Properties of the scheme: rest, determinism, conservation, blow-up detection.

use proptest::prelude::*;
use sph_sim::core::{D3, Par, ParticleInit, lattice};
use sph_sim::glam::{DVec2, DVec3};
use sph_sim::{BlowUp, SimulationBuilder, StepError};

use crate::{S, tank, tank_builder};

#[test]
fn a_column_in_a_tank_stays_near_rest() {
    let mut sim = tank();
    for _ in 0..200 {
        let r = sim.step().unwrap();
        assert!(r.max_density_error < 0.01, "density error {}", r.max_density_error);
    }
    // Free fall over 200 steps (~0.03 s) would reach ~0.3 m/s; the walls hold the column, and
    // what remains is the settling transient of a column started at uniform density, of order
    // g H / c = 9.81 * 0.1 / 15 = 0.065 m/s.
    let vmax = sim.fluid().vel().iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(vmax < 0.1, "max speed {vmax}");
    assert!(sim.fluid().pos().iter().all(|x| x.y > 0.0 && x.x > 0.0 && x.x < 0.1));
}

#[test]
fn sequential_and_parallel_runs_are_bitwise_identical() {
    let mut a = tank_builder().par(Par::Seq).build().unwrap();
    let mut b = tank_builder().par(Par::Rayon).build().unwrap();
    for _ in 0..50 {
        let (ra, rb) = (a.step().unwrap(), b.step().unwrap());
        assert_eq!(ra.dt.to_bits(), rb.dt.to_bits());
    }
    assert_eq!(a.fluid().pos(), b.fluid().pos());
    assert_eq!(a.fluid().vel(), b.fluid().vel());
    assert_eq!(a.fluid().density(), b.fluid().density());
    assert_eq!(a.state_hash(), b.state_hash());
    // One ulp of one velocity component changes the hash.
    let before = a.state_hash();
    let v = &mut a.fluid_columns_mut().vel[7];
    v.x = f64::from_bits(v.x.to_bits() + 1);
    assert_ne!(a.state_hash(), before);
}

#[test]
fn a_far_too_low_sound_speed_is_reported_as_blow_up() {
    // c = 0.3 m/s: gravity compresses the 0.1 m column by rho g H / (rho c^2) ~ 10: the weakly
    // compressible band is left, and the step says which particle and when.
    let mut sim = tank_builder().sound_speed(0.3).build().unwrap();
    let err = (0..20_000).find_map(|_| sim.step().err()).expect("blow-up detected");
    match err {
        StepError::DensityBlowUp { step, ratio, .. } => {
            assert!(step > 1);
            assert!((ratio - 1.0).abs() > 0.5, "ratio {ratio}");
        }
        // The column falls faster than c = 0.3 m/s within 0.03 s: the runaway-speed check.
        StepError::RunawaySpeed { step, speed, bound, .. } => {
            assert!(step > 1);
            assert!(speed > bound && (bound - 0.3).abs() < 1e-12, "speed {speed}, bound {bound}");
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_runaway_speed_is_reported_with_the_particle() {
    // c0 = 15 m/s is the default bound; particle 42 is given 20 m/s.
    let mut sim = tank();
    sim.fluid_columns_mut().vel[42] = DVec2::new(0.0, 20.0);
    match sim.step() {
        Err(StepError::RunawaySpeed { step: 1, particle: 42, speed, bound }) => {
            assert!(speed > 19.0 && (bound - 15.0).abs() < 1e-12, "speed {speed}, bound {bound}");
        }
        other => panic!("unexpected {other:?}"),
    }
    // A bound set by the user, and off.
    let mut sim = tank_builder().max_speed(f64::INFINITY).build().unwrap();
    sim.fluid_columns_mut().vel[42] = DVec2::new(0.0, 20.0);
    assert!(sim.step().is_ok());
    for bad in [f64::NAN, 0.0, -1.0] {
        match tank_builder().max_speed(bad).build() {
            Err(sph_sim::BuildError::SpeedBoundInvalid { speed }) => assert!(speed.is_nan() || speed == bad),
            other => panic!("{bad}: unexpected {:?}", other.err()),
        }
    }
}

#[test]
fn quarantine_removes_and_records_blown_up_particles() {
    let mut sim = tank_builder().on_blow_up(BlowUp::Quarantine { max_particles: 10 }).build().unwrap();
    let n = sim.fluid().len();
    sim.fluid_columns_mut().vel[42] = DVec2::new(0.0, 20.0);
    let r = sim.step().expect("the run goes on");
    assert_eq!(r.quarantined, 1);
    assert_eq!(sim.fluid().len(), n - 1);
    let q = sim.quarantined()[0];
    assert_eq!((q.step, q.particle, q.quantity), (1, 42, "speed"));
    assert!(q.value > 19.0 && q.position[1] > 0.0);
    // The rest is re-evaluated without it and keeps stepping, all finite.
    for _ in 0..20 {
        assert_eq!(sim.step().unwrap().quarantined, 0);
    }
    let f = sim.fluid();
    assert!(f.pos().iter().chain(f.vel()).chain(f.acc()).all(|v| v.is_finite()));
    assert!(f.density().iter().chain(f.pressure()).all(|x| x.is_finite()));

    // A NaN velocity: the particle goes before it reaches a neighbour, named as non-finite,
    // and no NaN is left behind.
    let mut sim = tank_builder().on_blow_up(BlowUp::Quarantine { max_particles: 10 }).build().unwrap();
    sim.fluid_columns_mut().vel[7] = DVec2::new(f64::NAN, 0.0);
    let mut removed = 0;
    for _ in 0..5 {
        removed += sim.step().expect("within the allowance").quarantined;
    }
    assert_eq!(removed, 1, "only the NaN particle goes");
    assert!(sim.quarantined().iter().any(|q| q.step == 1 && q.particle == 7 && q.quantity == "velocity"));
    let f = sim.fluid();
    assert!(f.pos().iter().chain(f.vel()).chain(f.acc()).all(|v| v.is_finite()));
    assert!(f.density().iter().chain(f.pressure()).all(|x| x.is_finite()));

    // More than the allowance stops the run, naming the count.
    let mut sim = tank_builder().on_blow_up(BlowUp::Quarantine { max_particles: 1 }).build().unwrap();
    sim.fluid_columns_mut().vel[3] = DVec2::new(0.0, 30.0);
    sim.fluid_columns_mut().vel[50] = DVec2::new(0.0, -30.0);
    assert_eq!(sim.step().unwrap_err(), StepError::QuarantineFull { step: 1, count: 2, allowed: 1 });
}

fn droplet(velocities: &[(f64, f64)]) -> sph_sim::Simulation<S> {
    let d = 0.001;
    let pos = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [8, 8, 1], d);
    let fluid: Vec<ParticleInit<S>> = pos
        .iter()
        .zip(velocities.iter().cycle())
        .map(|(&p, &(u, v))| ParticleInit {
            pos: p,
            vel: DVec2::new(u, v),
            mass: 1000.0 * d * d,
            density: 1000.0,
        })
        .collect();
    SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(20.0)
        .viscosity(1e-2)
        .artificial_viscosity(0.1)
        .fluid_particles(&fluid)
        .build()
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Pair forces are antisymmetric: total momentum changes by round-off only.
    #[test]
    fn momentum_is_conserved_for_any_velocity_field(
        v in proptest::collection::vec((-0.5f64..0.5, -0.5f64..0.5), 64)
    ) {
        let mut sim = droplet(&v);
        let p = |s: &sph_sim::Simulation<S>| {
            s.fluid().vel().iter().zip(s.fluid().mass()).fold(DVec2::ZERO, |p, (v, m)| p + *v * *m)
        };
        let m: f64 = sim.fluid().mass().iter().sum();
        let p0 = p(&sim);
        for _ in 0..20 {
            sim.step().unwrap();
        }
        prop_assert!((p(&sim) - p0).length() / (m * 0.5) < 20.0 * 1e-13);
    }
}

#[test]
fn three_dimensional_block_steps() {
    type S3 = D3<f64>;
    let d = 0.01;
    let pos = lattice::cell_centred_lattice::<S3>(DVec3::ZERO, [6, 6, 6], d);
    let mut sim = SimulationBuilder::<S3>::new(d)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .fluid_positions(&pos)
        .build()
        .unwrap();
    for _ in 0..20 {
        let r = sim.step().unwrap();
        assert!(r.max_density_error < 1e-3, "{}", r.max_density_error);
    }
    // At rest and without gravity, nothing moves.
    assert!(sim.fluid().vel().iter().all(|v| v.length() < 1e-9));
}

#[test]
fn dynamic_boundary_walls_hold_the_column_too() {
    use sph_sim::boundary::sample::{Faces, box_walls};
    use sph_sim::boundary::{WallSet, WallTreatment};
    let d = crate::D;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], d);
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.1, 0.2), d, 3, Faces::open_top::<S>()).unwrap();
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(15.0)
        .viscosity(1e-3)
        .gravity(DVec2::new(0.0, -9.81))
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).unwrap().with_treatment(WallTreatment::Dynamic))
        .build()
        .unwrap();
    for _ in 0..400 {
        let r = sim.step().unwrap();
        assert!(r.max_density_error < 0.02, "density error {}", r.max_density_error);
    }
    // The wall density rose where the column presses on it: the floor carries pressure.
    let wall = sim.wall(0).unwrap();
    let floor_p = wall
        .pos()
        .iter()
        .zip(wall.pressure())
        .filter(|(x, _)| x.y < 0.0 && x.y > -0.01)
        .map(|(_, p)| *p)
        .fold(0.0, f64::max);
    assert!(floor_p > 0.3 * 1000.0 * 9.81 * 0.1, "floor pressure {floor_p}");
    assert!(sim.fluid().pos().iter().all(|x| x.y > 0.0));
}

#[test]
fn a_newtonian_scene_computes_no_shear_rate_and_a_cross_one_does() {
    use sph_sim::rheology::Cross;
    let mut newtonian = tank();
    newtonian.step().unwrap();
    assert!(newtonian.shear_rates().is_empty() && newtonian.viscosities().is_empty());
    let mut cross = tank_builder().rheology(Cross::bingham(0.1, 20.0).unwrap()).build().unwrap();
    cross.step().unwrap();
    let n = cross.fluid().len();
    assert_eq!((cross.shear_rates().len(), cross.viscosities().len()), (n, n));
    // A nearly resting column barely shears: every particle sits near eta0 = 100 Pa s.
    assert!(cross.viscosities().iter().all(|&e| e > 0.1 && e <= 100.0));
}

#[test]
fn the_viscous_limit_comes_from_the_largest_viscosity_of_the_model() {
    use sph_sim::rheology::Cross;
    use sph_sim::{BuildError, Limit, TimeStep};
    // eta0 = 1000 eta_B = 1000 Pa s, rho 1000, h = 0.0115 m. The checkerboard mode of the
    // lattice-normalised Morris operator (Wendland C4, h/d = 1.15, 2D) has lambda h^2 / nu =
    // 7.644466 (computed independently by a Brillouin-zone scan); the limit is 0.6 x 2 / lambda.
    let model = Cross::bingham(1.0, 20.0).unwrap();
    let limit = 0.6 * 2.0 / 7.644466 * 0.0115f64.powi(2) * 1000.0 / 1000.0;
    let sim = tank_builder().rheology(model).build().unwrap();
    assert!((sim.limits().viscous - limit).abs() < 1e-5 * limit, "{} vs {limit}", sim.limits().viscous);
    assert!((sim.viscous_coefficient() - 0.6 * 2.0 / 7.644466).abs() < 1e-5);
    // A fixed dt twice the viscous limit is refused.
    let e = tank_builder().rheology(model).time_step(TimeStep::Fixed(2.0 * limit)).build().unwrap_err();
    assert!(matches!(e, BuildError::TimeStepAboveLimit { which: Limit::Viscous, .. }), "{e:?}");
}

#[test]
fn reinit_near_walls_off_leaves_wall_neighbours_on_the_continuity_density() {
    use sph_sim::DensityMode;
    let filtered = |near: bool| {
        let mut sim = tank_builder()
            .density_mode(DensityMode::Continuity { reinit_every: 1 })
            .reinit_near_walls(near)
            .build()
            .unwrap();
        sim.step().unwrap();
        sim
    };
    let mut plain =
        tank_builder().density_mode(DensityMode::Continuity { reinit_every: u32::MAX }).build().unwrap();
    plain.step().unwrap();
    let (off, on) = (filtered(false), filtered(true));
    // Wall neighbours: the particles within 2.3 d of the floor or a side wall (x, y < 0.023 or
    // x > 0.077); the tank interior is the rest.
    let near = |x: &DVec2| x.y < 0.023 || x.x < 0.023 || x.x > 0.077;
    let mut interior_changed = false;
    for (i, x) in off.fluid().pos().iter().enumerate() {
        if near(x) {
            assert_eq!(
                off.fluid().density()[i],
                plain.fluid().density()[i],
                "wall neighbour {i} was filtered"
            );
        } else {
            interior_changed |= off.fluid().density()[i] != plain.fluid().density()[i];
        }
    }
    assert!(interior_changed, "the interior is still filtered");
    // With the default (on) the wall neighbours are filtered too.
    assert!(on.fluid().density().iter().zip(plain.fluid().density()).any(|(a, b)| a != b));
}

#[test]
fn the_wall_guard_keeps_fluid_out_of_the_walls() {
    // Particle 0 of the tank put 0.3 d above a floor particle, moving into it at 1 m/s (as
    // the zero-pressure tip of a spreading lamella does, docs/robustness.md). Without the
    // guard it ends the step closer than d/2; with it, at d/2 from every wall particle.
    let d = crate::D;
    let floor = DVec2::new(0.5 * d, -0.5 * d);
    let run = |guard: bool| {
        let b = if guard { tank_builder().wall_guard(0.5) } else { tank_builder() };
        let mut sim = b.build().unwrap();
        let cols = sim.fluid_columns_mut();
        cols.pos[0] = floor + DVec2::new(0.0, 0.3 * d);
        cols.vel[0] = DVec2::new(0.0, -1.0);
        let r = sim.step().unwrap();
        let walls = sim.wall(0).unwrap().pos();
        let x = sim.fluid().pos()[0];
        (walls.iter().map(|w| (x - *w).length()).fold(f64::INFINITY, f64::min) / d, r.guarded)
    };
    let (unguarded, none) = run(false);
    assert!(unguarded < 0.5 && none == 0, "unguarded closest {unguarded} d");
    let (guarded, moved) = run(true);
    assert!(guarded >= 0.5 * (1.0 - 1e-9), "guarded closest {guarded} d");
    assert!(moved >= 1, "the guard never acted");
    for bad in [0.0, 1.5, f64::NAN] {
        match tank_builder().wall_guard(bad).build() {
            Err(sph_sim::BuildError::WallGuardOutOfRange { fraction }) => {
                assert!(fraction.is_nan() || fraction == bad);
            }
            other => panic!("{bad}: unexpected {:?}", other.err()),
        }
    }
}

#[test]
fn reordering_into_cell_order_carries_every_particle_quantity() {
    let mut sim = crate::tank();
    let n = sim.fluid().len();
    let forces: Vec<DVec2> = (0..n).map(|i| DVec2::new(i as f64 * 1e-6, 0.0)).collect();
    sim.set_external_forces(&forces).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let before = (sim.fluid().pos().to_vec(), sim.fluid().vel().to_vec(), sim.fluid().density().to_vec());
    let perm = sim.sort_fluid_by_cell().unwrap().to_vec();
    let mut seen = vec![false; n];
    for &p in &perm {
        assert!(!seen[p as usize], "a permutation");
        seen[p as usize] = true;
    }
    assert!(
        perm.iter().enumerate().any(|(k, &p)| k != p as usize),
        "the lattice order is not the cell order"
    );
    for (k, &p) in perm.iter().enumerate() {
        let p = p as usize;
        assert_eq!(sim.fluid().pos()[k], before.0[p]);
        assert_eq!(sim.fluid().vel()[k], before.1[p]);
        assert_eq!(sim.fluid().density()[k], before.2[p]);
        assert_eq!(sim.external_forces()[k], forces[p], "external forces follow their particles");
    }
    assert_eq!(sim.sort_permutation(), &perm[..]);
    // The lists were rebuilt for the new order: each particle lists itself.
    for k in 0..n {
        assert!(sph_sim::core::NeighborList::neighbors(sim.neighbors(), k).contains(&(k as u32)));
    }
}

#[test]
fn a_run_reordered_every_five_steps_follows_the_unsorted_one() {
    let mut plain = crate::tank();
    let mut sorted = crate::tank_builder().sort_every(5).build().unwrap();
    // id[k]: the original index of the particle at slot k of the sorted run.
    let mut id: Vec<usize> = (0..sorted.fluid().len()).collect();
    for step in 1..=60u64 {
        plain.step().unwrap();
        sorted.step().unwrap();
        if step % 5 == 0 {
            id = sorted.sort_permutation().iter().map(|&p| id[p as usize]).collect();
        }
    }
    let worst = (0..id.len())
        .map(|k| (sorted.fluid().pos()[k] - plain.fluid().pos()[id[k]]).length())
        .fold(0.0, f64::max);
    // Only the order of the sums differs: round-off, far below the spacing.
    assert!(worst < 1e-9 * crate::D, "positions differ by {worst:e} m");
}

#[test]
fn the_continuity_rate_is_exact_for_a_linear_velocity_field() {
    // v = A x: the gradient-corrected divergence is exact for linear fields, so every particle
    // whose moment matrix is well conditioned (here: all of a jittered 3D block, free surface
    // included) has d rho/dt = -rho tr(A). One step of 1e-9 s (the pressure's kick changes
    // the velocities by about 1e-9 relative).
    let d = 0.01;
    let a = [[0.3, -0.2, 0.1], [0.05, -0.4, 0.2], [0.1, 0.15, 0.25]];
    let trace = a[0][0] + a[1][1] + a[2][2];
    let mut rng = 12345u64;
    let mut jitter = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 33) as f64 / f64::from(1u32 << 31) - 0.5) * 0.2 * d
    };
    let particles: Vec<ParticleInit<D3<f64>>> =
        lattice::cell_centred_lattice::<D3<f64>>(DVec3::ZERO, [7, 7, 7], d)
            .into_iter()
            .map(|p| {
                let x = p + DVec3::new(jitter(), jitter(), jitter());
                let v = DVec3::new(
                    a[0][0] * x.x + a[0][1] * x.y + a[0][2] * x.z,
                    a[1][0] * x.x + a[1][1] * x.y + a[1][2] * x.z,
                    a[2][0] * x.x + a[2][1] * x.y + a[2][2] * x.z,
                );
                ParticleInit { pos: x, vel: v, mass: 1000.0 * d * d * d, density: 1000.0 }
            })
            .collect();
    let dt = 1e-9;
    let mut sim = SimulationBuilder::<D3<f64>>::new(d)
        .reference_density(1000.0)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .density_mode(sph_sim::DensityMode::Continuity { reinit_every: 1000 })
        .time_step(sph_sim::TimeStep::FixedUnchecked(dt))
        .fluid_particles(&particles)
        .build()
        .unwrap();
    sim.step().unwrap();
    for (i, rho) in sim.fluid().density().iter().enumerate() {
        let rate = (rho - 1000.0) / (1000.0 * dt);
        assert!((rate + trace).abs() < 1e-5 * trace.abs(), "particle {i}: rate {rate}, want {}", -trace);
    }
}

#[test]
fn velocity_components_below_the_floor_are_zeroed_and_others_kept() {
    // f32, c0 = 10 m/s: the floor eps^2 c0 is 1.4e-13 m/s. A subnormal component (1e-40) and
    // one just under the floor are zeroed by the kick; one well above it is kept to round-off.
    use sph_sim::core::D2;
    use sph_sim::glam::Vec2;
    let d = 0.01f32;
    let particles = [
        ParticleInit::<D2<f32>> {
            pos: Vec2::new(0.0, 0.0),
            vel: Vec2::new(1e-40, 1e-13),
            mass: 0.1,
            density: 1000.0,
        },
        ParticleInit::<D2<f32>> {
            pos: Vec2::new(1.0, 0.0),
            vel: Vec2::new(1e-9, -2e-6),
            mass: 0.1,
            density: 1000.0,
        },
    ];
    let mut sim = SimulationBuilder::<D2<f32>>::new(f64::from(d))
        .reference_density(1000.0)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .fluid_particles(&particles)
        .build()
        .unwrap();
    sim.step().unwrap();
    let v = sim.fluid().vel();
    assert_eq!(v[0], Vec2::ZERO, "{:?}", v[0]);
    assert!((v[1].x - 1e-9).abs() < 1e-15 && (v[1].y + 2e-6).abs() < 1e-12, "{:?}", v[1]);
}

/// End positions of a 2D Taylor-Green vortex (12 x 12 in a periodic unit square, Re = 100,
/// c = 10 m/s) after 0.05 s in `steps` equal steps under `scheme`, `density` and `shifting`.
fn vortex_positions(
    steps: u32,
    scheme: sph_sim::TimeScheme,
    density: sph_sim::DensityMode,
    shifting: sph_sim::Shifting,
) -> Vec<DVec2> {
    use std::f64::consts::PI;
    let n = 12;
    let d = 1.0 / f64::from(n);
    let eos = sph_sim::eos::Tait::new(1.0, 10.0).unwrap();
    let fluid: Vec<ParticleInit<S>> = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [12, 12, 1], d)
        .into_iter()
        .map(|p| {
            let pressure = -0.25 * ((4.0 * PI * p.x).cos() + (4.0 * PI * p.y).cos());
            let rho = sph_sim::eos::EquationOfState::density(&eos, pressure).unwrap();
            let (a, b) = (2.0 * PI * p.x, 2.0 * PI * p.y);
            ParticleInit {
                pos: p,
                vel: DVec2::new(-a.cos() * b.sin(), a.sin() * b.cos()),
                mass: rho * d * d,
                density: rho,
            }
        })
        .collect();
    let periodic = sph_sim::core::Periodicity::new(DVec2::ZERO, DVec2::ONE, [true, true, false]).unwrap();
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(1.0)
        .sound_speed(10.0)
        .viscosity(0.01)
        .periodic(periodic)
        .density_mode(density)
        .time_scheme(scheme)
        .shifting(shifting)
        // 0.05 s in `steps` steps; 30 steps are within the acoustic limit here.
        .time_step(sph_sim::TimeStep::Fixed(0.05 / f64::from(steps)))
        .fluid_particles(&fluid)
        .build()
        .unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim.fluid().pos().to_vec()
}

/// Ratios of the RMS position differences between runs at dt, dt/2 and dt/4: 2 for a first
/// order scheme, 4 for a second-order one.
fn convergence_ratio(scheme: sph_sim::TimeScheme, density: sph_sim::DensityMode) -> f64 {
    let runs: Vec<Vec<DVec2>> =
        [30, 60, 120].iter().map(|&k| vortex_positions(k, scheme, density, sph_sim::Shifting::Off)).collect();
    let rms = |a: &[DVec2], b: &[DVec2]| {
        let s: f64 = a
            .iter()
            .zip(b)
            .map(|(p, q)| {
                let mut e = *p - *q;
                // Periodic wrap of the difference.
                e -= e.round();
                e.length_squared()
            })
            .sum();
        (s / a.len() as f64).sqrt()
    };
    rms(&runs[0], &runs[1]) / rms(&runs[1], &runs[2])
}

#[test]
fn the_second_order_scheme_converges_at_second_order_in_dt() {
    use sph_sim::{DensityMode, TimeScheme};
    // Continuity density without re-initialisation (a step-count schedule would differ
    // between the runs), and summation density.
    let continuity = DensityMode::Continuity { reinit_every: u32::MAX };
    for density in [continuity, DensityMode::Summation] {
        let ratio = convergence_ratio(TimeScheme::SecondOrder, density);
        assert!((3.5..4.5).contains(&ratio), "{density:?}: ratio {ratio}, second order is 4");
    }
    // The default evaluates the state at x^{n+1} with v^{n+1/2}: first order.
    let ratio = convergence_ratio(TimeScheme::KickDriftKick, continuity);
    assert!((1.8..2.2).contains(&ratio), "default: ratio {ratio}, first order is 2");
}

#[test]
fn free_surface_shifting_without_a_free_surface_is_the_fickian_shift() {
    use sph_sim::{DensityMode, Shifting, TimeScheme};
    let run = |shifting| vortex_positions(30, TimeScheme::KickDriftKick, DensityMode::default(), shifting);
    let fickian = run(Shifting::Fickian { coefficient: 2.0 });
    // The periodic vortex has no free surface: the band is empty and the shift is Fickian's,
    // bitwise.
    assert_eq!(run(Shifting::FreeSurface { coefficient: 2.0 }), fickian);
    // And the shift does act: the end positions move off the unshifted ones.
    let off = run(Shifting::Off);
    let moved = fickian.iter().zip(&off).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(moved > 1e-6, "the shift moved no particle more than {moved} m");
}

/// A `cells` lattice of water (spacing `D`, rest density, c = 10 m/s, mu = 1e-3 Pa s, no
/// gravity) moving uniformly at `u` m/s along x in the box `periodic`.
fn drifting_lattice(
    cells: [usize; 2],
    u: f64,
    periodic: sph_sim::core::Periodicity<S>,
) -> SimulationBuilder<S> {
    let fluid: Vec<ParticleInit<S>> =
        lattice::cell_centred_lattice::<S>(DVec2::ZERO, [cells[0], cells[1], 1], crate::D)
            .into_iter()
            .map(|pos| ParticleInit {
                pos,
                vel: DVec2::new(u, 0.0),
                mass: 1000.0 * crate::D * crate::D,
                density: 1000.0,
            })
            .collect();
    SimulationBuilder::<S>::new(crate::D)
        .reference_density(1000.0)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .periodic(periodic)
        .fluid_particles(&fluid)
}

/// The y positions, m, of a film 12 d wide (periodic in x) and 8 d thick, free above and
/// below, translating at 1 m/s along x without gravity, after 20 steps with `shifting`.
fn film_heights(shifting: sph_sim::Shifting) -> Vec<f64> {
    use sph_sim::core::Periodicity;
    let (nx, ny) = (12, 8);
    let periodic =
        Periodicity::new(DVec2::ZERO, DVec2::new(nx as f64 * crate::D, 1.0), [true, false, false]).unwrap();
    let mut sim = drifting_lattice([nx, ny], 1.0, periodic).shifting(shifting).build().unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    sim.fluid().pos().iter().map(|x| x.y).collect()
}

#[test]
fn free_surface_shifting_pushes_no_row_out_through_the_surface() {
    use sph_sim::Shifting;
    let off = film_heights(Shifting::Off);
    let largest = |a: &[f64]| a.iter().zip(&off).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // The Fickian shift moves the rows under the surfaces (full Shepard sums, concentration
    // falling outwards) out through them: 2.3e-4 d in 20 steps.
    let fickian = largest(&film_heights(Shifting::Fickian { coefficient: 2.0 }));
    assert!(fickian > 1e-4 * crate::D, "the Fickian shift moved no row: {fickian} m");
    // The band takes the outward part (along the surfaces' normals, y) off the shifts under
    // a surface, all of it on the first row (the one the Fickian shift moves here; the
    // second row's support is full), and here every such shift points straight out of the
    // film: the heights are the unshifted ones to round-off (measured: identical).
    let band = largest(&film_heights(Shifting::FreeSurface { coefficient: 2.0 }));
    assert!(band < 1e-9 * crate::D, "the band moved a particle {band} m across the surface");
}

/// Positions after one step of a disordered 12 x 6 block of water sliding at 1 m/s along a
/// floor (periodic in x, three wall layers below, no gravity) with `shifting`, and which
/// particles had a wall particle within 2h at the start.
fn sliding_block(shifting: sph_sim::Shifting) -> (Vec<DVec2>, Vec<bool>) {
    use sph_sim::boundary::WallSet;
    use sph_sim::core::Periodicity;
    let (nx, ny, d) = (12usize, 6usize, crate::D);
    let width = nx as f64 * d;
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::new(width, 1.0), [true, false, false]).unwrap();
    // A deterministic scatter of 0.1 d (a Weyl sequence) so that the concentration gradient
    // is nowhere zero.
    let fluid: Vec<ParticleInit<S>> = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], d)
        .into_iter()
        .enumerate()
        .map(|(k, pos)| {
            let k = k as f64;
            let jitter =
                DVec2::new((k * 0.618_033_988_75).fract() - 0.5, (k * 0.414_213_562_37).fract() - 0.5);
            ParticleInit {
                pos: pos + jitter * (0.2 * d),
                vel: DVec2::new(1.0, 0.0),
                mass: 1000.0 * d * d,
                density: 1000.0,
            }
        })
        .collect();
    let floor = lattice::cell_centred_lattice::<S>(DVec2::new(0.0, -3.0 * d), [nx, 3, 1], d);
    let near: Vec<bool> = fluid.iter().map(|p| p.pos.y < 2.3 * d - 0.5 * d).collect();
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .periodic(periodic)
        .fluid_particles(&fluid)
        .wall(WallSet::new(floor).unwrap())
        .shifting(shifting)
        .build()
        .unwrap();
    sim.step().unwrap();
    (sim.fluid().pos().to_vec(), near)
}

#[test]
fn free_surface_shifting_holds_the_particles_next_to_a_wall() {
    use sph_sim::Shifting;
    let (off, near) = sliding_block(Shifting::Off);
    let moved = |pos: &[DVec2], keep: bool| {
        pos.iter()
            .zip(&off)
            .zip(&near)
            .filter(|(_, n)| **n == keep)
            .map(|((a, b), _)| (*a - *b).length())
            .fold(0.0, f64::max)
    };
    // The Fickian shift moves the rows along the floor (their Shepard sums, walls counted,
    // are full): by the contact line of a drop it slides them along the wall past the line.
    let (fickian, _) = sliding_block(Shifting::Fickian { coefficient: 2.0 });
    assert!(moved(&fickian, true) > 1e-6 * crate::D, "the Fickian shift moved no particle by the wall");
    // The free-surface rule holds every particle with a wall particle within 2h: those next
    // to the floor are where the unshifted step puts them, to the last bit (the shift
    // follows the drift, so the other particles' shifts have not acted on them yet), while
    // the block's interior is still shifted.
    let (band, _) = sliding_block(Shifting::FreeSurface { coefficient: 2.0 });
    assert_eq!(moved(&band, true), 0.0, "the band shifted a particle next to the wall");
    assert!(moved(&band, false) > 1e-6 * crate::D, "the band shifted nothing away from the wall");
}

/// A periodic 8 x 8 block of water (no walls, no gravity) moving uniformly at `u` m/s along x,
/// re-initialised every 5 steps, with the motion fraction `fraction` (`None`: the default).
fn periodic_block(u: f64, fraction: Option<f64>) -> sph_sim::Simulation<S> {
    use sph_sim::core::Periodicity;
    let n = 8;
    let periodic = Periodicity::new(
        DVec2::ZERO,
        DVec2::new(n as f64 * crate::D, n as f64 * crate::D),
        [true, true, false],
    )
    .unwrap();
    let mut b = drifting_lattice([n, n], u, periodic)
        .density_mode(sph_sim::DensityMode::Continuity { reinit_every: 5 });
    if let Some(f) = fraction {
        b = b.reinit_after_motion(f);
    }
    b.build().unwrap()
}

/// The steps (of the first `steps`) that re-initialised the densities.
fn reinit_steps(sim: &mut sph_sim::Simulation<S>, steps: u64) -> Vec<u64> {
    (0..steps).filter_map(|_| sim.step().ok()).filter(|r| r.density_reinitialised).map(|r| r.step).collect()
}

#[test]
fn a_resting_liquid_skips_the_re_initialisation_until_it_moves() {
    let on = Some(0.02);
    // At rest nothing moves 0.02 h: only the first re-initialisation (no reference positions
    // yet) runs.
    assert_eq!(reinit_steps(&mut periodic_block(0.0, on), 20), vec![5]);
    // The default is that test (0.02 h).
    assert_eq!(sph_sim::DEFAULT_REINIT_MOTION, 0.02);
    assert_eq!(reinit_steps(&mut periodic_block(0.0, None), 20), vec![5]);
    // With the test off every fifth step re-initialises.
    assert_eq!(reinit_steps(&mut periodic_block(0.0, Some(0.0)), 20), vec![5, 10, 15, 20]);
    // A uniform drift at 1 m/s moves every particle far more than 0.02 h = 2.3e-4 m in five
    // steps (dt ~ 1e-4 s at c0 = 10 m/s): every fifth step re-initialises.
    assert_eq!(reinit_steps(&mut periodic_block(1.0, on), 20), vec![5, 10, 15, 20]);
    // Editing the particles counts as moving them.
    let mut sim = periodic_block(0.0, on);
    assert_eq!(reinit_steps(&mut sim, 12), vec![5]);
    assert!(sim.resting(), "the check at step 10 found no motion");
    let _ = sim.fluid_columns_mut();
    assert!(!sim.resting(), "an edit ends the rest");
    assert_eq!(reinit_steps(&mut sim, 8), vec![15]);
    // The moving block and the test off never rest.
    for (u, fraction) in [(1.0, on), (0.0, Some(0.0))] {
        let mut sim = periodic_block(u, fraction);
        let _ = reinit_steps(&mut sim, 20);
        assert!(!sim.resting(), "u = {u}, fraction {fraction:?}");
    }
}

/// Sets the compressional velocity field `u = amplitude sin(2 pi x / L)` m/s on `sim`, with
/// the densities back at 1000 kg/m^3 (an edit: the next check re-initialises).
fn breathe(sim: &mut sph_sim::Simulation<S>, amplitude: f64) {
    let length = 8.0 * crate::D;
    let cols = sim.fluid_columns_mut();
    for ((v, x), rho) in cols.vel.iter_mut().zip(cols.pos.iter()).zip(cols.density.iter_mut()) {
        *v = DVec2::new(amplitude * (2.0 * std::f64::consts::PI * x.x / length).sin(), 0.0);
        *rho = 1000.0;
    }
}

/// The resting block of [`periodic_block`] breathing: 5 steps with the compressional field at
/// 0.1 m/s (the check at step 5 keeps its kinetic energy as the largest), then the field at
/// 1e-4 m/s, whose particles move about 1e-8 m in 20 steps, far below 0.02 h, but whose
/// densities change. The check at step 10 re-initialises (the edit); the one at step 15
/// finds the block at rest (its kinetic energy far under half the largest). Returned after 17
/// steps.
fn breathing_block() -> sph_sim::Simulation<S> {
    let mut sim = periodic_block(0.0, Some(0.02));
    breathe(&mut sim, 0.1);
    assert_eq!(reinit_steps(&mut sim, 5), vec![5]);
    breathe(&mut sim, 1e-4);
    assert_eq!(reinit_steps(&mut sim, 12), vec![10]);
    sim
}

#[test]
fn a_slow_start_from_rest_is_not_rest() {
    // The resting block pushed along x by a body force of 1e-3 m/s^2: in 20 steps (dt about
    // 1e-4 s) its particles move about 2e-9 m, far below 0.02 h, but it speeds up, so its
    // kinetic energy is always the largest found: every check re-initialises and the block
    // never rests. Without the push it rests after its first check.
    for (push, expected, rests) in [(1e-3, vec![5, 10, 15, 20], false), (0.0, vec![5], true)] {
        let mut sim = periodic_block(0.0, Some(0.02));
        let forces: Vec<DVec2> = sim.fluid().mass().iter().map(|m| DVec2::new(push * m, 0.0)).collect();
        sim.set_external_forces(&forces).unwrap();
        assert_eq!(reinit_steps(&mut sim, 20), expected, "push {push}");
        assert_eq!(sim.resting(), rests, "push {push}");
        let moved = sim.fluid().vel().iter().map(|v| v.x).fold(0.0f64, f64::max) * sim.time();
        assert!(moved < 0.02 * 1.15 * crate::D, "moved {moved:e} m");
    }
}

#[test]
fn a_restart_keeps_the_at_rest_flag_and_resting_liquid_takes_the_plain_divergence() {
    // Split at step 17, after the check at step 15 found the block at rest.
    let mut first = breathing_block();
    assert!(first.resting());
    let bytes = first.checkpoint_bytes();
    let mut second = periodic_block(0.0, Some(0.02));
    second.restore_checkpoint_bytes(&bytes).unwrap();
    assert!(second.resting(), "the flag is restored");
    // The check at step 20 finds the block still at rest in both (the largest kinetic energy
    // is restored too: without it the restored run would count its own as the largest).
    assert_eq!(reinit_steps(&mut first, 8), Vec::<u64>::new());
    assert_eq!(reinit_steps(&mut second, 8), Vec::<u64>::new());
    assert_eq!(first.state_hash(), second.state_hash(), "split and unsplit runs agree");
    // The same bytes as a version 3 file (no flag, no largest kinetic energy: not at rest
    // until a check finds it so): step 18 then takes the gradient-corrected divergence, so
    // the densities differ. On the lattice the corrected divergence is the plain one over the
    // lattice's gradient consistency (0.968), so the density changes differ by about 3 %.
    // After the rate count (empty column), the positions' count and the 64 positions come
    // the flag and the largest kinetic energy.
    let n = 64;
    let flag_at = crate::checkpoint::rate_count_at(n) + 16 + n * std::mem::size_of::<DVec2>();
    assert_eq!(&bytes[flag_at..flag_at + 8], &1u64.to_le_bytes(), "the flag sits after the positions");
    let peak = f64::from_le_bytes(bytes[flag_at + 8..flag_at + 16].try_into().unwrap());
    assert!(peak > 0.0 && peak.is_finite(), "the largest kinetic energy follows it: {peak}");
    let mut v3 = [&bytes[..flag_at], &bytes[flag_at + 16..bytes.len() - 8]].concat();
    v3[8..12].copy_from_slice(&3u32.to_le_bytes());
    let sum = sph_sim::core::Fnv1a::hash(&v3);
    v3.extend_from_slice(&sum.to_le_bytes());
    let mut third = periodic_block(0.0, Some(0.02));
    third.restore_checkpoint_bytes(&v3).unwrap();
    assert!(!third.resting(), "a version 3 file carries no flag");
    let rho_before: Vec<f64> = third.fluid().density().to_vec();
    let _ = reinit_steps(&mut third, 1);
    let mut fourth = periodic_block(0.0, Some(0.02));
    fourth.restore_checkpoint_bytes(&bytes).unwrap();
    let _ = reinit_steps(&mut fourth, 1);
    let (mut corrected, mut plain) = (0.0f64, 0.0f64);
    for ((a, b), r0) in third.fluid().density().iter().zip(fourth.fluid().density()).zip(&rho_before) {
        corrected += (a - r0).abs();
        plain += (b - r0).abs();
    }
    let ratio = corrected / plain;
    assert!(plain > 0.0, "the densities change");
    assert!(
        (1.02..1.05).contains(&ratio),
        "corrected over plain density change {ratio}, lattice 1/0.968 = 1.033"
    );
}

#[test]
fn the_motion_fraction_is_validated() {
    for bad in [-0.01, f64::NAN, f64::INFINITY] {
        let Err(err) = tank_builder().reinit_after_motion(bad).build() else { panic!("{bad} accepted") };
        assert!(
            matches!(err, sph_sim::BuildError::ReinitMotionInvalid { fraction } if fraction.to_bits() == bad.to_bits()),
            "{err}"
        );
    }
}

#[test]
fn a_restart_keeps_the_reference_positions_of_the_motion_test() {
    // Split at step 12 of the resting block: the restored run skips steps 15 and 20 as the
    // unsplit one does (without the saved positions, step 15 would re-initialise).
    let mut first = periodic_block(0.0, Some(0.02));
    assert_eq!(reinit_steps(&mut first, 12), vec![5]);
    let bytes = first.checkpoint_bytes();
    let mut second = periodic_block(0.0, Some(0.02));
    second.restore_checkpoint_bytes(&bytes).unwrap();
    assert_eq!(reinit_steps(&mut second, 8), Vec::<u64>::new());
    assert_eq!(reinit_steps(&mut first, 8), Vec::<u64>::new());
    assert_eq!(first.state_hash(), second.state_hash());
}
