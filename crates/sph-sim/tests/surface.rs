//! Surface tension inside the solver: calibration at build, time-step limits, mechanical
//! pressure, wetting; and the density diffusion option.

use sph_sim::boundary::{WallSet, Wetting};
use sph_sim::core::{Periodicity, lattice};
use sph_sim::eos::Tait;
use sph_sim::glam::DVec2;
use sph_sim::kernels::WendlandC4;
use sph_sim::post::{Crowding, nearest_distances};
use sph_sim::rheology::Newtonian;
use sph_sim::surface_tension::{Akinci, FreeSurfaceTest, Kondo, LineTension, kondo_lattice_sum};
use sph_sim::{BuildError, Limit, Simulation, SimulationBuilder, TimeStep};

use crate::S;

/// A 2D drop of radius 10 d (d = 0.5 mm) centred at the origin.
fn drop_positions(d: f64) -> Vec<DVec2> {
    let n = 11;
    lattice::cell_centred_lattice::<S>(DVec2::splat(-(n as f64) * d), [2 * n, 2 * n, 1], d)
        .into_iter()
        .filter(|x| x.length() < 10.0 * d)
        .collect()
}

#[test]
fn kondo_is_calibrated_for_the_lattice_in_use_and_adds_its_limits() {
    let d = 5e-4;
    let sigma = 0.07;
    let sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .fluid_positions(&drop_positions(d))
        .surface_tension(Kondo::new(sigma).unwrap())
        .build()
        .unwrap();
    // C = 2 sigma d / S_E (2D) with S_E for r_e = 2h = 2.3 d.
    let s_e = kondo_lattice_sum(2, d, 2.3 * d);
    let c = sim.surface_tension().coefficient().unwrap();
    assert!((c - 2.0 * sigma * d / s_e).abs() < 1e-12 * c);
    // Capillary 0.25 sqrt(rho h^3 / (2 pi sigma)); pair spring 0.1 * 2 pi / sqrt(2 C (2h - d) / m).
    let h = 1.15 * d;
    let capillary = 0.25 * (1000.0 * h * h * h / (2.0 * core::f64::consts::PI * sigma)).sqrt();
    let spring = 0.1 * 2.0 * core::f64::consts::PI / (2.0 * c * (2.0 * h - d) / (1000.0 * d * d)).sqrt();
    let l = sim.limits();
    assert!((l.capillary - capillary).abs() < 1e-12 * capillary, "{} vs {capillary}", l.capillary);
    assert!((l.pair_spring - spring).abs() < 1e-12 * spring, "{} vs {spring}", l.pair_spring);
    // Without surface tension both are infinite.
    let plain =
        SimulationBuilder::<S>::new(d).sound_speed(20.0).fluid_positions(&drop_positions(d)).build().unwrap();
    assert_eq!((plain.limits().capillary, plain.limits().pair_spring), (f64::INFINITY, f64::INFINITY));
}

#[test]
fn a_fixed_step_above_the_capillary_limit_is_refused() {
    // A very fine, strongly cohesive drop with a fast sound speed would allow a larger
    // acoustic step than the capillary one only if the capillary limit were ignored.
    let d = 5e-4;
    let b = || {
        SimulationBuilder::<S>::new(d)
            .sound_speed(1.0)
            .fluid_positions(&drop_positions(d))
            .surface_tension(Kondo::new(50.0).unwrap())
    };
    let sim = b().build().unwrap();
    let (dt, which) = sim.limits().min();
    assert!(matches!(which, Limit::Capillary | Limit::PairSpring), "{which:?} sets dt");
    let e = b().time_step(TimeStep::Fixed(2.0 * dt)).build().unwrap_err();
    assert!(matches!(e, BuildError::TimeStepAboveLimit { .. }), "{e:?}");
}

