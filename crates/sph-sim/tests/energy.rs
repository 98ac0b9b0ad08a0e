//! The energy audit (physics.md §B.10): energy components and the viscous dissipation.

use std::f64::consts::PI;

use sph_sim::core::{ParticleInit, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::surface_tension::Kondo;
use sph_sim::{BuildError, ContinuityForm, DensityMode, SimulationBuilder, TimeScheme};

use crate::S;

/// A periodic Taylor-Green vortex, `v = U (-cos kx sin ky, sin kx cos ky)`, `k = 2 pi / L`,
/// L = 1 m, n particles across, rho0 = 1, nu = 0.01 m^2/s, c = 10 m/s, at rest density.
fn taylor_green(n: usize, density: DensityMode) -> SimulationBuilder<S> {
    let d = 1.0 / n as f64;
    let k = 2.0 * PI;
    let fluid: Vec<ParticleInit<S>> = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [n, n, 1], d)
        .into_iter()
        .map(|x| ParticleInit {
            pos: x,
            vel: DVec2::new(-(k * x.x).cos() * (k * x.y).sin(), (k * x.x).sin() * (k * x.y).cos()),
            mass: d * d,
            density: 1.0,
        })
        .collect();
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::ONE, [true, true, false]).unwrap();
    SimulationBuilder::<S>::new(d)
        .reference_density(1.0)
        .sound_speed(10.0)
        .viscosity(0.01)
        .periodic(periodic)
        .density_mode(density)
        .background_pressure(1.0)
        .fluid_particles(&fluid)
}

/// On the lattice the Morris term's dissipation of the Taylor-Green field is the continuum
/// `Phi = eta int 2 D:D dA = eta U^2 k^2 L^2` within 1 % at 40 across (0.3948 W/m here;
/// measured 1.49 % off at 20 across, 0.38 % at 40: second order); the artificial viscosity's share is zero when it is off, and
/// positive, vanishing as alpha does, when on.
#[test]
fn taylor_green_dissipation_is_eta_u2_k2_area() {
    let exact = 0.01 * (2.0 * PI).powi(2);
    let mut errors = Vec::new();
    for n in [20, 40] {
        let sim = taylor_green(n, DensityMode::CONTINUITY_ALONE).build().unwrap();
        let phi = sim.dissipation();
        assert_eq!(phi.artificial, 0.0);
        errors.push((phi.viscous - exact).abs() / exact);
    }
    assert!(errors[1] < 0.01, "40 across: Phi {} % off", 100.0 * errors[1]);
    assert!(errors[1] < errors[0], "no convergence: {errors:?}");
    let sim = taylor_green(40, DensityMode::CONTINUITY_ALONE).artificial_viscosity(0.1).build().unwrap();
    let phi = sim.dissipation();
    assert!(phi.artificial > 0.0 && phi.artificial.is_finite(), "{phi:?}");
    let half = taylor_green(40, DensityMode::CONTINUITY_ALONE)
        .artificial_viscosity(0.05)
        .build()
        .unwrap()
        .dissipation();
    assert!((half.artificial / phi.artificial - 0.5).abs() < 1e-12, "{half:?} vs {phi:?}");
    assert_eq!(half.total(), half.viscous + half.artificial);
}

/// The audit closes where the scheme's pressure pair is energy-conserving: with the summation
/// density (whose time derivative `sum_j m_j v_ij . grad W_ij` is the adjoint of the
/// Hu-Adams pressure force for equal masses) and without the lattice factor `kappa_p`, a
/// periodic vortex at 30 across, started at uniform density, passes most of its kinetic energy
/// into acoustic (internal) energy and back while viscosity dissipates it; over 400 steps
/// `|E(t) - E(0) + int Phi dt|` stays within 0.5 % of the initial kinetic energy (measured
/// 0.10 %, the time integration's error) while 85 % of it is lost, with or without a
/// background pressure. (The default scheme's `kappa_p = 1.034` and gradient-corrected
/// divergence break this adjointness; docs/verification.md, `energy`, has their residuals.)
#[test]
fn taylor_green_energy_audit_closes_for_the_adjoint_pressure_pair() {
    for background in [0.0, 1.0] {
        let mut sim = taylor_green(30, DensityMode::Summation)
            .lattice_correction(false)
            .background_pressure(background)
            .build()
            .unwrap();
        let e0 = sim.energy();
        assert!(e0.gravity == 0.0 && e0.surface == Some(0.0), "{e0:?}");
        // Kinetic energy rho U^2 L^2 / 4 (the lattice's midpoint rule is exact here).
        assert!((e0.kinetic - 0.25).abs() < 1e-9, "{}", e0.kinetic);
        let (mut dissipated, mut phi) = (0.0, sim.dissipation().total());
        let (mut worst, mut most_internal) = (0.0f64, 0.0f64);
        for _ in 0..400 {
            let dt = sim.step().unwrap().dt;
            let next = sim.dissipation().total();
            dissipated += 0.5 * dt * (phi + next);
            phi = next;
            let e = sim.energy();
            worst = worst.max((e.total() - e0.total() + dissipated).abs());
            most_internal = most_internal.max(e.internal - e0.internal);
        }
        let lost = e0.kinetic - sim.energy().kinetic;
        assert!(lost > 0.8 * e0.kinetic, "lost {lost}");
        assert!(most_internal > 0.5 * e0.kinetic, "internal energy peaked at {most_internal}");
        assert!(
            worst < 5e-3 * e0.kinetic,
            "p_b {background}: residual {worst:e} against KE {:e}",
            e0.kinetic
        );
    }
}

