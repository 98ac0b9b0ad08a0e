//! The embedding API: columns, external forces, added particles and walls, passes, observers.

use core::ops::ControlFlow;

use sph_sim::boundary::WallSet;
use sph_sim::core::{Needs, ParticleInit, Pass, PassContext, PassError};
use sph_sim::glam::DVec2;
use sph_sim::{BuildError, SimulationBuilder};

use crate::{D, S, tank, tank_builder};

#[test]
fn external_forces_act_as_f_over_m() {
    // No gravity, no walls: a uniform external force accelerates a block at F/m exactly.
    let pos = sph_sim::core::lattice::cell_centred_lattice::<S>(DVec2::ZERO, [6, 6, 1], D);
    let mut sim = SimulationBuilder::<S>::new(D).sound_speed(10.0).fluid_positions(&pos).build().unwrap();
    let m = sim.fluid().mass()[0];
    let f = vec![DVec2::new(0.2 * m, 0.0); pos.len()];
    sim.set_external_forces(&f).unwrap();
    let mut t = 0.0;
    for _ in 0..10 {
        t += sim.step().unwrap().dt;
    }
    for v in sim.fluid().vel() {
        assert!((v.x - 0.2 * t).abs() < 1e-9 * 0.2 * t.max(1.0), "v {v} at t {t}");
    }
    assert!(sim.set_external_forces(&f[..3]).is_err());
    let mut bad = f.clone();
    bad[7].y = f64::NAN;
    assert!(matches!(sim.set_external_forces(&bad), Err(BuildError::ExternalForce { .. })));
    sim.clear_external_forces();
    assert!(sim.external_forces().is_empty());
}

#[test]
fn columns_can_be_written_between_steps() {
    let mut sim = tank();
    sim.step().unwrap();
    for v in sim.fluid_columns_mut().vel.iter_mut() {
        *v = DVec2::new(0.0, 0.5);
    }
    let r = sim.step().unwrap();
    assert!(r.max_speed > 0.4, "the written velocities were used: {}", r.max_speed);
}

#[test]
fn particles_and_walls_can_be_added() {
    let mut sim = tank();
    let n = sim.fluid().len();
    let drop = [ParticleInit { pos: DVec2::new(0.05, 0.15), vel: DVec2::ZERO, mass: 0.1, density: 1000.0 }];
    sim.add_fluid(&drop).unwrap();
    assert_eq!(sim.fluid().len(), n + 1);
    sim.step().unwrap();
    // A lid at y = 0.18 (above the fluid) is accepted; one through the fluid is refused.
    let lid: Vec<DVec2> = (0..10).map(|i| DVec2::new(0.005 + 0.01 * f64::from(i), 0.185)).collect();
    assert_eq!(sim.add_wall(WallSet::new(lid).unwrap()).unwrap(), 1);
    let through: Vec<DVec2> = (0..10).map(|i| DVec2::new(0.005 + 0.01 * f64::from(i), 0.055)).collect();
    assert!(matches!(
        sim.add_wall(WallSet::new(through).unwrap()),
        Err(BuildError::FluidInsideWall { wall: 2, .. })
    ));
    assert_eq!(sim.num_walls(), 2);
    sim.step().unwrap();
}

#[test]
fn fluid_can_be_removed_and_the_rest_keeps_its_state() {
    use sph_sim::rheology::Cross;
    let mut sim = crate::tank_builder().rheology(Cross::bingham(0.1, 20.0).unwrap()).build().unwrap();
    sim.step().unwrap();
    let n = sim.fluid().len();
    let before: Vec<(DVec2, f64)> = sim
        .fluid()
        .pos()
        .iter()
        .zip(sim.fluid().density())
        .filter(|(x, _)| x.y < 0.05)
        .map(|(x, r)| (*x, *r))
        .collect();
    // An outflow: everything above y = 0.05 m goes.
    let gone = sim.remove_fluid(|_, x| x.y >= 0.05);
    assert_eq!(gone, n - before.len());
    assert_eq!(sim.fluid().len(), before.len());
    let after: Vec<(DVec2, f64)> =
        sim.fluid().pos().iter().copied().zip(sim.fluid().density().iter().copied()).collect();
    assert_eq!(after, before, "the kept particles changed");
    sim.step().unwrap();
    assert_eq!(sim.shear_rates().len(), sim.fluid().len());
    assert_eq!(sim.remove_fluid(|_, _| false), 0);
}

/// A user force as a pass: a constant extra acceleration on every particle.
#[derive(Debug)]
struct Push(f64);

impl Pass<S> for Push {
    fn name(&self) -> &'static str {
        "push"
    }
    fn needs(&self) -> Needs {
        Needs::DENSITY
    }
    fn run(&mut self, ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        for a in ctx.particles.split_mut().acc.iter_mut() {
            a.x += self.0;
        }
        Ok(())
    }
}

/// A pass that needs a field the Newtonian scheme does not provide.
#[derive(Debug)]
struct NeedsShearRate;

impl Pass<S> for NeedsShearRate {
    fn name(&self) -> &'static str {
        "needs-shear-rate"
    }
    fn needs(&self) -> Needs {
        Needs::SHEAR_RATE
    }
    fn run(&mut self, _ctx: &mut PassContext<'_, S>) -> Result<(), PassError> {
        Ok(())
    }
}

#[test]
fn passes_add_forces_and_unmet_needs_are_refused() {
    let pos = sph_sim::core::lattice::cell_centred_lattice::<S>(DVec2::ZERO, [6, 6, 1], D);
    let mut sim = SimulationBuilder::<S>::new(D)
        .sound_speed(10.0)
        .fluid_positions(&pos)
        .pass(Push(3.0))
        .build()
        .unwrap();
    let r = sim.step().unwrap();
    for v in sim.fluid().vel() {
        assert!((v.x - 3.0 * r.dt).abs() < 1e-12, "{v}");
    }
    let e = tank_builder().pass(NeedsShearRate).build().unwrap_err();
    assert!(
        matches!(e, BuildError::UnmetNeed { pass: "needs-shear-rate", missing } if missing == Needs::SHEAR_RATE),
        "{e:?}"
    );
}

#[test]
fn an_observer_sees_every_step_and_can_stop_the_run() {
    let mut sim = tank();
    let mut seen = Vec::new();
    let last = sim
        .run_until(1.0, |s, r| {
            seen.push((r.step, s.time()));
            if r.step == 7 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
        })
        .unwrap()
        .unwrap();
    assert_eq!(last.step, 7);
    assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), (1..=7).collect::<Vec<_>>());
    assert!(seen.windows(2).all(|w| w[1].1 > w[0].1));
}