#[test]
fn mechanical_pressure_removes_the_cohesive_compression() {
    // A relaxed drop: the equation-of-state pressure inside carries the cohesive pressure,
    // which the virial cancels; the mechanical pressure is close to sigma/R.
    let d = 5e-4;
    let sigma = 1.0;
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .viscosity(0.1)
        .fluid_positions(&drop_positions(d))
        .surface_tension(Kondo::new(sigma).unwrap())
        .build()
        .unwrap();
    sim.run_until(0.02, |_, _| core::ops::ControlFlow::Continue(())).unwrap();
    let mech = sim.mechanical_pressure().unwrap();
    let inner: Vec<usize> =
        (0..sim.fluid().len()).filter(|&i| sim.fluid().pos()[i].length() < 10.0 * d - 2.3 * d).collect();
    let mean = |v: &[f64]| inner.iter().map(|&i| v[i]).sum::<f64>() / inner.len() as f64;
    let p_eos = mean(sim.fluid().pressure());
    let p_mech = mean(&mech);
    let laplace = sigma / (10.0 * d);
    // The cohesive pressure is an order of magnitude above sigma/R ...
    assert!(p_eos > 10.0 * laplace, "EOS pressure {p_eos} Pa vs sigma/R {laplace} Pa");
    // ... and the mechanical pressure is within a factor of 2 of sigma/R (a single snapshot).
    assert!(p_mech > 0.5 * laplace && p_mech < 2.0 * laplace, "mechanical {p_mech} Pa vs {laplace} Pa");
    // Without surface tension the mechanical pressure is the pressure.
    let mut plain =
        SimulationBuilder::<S>::new(d).sound_speed(20.0).fluid_positions(&drop_positions(d)).build().unwrap();
    assert_eq!(plain.mechanical_pressure().unwrap(), plain.fluid().pressure());
}

#[test]
fn the_virial_pressure_is_the_virial_of_the_forces() {
    // Virial theorem for central pair forces: sum_i x_i . F_i = sum_pairs x_ij . F_ij
    // = D sum_i V_i P_i, with F_i = m_i a_i the pressure and cohesion forces (no viscosity,
    // no gravity). A jittered drop, so that the identity is not the lattice's.
    let d = 5e-4;
    let fluid: Vec<DVec2> = drop_positions(d)
        .into_iter()
        .enumerate()
        .map(|(k, x)| {
            let t = k as f64;
            x + 0.1 * d * DVec2::new((1.7 * t).sin(), (2.3 * t).cos())
        })
        .collect();
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .fluid_positions(&fluid)
        .surface_tension(Kondo::new(1.0).unwrap())
        .build()
        .unwrap();
    sim.step().unwrap();
    let virial = sim.virial_pressure().unwrap();
    let f = sim.fluid();
    let lhs: f64 = f.pos().iter().zip(f.acc()).zip(f.mass()).map(|((x, a), m)| m * x.dot(*a)).sum();
    let rhs: f64 = virial.iter().zip(f.mass()).zip(f.density()).map(|((p, m), rho)| 2.0 * p * m / rho).sum();
    let scale: f64 = f.pos().iter().zip(f.acc()).zip(f.mass()).map(|((x, a), m)| (m * x.dot(*a)).abs()).sum();
    assert!((lhs - rhs).abs() < 1e-10 * scale, "sum x.F = {lhs}, D sum V P = {rhs} (scale {scale})");
    // The pressure forces' part alone: on the lattice without surface tension, at a uniform
    // pressure, the interior virial pressure is the pressure (the lattice normalisation).
    let rho = 1001.0;
    let particles: Vec<_> = drop_positions(d)
        .into_iter()
        .map(|pos| sph_sim::core::ParticleInit { pos, vel: DVec2::ZERO, mass: rho * d * d, density: rho })
        .collect();
    let mut plain =
        SimulationBuilder::<S>::new(d).sound_speed(20.0).fluid_particles(&particles).build().unwrap();
    let virial = plain.virial_pressure().unwrap();
    let f = plain.fluid();
    let mut inner = 0;
    for ((x, p), p_eos) in f.pos().iter().zip(&virial).zip(f.pressure()) {
        if x.length() < 10.0 * d - 2.3 * d {
            assert!((p - p_eos).abs() < 1e-10 * p_eos, "virial {p} Pa, equation of state {p_eos} Pa");
            inner += 1;
        }
    }
    assert!(inner > 100 && *f.pressure().first().unwrap() > 0.0);
}