/// Gravity's potential is `-sum m g . x`, the internal energy `sum m u(rho)`, and Kondo's pair
/// energy negative (bound) for a resting block.
#[test]
fn energy_components_of_a_block() {
    let d = 1e-3;
    let block = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], d);
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(20.0)
        .gravity(DVec2::new(0.0, -9.81))
        .surface_tension(Kondo::new(0.07).unwrap())
        .fluid_positions(&block)
        .build()
        .unwrap();
    let e = sim.energy();
    // M g y_c: 100 particles of 1000 d^2 kg/m at mean height 5 d.
    let want = 100.0 * 1000.0 * d * d * 9.81 * 5.0 * d;
    assert!((e.gravity - want).abs() < 1e-12 * want, "{} vs {want}", e.gravity);
    assert_eq!(e.kinetic, 0.0);
    let surface = e.surface.unwrap();
    assert!(surface < 0.0, "{surface}");
    assert!((e.total() - (e.internal + e.gravity + surface)).abs() <= 1e-15 * e.total().abs());
}

/// The residual `max |E(t) - E(0) + int Phi dt|` over `steps` steps, and the kinetic energy
/// lost, J/m.
fn audit(mut sim: sph_sim::Simulation<S>, steps: usize) -> (f64, f64) {
    let e0 = sim.energy();
    let (mut dissipated, mut phi, mut worst) = (0.0, sim.dissipation().total(), 0.0f64);
    for _ in 0..steps {
        let dt = sim.step().unwrap().dt;
        let next = sim.dissipation().total();
        dissipated += 0.5 * dt * (phi + next);
        phi = next;
        worst = worst.max((sim.energy().total() - e0.total() + dissipated).abs());
    }
    (worst, e0.kinetic - sim.energy().kinetic)
}

/// `ContinuityForm::Conservative` (the adjoint divergence `kappa_p m_i sum_j v_ij . grad W`,
/// trapezoidal over the drift) closes the audit with the continuity equation and the lattice
/// factor on: the periodic vortex of the test above within 0.5 % of its initial kinetic
/// energy over 400 steps (measured 0.14 %), where the default gradient-corrected form, the
/// same run otherwise, leaves more than 5 % (measured 55 %: it is not the adjoint of the
/// pressure force, docs/verification.md). Re-sorting the particles every 7 steps (which
/// permutes the drift-start rates) changes nothing beyond round-off (1e-17 J/m).
#[test]
fn conservative_continuity_closes_the_energy_audit() {
    let build = |form: ContinuityForm, sort: u32| {
        taylor_green(30, DensityMode::CONTINUITY_ALONE)
            .continuity_form(form)
            .sort_every(sort)
            .build()
            .unwrap()
    };
    let (conservative, lost) = audit(build(ContinuityForm::Conservative, 0), 400);
    assert!(lost > 0.8 * 0.25, "lost {lost}");
    assert!(conservative < 5e-3 * 0.25, "conservative: residual {conservative:e}");
    let (corrected, _) = audit(build(ContinuityForm::Corrected, 0), 400);
    assert!(corrected > 0.05 * 0.25, "corrected: residual {corrected:e}");
    let (sorted, _) = audit(build(ContinuityForm::Conservative, 7), 400);
    assert!((sorted - conservative).abs() < 1e-3 * 0.25, "sorted {sorted:e} vs {conservative:e}");
    assert!(matches!(
        taylor_green(10, DensityMode::CONTINUITY_ALONE)
            .continuity_form(ContinuityForm::Conservative)
            .time_scheme(TimeScheme::SecondOrder)
            .build(),
        Err(BuildError::ConservativeContinuityWithSecondOrder)
    ));
}
