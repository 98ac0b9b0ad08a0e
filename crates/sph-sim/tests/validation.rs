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
    for shifting in [
        sph_sim::Shifting::Fickian { coefficient: -2.0 },
        sph_sim::Shifting::FreeSurface { coefficient: -2.0 },
    ] {
        let e = tank_builder().shifting(shifting).build().unwrap_err();
        assert_eq!(e, BuildError::ShiftingCoefficientInvalid { coefficient: -2.0 });
    }
    let e = tank_builder()
        .shifting(sph_sim::Shifting::FreeSurface { coefficient: f64::NAN })
        .build()
        .unwrap_err();
    assert!(matches!(e, BuildError::ShiftingCoefficientInvalid { coefficient } if coefficient.is_nan()));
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

/// A value that is often bad: NaN, infinities, zero, negative, tiny, huge, or a plausible one.
fn wild(plausible: f64) -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    // Mostly plausible (half to twice the usual value), so that a good share of the
    // configurations build and step.
    prop_oneof![
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-plausible),
        1 => Just(1e-300),
        1 => Just(1e300),
        40 => (0.5f64..2.0).prop_map(move |k| k * plausible),
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(10_000))]
    /// Random builder settings (each often NaN, infinite, zero, negative or extreme) build a
    /// valid scene or give a typed error; never a panic. A scene that builds takes a step or
    /// reports a typed step error.
    #[test]
    fn random_builder_configurations_never_panic(
        spacing in wild(D),
        ratio in wild(1.15),
        rho0 in wild(1000.0),
        c0 in wild(15.0),
        eta in wild(1e-3),
        gy in wild(9.81),
        alpha in wild(0.02),
        band in wild(0.5),
        (delta, motion) in (wild(0.1), wild(0.02)),
        background in wild(10.0),
        dt in wild(1e-4),
        fixed in proptest::prelude::any::<bool>(),
    ) {
        let fluid: Vec<DVec2> = (0..9).map(|k| DVec2::new(0.01 + 0.01 * (k % 3) as f64, 0.01 + 0.01 * (k / 3) as f64)).collect();
        let mut b = SimulationBuilder::<S>::new(spacing)
            .smoothing_ratio(ratio)
            .reference_density(rho0)
            .sound_speed(c0)
            .viscosity(eta)
            .gravity(DVec2::new(0.0, -gy))
            .artificial_viscosity(alpha)
            .max_density_error(band)
            .density_diffusion(delta)
            .reinit_after_motion(motion)
            .background_pressure(background)
            .fluid_positions(&fluid);
        if fixed {
            b = b.time_step(TimeStep::Fixed(dt));
        }
        if let Ok(mut sim) = b.build() {
            if sim.step().is_ok() {
                proptest::prop_assert!(sim.fluid().pos().iter().all(|x| x.is_finite()));
            }
        }
    }
}

#[test]
fn random_builder_configurations_reach_the_solver() {
    // The strategy of the proptest above lets a good share of configurations through to the
    // solver (checked on its first four settings).
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut built, total) = (0, 500);
    for _ in 0..total {
        let v: Vec<f64> = (wild(D), wild(1.15), wild(1000.0), wild(15.0))
            .new_tree(&mut runner)
            .map(|t| {
                let (a, b, c, d) = t.current();
                vec![a, b, c, d]
            })
            .unwrap();
        let fluid = [DVec2::new(0.01, 0.01), DVec2::new(0.02, 0.01)];
        let ok = SimulationBuilder::<S>::new(v[0])
            .smoothing_ratio(v[1])
            .reference_density(v[2])
            .sound_speed(v[3])
            .fluid_positions(&fluid)
            .build()
            .is_ok();
        built += usize::from(ok);
    }
    assert!(built > total / 10, "{built} of {total} configurations built");
    assert!(built < total, "some configurations must be refused");
}