#[test]
fn each_particle_of_a_pair_carries_half_the_pair_virial() {
    // Two particles at r = 1.5 d at rest density (zero equation-of-state pressure): the only
    // force is Kondo's, F_ij = C (r - d)(r - r_e) e_ij = -0.4 C d^2 e_ij (r_e = 2.3 d), so
    // x_ij . F_ij = -0.6 C d^3 and each particle's virial pressure is
    // x_ij . F_ij / (2 D V) = -0.15 C d (V = d^2), with C = 2 sigma d / S_E and
    // S_E = 1.0373 d^3 (2D, h/d = 1.15; physics.md §A.3, 4 digits). Pins the split of a pair's
    // virial between its particles, which the virial theorem (a sum) does not.
    let (d, sigma, rho0) = (5e-4, 1.0, 1000.0);
    let particles: Vec<_> = [DVec2::ZERO, DVec2::new(1.5 * d, 0.0)]
        .into_iter()
        .map(|pos| sph_sim::core::ParticleInit { pos, vel: DVec2::ZERO, mass: rho0 * d * d, density: rho0 })
        .collect();
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .fluid_particles(&particles)
        .surface_tension(Kondo::new(sigma).unwrap())
        .build()
        .unwrap();
    let virial = sim.virial_pressure().unwrap();
    let c = 2.0 * sigma * d / (1.0373 * d * d * d);
    let want = -0.15 * c * d;
    for p in &virial {
        assert!((p - want).abs() < 1e-4 * want.abs(), "virial {p} Pa, want {want} Pa");
    }
}

#[test]
fn wall_adhesion_holds_a_wetting_drop_and_lets_go_of_a_repelling_one() {
    // A drop resting on a floor, zero gravity, pushed away from the floor at 0.1 m/s: full
    // wetting (theta = 0) keeps it, a wall with no adhesion (factor 0) does not. Dynamic
    // boundary particles: with Adami walls a strongly adhesive floor (factor >= 0.75) draws
    // the liquid into itself (docs/verification.md).
    let d = 5e-4;
    let fluid: Vec<DVec2> =
        drop_positions(d).into_iter().map(|x| x + DVec2::new(0.0, 10.0 * d)).filter(|x| x.y > 0.0).collect();
    let floor = lattice::cell_centred_lattice::<S>(DVec2::new(-30.0 * d, -3.0 * d), [60, 3, 1], d);
    let gap = |wetting: Wetting| {
        let particles: Vec<_> = fluid
            .iter()
            .map(|&pos| sph_sim::core::ParticleInit {
                pos,
                vel: DVec2::new(0.0, 0.1),
                mass: 1000.0 * d * d,
                density: 1000.0,
            })
            .collect();
        let mut sim = SimulationBuilder::<S>::new(d)
            .sound_speed(20.0)
            .viscosity(0.01)
            .fluid_particles(&particles)
            .wall(
                WallSet::new(floor.clone())
                    .unwrap()
                    .with_wetting(wetting)
                    .unwrap()
                    .with_treatment(sph_sim::boundary::WallTreatment::Dynamic),
            )
            .surface_tension(Kondo::new(1.0).unwrap())
            .build()
            .unwrap();
        sim.run_until(0.03, |_, _| core::ops::ControlFlow::Continue(())).unwrap();
        sim.fluid().pos().iter().map(|x| x.y).fold(f64::MAX, f64::min)
    };
    let wet = gap(Wetting::ContactAngle(0.0));
    let dry = gap(Wetting::Factor(0.0));
    assert!(wet < d, "the wetting drop's lowest particle is at {wet} m");
    assert!(dry > 2.0 * d, "the non-wetting drop's lowest particle is at {dry} m");
}

#[test]
fn akinci_runs_in_the_solver_and_bad_values_are_refused() {
    let d = 5e-4;
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .viscosity(0.1)
        .fluid_positions(&drop_positions(d))
        .surface_tension(Akinci::new(0.07).unwrap())
        .build()
        .unwrap();
    sim.step().unwrap();
    assert!(sim.surface_tension().coefficients().is_some());
    assert!(Akinci::new(1.0).unwrap().with_curvature_weight(-1.0).is_err());
    let e = SimulationBuilder::<S>::new(d)
        .density_diffusion(-0.1)
        .fluid_positions(&drop_positions(d))
        .build()
        .unwrap_err();
    assert!(matches!(e, BuildError::DensityDiffusionInvalid { delta } if delta == -0.1), "{e:?}");
}

