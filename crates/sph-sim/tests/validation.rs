//! Every kind of bad input gets its own error variant naming the value.

use sph_sim::boundary::WallSet;
use sph_sim::core::{ParticleInit, Periodicity};
use sph_sim::glam::DVec2;
use sph_sim::{BuildError, Limit, SimulationBuilder, TimeStep};

use crate::{D, S, tank_builder};

fn one(pos: DVec2, mass: f64, density: f64) -> [ParticleInit<S>; 1] {
    [ParticleInit { pos, vel: DVec2::ZERO, mass, density }]
}

#[test]
fn non_positive_smoothing_length_and_spacing() {
    let e = SimulationBuilder::<S>::new(-0.01).fluid_positions(&[DVec2::ZERO]).build().unwrap_err();
    assert_eq!(e, BuildError::SpacingNotPositive { spacing: -0.01 });
    let e = SimulationBuilder::<S>::new(f64::NAN).build().unwrap_err();
    assert!(matches!(e, BuildError::SpacingNotPositive { spacing } if spacing.is_nan()));
    let e = SimulationBuilder::<S>::new(D).smoothing_ratio(0.5).build().unwrap_err();
    assert_eq!(e, BuildError::SmoothingRatioOutOfRange { ratio: 0.5 });
}

#[test]
fn bad_density_viscosity_sound_speed() {
    let e = tank_builder().reference_density(0.0).build().unwrap_err();
    assert_eq!(e, BuildError::ReferenceDensityNotPositive { rho0: 0.0 });
    let e = tank_builder().sound_speed(-3.0).build().unwrap_err();
    assert_eq!(e, BuildError::SoundSpeedNotPositive { c0: -3.0 });
    let e = tank_builder().viscosity(-1e-3).build().unwrap_err();
    assert_eq!(e, BuildError::ViscosityNegative { viscosity: -1e-3 });
    let e = tank_builder().viscosity(f64::INFINITY).build().unwrap_err();
    assert_eq!(e, BuildError::ViscosityNegative { viscosity: f64::INFINITY });
    let e = tank_builder().fluid_particles(&one(DVec2::new(0.05, 0.15), 0.1, -5.0)).build().unwrap_err();
    assert_eq!(e, BuildError::FluidDensityNotPositive { index: 100, density: -5.0 });
    let e = tank_builder().fluid_particles(&one(DVec2::new(0.05, 0.15), 0.0, 1000.0)).build().unwrap_err();
    assert_eq!(e, BuildError::FluidMassNotPositive { index: 100, mass: 0.0 });
    let e = tank_builder().fluid_particles(&one(DVec2::new(0.05, 0.15), 0.1, f64::NAN)).build().unwrap_err();
    assert!(matches!(e, BuildError::FluidDensityNotPositive { index: 100, .. }));
    let e = tank_builder().gravity(DVec2::new(0.0, f64::NAN)).build().unwrap_err();
    assert_eq!(e, BuildError::GravityNotFinite);
    let e = tank_builder().background_pressure(-1.0).build().unwrap_err();
    assert_eq!(e, BuildError::BackgroundPressureNegative { pressure: -1.0 });
    let e = tank_builder().artificial_viscosity(-0.1).build().unwrap_err();
    assert_eq!(e, BuildError::ArtificialViscosityInvalid { alpha: -0.1 });
}