#[test]
fn density_diffusion_smooths_a_density_perturbation() {
    use sph_sim::DensityMode;
    // A periodic block at rest with every other particle 1 % denser: one step with diffusion
    // (delta = 0.1) shrinks the spread; without it the spread stays.
    let d = 0.01;
    let pos = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [16, 16, 1], d);
    let particles: Vec<_> = pos
        .iter()
        .enumerate()
        .map(|(k, &pos)| {
            let rho = if (k + k / 16) % 2 == 0 { 1010.0 } else { 1000.0 };
            sph_sim::core::ParticleInit { pos, vel: DVec2::ZERO, mass: rho * d * d, density: rho }
        })
        .collect();
    let spread = |delta: f64| {
        let periodic =
            sph_sim::core::Periodicity::<S>::new(DVec2::ZERO, DVec2::splat(0.16), [true, true, false])
                .unwrap();
        let mut sim = SimulationBuilder::<S>::new(d)
            .sound_speed(10.0)
            .periodic(periodic)
            .density_mode(DensityMode::Continuity { reinit_every: u32::MAX })
            .density_diffusion(delta)
            .fluid_particles(&particles)
            .build()
            .unwrap();
        sim.step().unwrap();
        let rho = sim.fluid().density();
        rho.iter().copied().fold(f64::MIN, f64::max) - rho.iter().copied().fold(f64::MAX, f64::min)
    };
    let (off, on) = (spread(0.0), spread(0.1));
    assert!(on < 0.999 * off, "diffusion did not smooth: {on} vs {off}");
    assert!(off > 9.0, "the perturbation vanished without diffusion: {off}");
}

#[test]
fn an_f32_resting_drop_comes_to_rest() {
    // A Kondo drop (R = 10 d = 5 mm, sigma = 1 N/m, eta = 0.1 Pa s, c0 = 20 m/s) in f32,
    // released from the lattice: its start-up transient re-initialises the densities, then
    // the rest test (its kinetic half relative to the largest energy found, not the
    // round-off floor) stops them. Measured: the last re-initialisation at step 10,500 of
    // 20,000 (f64: 10,300), and 1.2e-8 of the surface energy left.
    type S32 = sph_sim::core::D2<f32>;
    let d = 5e-4;
    let pos: Vec<_> = drop_positions(d).iter().map(|x| x.as_vec2()).collect();
    let mut sim = SimulationBuilder::<S32>::new(d)
        .smoothing_ratio(1.15)
        .reference_density(1000.0)
        .sound_speed(20.0)
        .viscosity(0.1)
        .fluid_positions(&pos)
        .surface_tension(Kondo::new(1.0).unwrap())
        .build()
        .unwrap();
    let steps = 16_000;
    let mut late = Vec::new();
    for _ in 0..steps {
        let report = sim.step().unwrap();
        if report.density_reinitialised && report.step > steps - 3_000 {
            late.push(report.step);
        }
    }
    assert!(sim.resting(), "the drop rests at the end");
    assert!(late.len() <= 1, "re-initialised in the last 3,000 steps at {late:?}");
    let f = sim.fluid();
    let ke: f64 =
        f.vel().iter().zip(f.mass()).map(|(v, m)| 0.5 * f64::from(*m) * f64::from(v.length_squared())).sum();
    let surface = 2.0 * std::f64::consts::PI * 10.0 * d;
    assert!(ke / surface < 1e-4, "kinetic energy {:e} of the surface energy", ke / surface);
}

/// A model that applies no force and records the velocities the solver hands it.
#[derive(Debug, Default)]
struct VelocityProbe {
    seen: Option<Vec<DVec2>>,
}

impl sph_sim::surface_tension::SurfaceTension<S> for VelocityProbe {
    fn name(&self) -> &'static str {
        "velocity-probe"
    }
    fn sigma(&self) -> f64 {
        0.0
    }
    fn calibrate(
        &mut self,
        _lattice: &sph_sim::surface_tension::Calibration,
    ) -> Result<(), sph_sim::surface_tension::SurfaceTensionError> {
        Ok(())
    }
    fn accelerate<K: sph_sim::kernels::Kernel<S>>(
        &mut self,
        _kernel: &K,
        ctx: &sph_sim::surface_tension::SurfaceContext<'_, S>,
        _acc: &mut [DVec2],
    ) {
        self.seen = ctx.vel.map(<[DVec2]>::to_vec);
    }
    fn limits(&self) -> sph_sim::surface_tension::SurfaceLimits {
        sph_sim::surface_tension::SurfaceLimits::NONE
    }
}

#[test]
fn a_surface_model_sees_the_fluid_velocities() {
    // A drop translating uniformly in zero gravity feels no force: at every evaluation the
    // model must be handed each particle's velocity, (0.3, -0.1) m/s, exactly.
    let d = 5e-4;
    let mut sim = SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .fluid_positions(&drop_positions(d))
        .surface_tension(VelocityProbe::default())
        .build()
        .unwrap();
    let u = DVec2::new(0.3, -0.1);
    sim.fluid_columns_mut().vel.fill(u);
    for _ in 0..3 {
        sim.step().unwrap();
        let seen = sim.surface_tension().seen.as_ref().expect("the solver passes velocities");
        assert_eq!(seen.len(), sim.fluid().len());
        assert!(seen.iter().all(|v| *v == u), "a velocity other than {u}");
    }
}

#[test]
fn free_surface_is_the_outer_layer_of_a_block_without_surface_tension() {
    // A 12 x 6 lattice block (no surface model, Rayon and sequential sweeps): the surface is
    // its outer layer, 2 (12 + 6) - 4 = 32 particles, each normal pointing out; none inside.
    let d = 5e-4;
    let block = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [12, 6, 1], d);
    for par in [sph_sim::core::Par::Seq, sph_sim::core::Par::Rayon] {
        let sim = SimulationBuilder::<S>::new(d)
            .sound_speed(20.0)
            .par(par)
            .fluid_positions(&block)
            .build()
            .unwrap();
        let normals = sim.free_surface(&FreeSurfaceTest::default());
        assert_eq!(normals.iter().flatten().count(), 32);
        let centre = DVec2::new(6.0 * d, 3.0 * d);
        for (x, n) in sim.fluid().pos().iter().zip(&normals) {
            let outer = x.x < d || x.x > 11.0 * d || x.y < d || x.y > 5.0 * d;
            assert_eq!(n.is_some(), outer, "at {x:?}");
            if let Some(n) = n {
                assert!((n.length() - 1.0).abs() < 1e-12 && n.dot(*x - centre) > 0.0, "{n:?} at {x:?}");
            }
        }
    }
}

/// A square lattice drop (side 12 d, d = 0.5 mm, sigma = 1 N/m) with the line tension.
fn line_drop() -> Simulation<S, WendlandC4<S>, Tait<f64>, (), Newtonian<f64>, LineTension> {
    let d = 5e-4;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::splat(-6.0 * d), [12, 12, 1], d);
    SimulationBuilder::<S>::new(d)
        .sound_speed(20.0)
        .viscosity(0.1)
        .fluid_positions(&fluid)
        .surface_tension(LineTension::new(1.0).unwrap())
        .build()
        .unwrap()
}

/// The line drop's positions after `steps` steps, sorting the fluid by cell every `sort`
/// steps (0: never), in the original particle order.
fn line_drop_positions(steps: u64, sort: u64) -> Vec<DVec2> {
    let mut sim = line_drop();
    // ids[k]: the original index of the particle now at k.
    let mut ids: Vec<usize> = (0..sim.fluid().len()).collect();
    for k in 1..=steps {
        sim.step().unwrap();
        if sort > 0 && k % sort == 0 {
            let perm = sim.sort_fluid_by_cell().unwrap().to_vec();
            ids = perm.iter().map(|&p| ids[p as usize]).collect();
        }
    }
    let mut out = vec![DVec2::ZERO; ids.len()];
    for (k, &i) in ids.iter().enumerate() {
        out[i] = sim.fluid().pos()[k];
    }
    out
}

#[test]
fn the_line_tension_follows_cell_sorts_and_removals() {
    // The model keeps its chain by particle index (the hysteresis of its surface test and
    // the kept edges read it): sorting the fluid every 7 steps must give the unsorted run's
    // trajectory, to round-off (the sums run in another order), over 200 steps in which the
    // square's chain rebuilds itself as the corners round off.
    let d = 5e-4;
    let (plain, sorted) = (line_drop_positions(200, 0), line_drop_positions(200, 7));
    let worst = plain.iter().zip(&sorted).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(worst < 1e-9 * d, "sorted run off the plain one by {:e} d", worst / d);
    // A removal: the chain's edges still join the same particles (by position), less the
    // two edges of the removed chain particle.
    let mut sim = line_drop();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let ends = |sim: &Simulation<_, _, _, _, _, LineTension>| -> Vec<(DVec2, DVec2)> {
        let x = sim.fluid().pos();
        sim.surface_tension().edges().iter().map(|&(i, j)| (x[i], x[j])).collect()
    };
    let before = ends(&sim);
    let gone = sim.surface_tension().edges()[3].0;
    let at = sim.fluid().pos()[gone];
    assert_eq!(sim.remove_fluid(|i, _| i == gone), 1);
    let want: Vec<(DVec2, DVec2)> = before.into_iter().filter(|&(a, b)| a != at && b != at).collect();
    assert_eq!(ends(&sim), want);
    assert_eq!(want.len(), sim.surface_tension().edges().len());
    // and the drop runs on, its chain closed again.
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let mut degree = vec![0; sim.fluid().len()];
    for &(i, j) in sim.surface_tension().edges() {
        degree[i] += 1;
        degree[j] += 1;
    }
    assert!(degree.iter().all(|&k| k == 0 || k == 2), "an open chain after the removal");
}