#[test]
fn fixed_time_step_above_the_limits_is_refused() {
    // h = 0.0115 m, c = 15 m/s: acoustic limit 0.25 h / c = 1.9e-4 s.
    let e = tank_builder().time_step(TimeStep::Fixed(1e-3)).build().unwrap_err();
    match e {
        BuildError::TimeStepAboveLimit { dt, limit, which } => {
            assert_eq!(dt, 1e-3);
            assert_eq!(which, Limit::Acoustic);
            assert!((limit - 0.25 * 0.0115 / 15.0).abs() / limit < 0.01, "limit {limit}");
        }
        other => panic!("unexpected {other:?}"),
    }
    // eta = 1000 Pa s, nu = 1 m^2/s: viscous limit 0.157 h^2 / nu = 2.1e-5 s.
    let e = tank_builder().viscosity(1000.0).time_step(TimeStep::Fixed(1e-4)).build().unwrap_err();
    assert!(matches!(e, BuildError::TimeStepAboveLimit { which: Limit::Viscous, .. }), "{e:?}");
    let e = tank_builder().time_step(TimeStep::Fixed(0.0)).build().unwrap_err();
    assert_eq!(e, BuildError::TimeStepNotPositive { dt: 0.0 });
    // Below the limits it builds and steps at exactly that dt.
    let mut sim = tank_builder().time_step(TimeStep::Fixed(1e-4)).build().unwrap();
    let r = sim.step().unwrap();
    assert_eq!((r.dt, r.limit), (1e-4, Limit::Fixed));
}

#[test]
fn particles_outside_the_domain_or_inside_walls() {
    let e = tank_builder()
        .domain(DVec2::new(-0.05, -0.05), DVec2::new(0.15, 0.25))
        .fluid_particles(&one(DVec2::new(0.05, 0.3), 0.1, 1000.0))
        .build()
        .unwrap_err();
    assert_eq!(e, BuildError::ParticleOutsideDomain { index: 100, position: [0.05, 0.3, 0.0] });
    let e = tank_builder().domain(DVec2::new(0.0, 0.0), DVec2::new(0.0, 1.0)).build().unwrap_err();
    assert_eq!(e, BuildError::DomainInvalid { axis: 0, lo: 0.0, hi: 0.0 });
    // Wall particles sit at y = -0.005, -0.015, ...: a fluid particle at y = -0.012 is inside.
    let e = tank_builder().fluid_particles(&one(DVec2::new(0.055, -0.012), 0.1, 1000.0)).build().unwrap_err();
    match e {
        BuildError::FluidInsideWall { index, wall, distance } => {
            assert_eq!((index, wall), (100, 0));
            assert!((distance - 0.003).abs() < 1e-12, "distance {distance}");
        }
        other => panic!("unexpected {other:?}"),
    }
    // Outside a periodic box.
    let per = Periodicity::new(DVec2::ZERO, DVec2::new(0.1, 1.0), [true, false, false]).unwrap();
    let e = tank_builder()
        .periodic(per)
        .fluid_particles(&one(DVec2::new(0.12, 0.15), 0.1, 1000.0))
        .build()
        .unwrap_err();
    assert!(matches!(e, BuildError::ParticleOutsideDomain { index: 100, .. }));
}

#[test]
fn empty_fluid_and_empty_wall() {
    let e = SimulationBuilder::<S>::new(D).build().unwrap_err();
    assert_eq!(e, BuildError::EmptyFluid);
    assert!(WallSet::<S>::new(Vec::new()).is_err());
    let e = WallSet::<S>::new(vec![DVec2::new(f64::NAN, 0.0)]).unwrap_err();
    assert_eq!(e, sph_sim::boundary::GeometryError::NonFinitePosition { index: 0 });
}

#[test]
fn non_finite_fluid_input() {
    let bad = [ParticleInit {
        pos: DVec2::new(0.05, 0.15),
        vel: DVec2::new(f64::INFINITY, 0.0),
        mass: 0.1,
        density: 1e3,
    }];
    let e = tank_builder().fluid_particles(&bad).build().unwrap_err();
    assert_eq!(e, BuildError::FluidNotFinite { index: 100, quantity: "velocity" });
}

#[test]
fn errors_have_messages_naming_the_value() {
    let e = BuildError::ViscosityNegative { viscosity: -2.5 };
    assert!(e.to_string().contains("-2.5"), "{e}");
    let e = BuildError::TimeStepAboveLimit { dt: 1e-3, limit: 2e-4, which: Limit::Acoustic };
    assert!(e.to_string().contains("acoustic"), "{e}");
}