#[test]
fn a_restored_checkpoint_starts_the_line_tension_chain_afresh() {
    // The chain is not in a checkpoint: restoring one (here into the run that wrote it, 30
    // steps on, whose chain would be stale) must leave the model nothing to bridge with, and
    // the next step finds a closed chain again.
    let mut sim = line_drop();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let bytes = sim.checkpoint_bytes();
    for _ in 0..30 {
        sim.step().unwrap();
    }
    assert!(!sim.surface_tension().edges().is_empty());
    sim.restore_checkpoint_bytes(&bytes).unwrap();
    assert!(sim.surface_tension().edges().is_empty());
    sim.step().unwrap();
    let mut degree = vec![0; sim.fluid().len()];
    for &(i, j) in sim.surface_tension().edges() {
        degree[i] += 1;
        degree[j] += 1;
    }
    assert!(degree.iter().filter(|&&k| k > 0).count() >= 40, "a chain of {degree:?}");
    assert!(degree.iter().all(|&k| k == 0 || k == 2), "an open chain after the restore");
}

/// The nearest-neighbour spacing of `pos` (m), searched within 2 `d`.
fn crowding(pos: &[DVec2], d: f64) -> Crowding {
    let nearest = nearest_distances::<S>(pos, 2.0 * d, &Periodicity::none()).unwrap();
    Crowding::new(&nearest, 0.8 * d)
}

/// The `cohesion-stability` drop at R/d = 8 (R = 10 mm, sigma = 10 N/m, c = 60 m/s) over
/// 0.05 s with `shifting`: the smallest pair distance at the ten samples (every 5 ms), in
/// d, and the fraction of particles with a neighbour closer than 0.8 d at the end.
fn strong_line_drop(shifting: sph_sim::Shifting) -> (f64, f64) {
    let (r, n) = (0.01, 8);
    let d = r / n as f64;
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-(m as f64) * d), [2 * m, 2 * m, 1], d);
    let fluid: Vec<DVec2> = block.into_iter().filter(|x| x.length() < r).collect();
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(60.0)
        .viscosity(0.1)
        .fluid_positions(&fluid)
        .shifting(shifting)
        .surface_tension(LineTension::new(10.0).unwrap())
        .build()
        .unwrap();
    let mut smallest = f64::MAX;
    for k in 1..=10 {
        sim.run_until(0.005 * f64::from(k), |_, _| core::ops::ControlFlow::Continue(())).unwrap();
        smallest = smallest.min(crowding(sim.fluid().pos(), d).smallest);
    }
    (smallest / d, crowding(sim.fluid().pos(), d).fraction_closer)
}

#[test]
fn shifting_keeps_the_line_tension_drop_free_of_close_pairs() {
    // The line tension has no bulk pairs, so only the pressure spaces the particles; without
    // shifting 15.4 % of them end within 0.8 d of another (the smallest distance 0.57 d,
    // docs/verification.md). The Fickian shift (A = 2) and the cases' shift, with its
    // free-surface band, must keep every pair above 0.85 d throughout (measured 0.897 d and
    // 0.891 d) and leave no particle within 0.8 d of another at the end.
    use sph_sim::Shifting;
    for shifting in [Shifting::Fickian { coefficient: 2.0 }, Shifting::FreeSurface { coefficient: 2.0 }] {
        let (smallest, crowded) = strong_line_drop(shifting);
        assert!(smallest > 0.85, "{shifting:?}: smallest pair distance {smallest} d");
        assert_eq!(crowded, 0.0, "{shifting:?}: {:.1} % of the particles within 0.8 d", 100.0 * crowded);
    }
}
