//! The crate's 2D line tension ([`LineTension`](sph_sim::prelude::LineTension): a constant
//! tension `sigma` along the chain of free-surface particles, a surface viscosity along the
//! chain, and a Young force where the chain meets a wall) on the Laplace drop of physics.md
//! §B.8(a), with `--oscillate` on the mode-2 drop of the `oscillating-drop` case (§B.8(b)), and
//! with `--contact` on the `contact-angle` case's drop on a wetting floor (§B.8(c)), with the
//! model's ratios as options. The verification cases run it too (`sph-verify laplace`,
//! `oscillating-drop`, `contact-angle`; rows `..._line_...`).
//!
//! ```sh
//! cargo run --release --example line_tension                 # Laplace, R/d = 10, ~15 s
//! cargo run --release --example line_tension -- --resolution 20
//! cargo run --release --example line_tension -- --oscillate  # mode-2 period, ~5 s
//! cargo run --release --example line_tension -- --oscillate --resolution 20 --damping 0
//! cargo run --release --example line_tension -- --contact   # five angles, R/d = 10, ~15 s
//! cargo run --release --example line_tension -- --contact --angle 150 --resolution 20
//! cargo run --release --example line_tension -- --shifting 0  # without particle shifting
//! ```
//!
//! Like the cases it runs the default scheme with the line rows' particle shifting,
//! `sph_verify::cases::LINE_SHIFTING` (`sph_sim::Shifting::FreeSurface`, A = 2; `--shifting
//! A` sets A, 0 turns it off): a surface force without bulk pairs leaves the spacing to the
//! pressure alone, and without the shift a quarter of the strong-tension drop's particles
//! close to within 0.8 d of another. `--shift-rule fickian` runs the plain Fickian shift
//! instead, which throws a particle off each `--contact` drop at R/d = 20
//! (docs/verification.md, "Findings").
//!
//! The model and its measured figures are documented on `LineTension` and in
//! docs/verification.md (the surface-tension findings). This example prints what the cases
//! reduce to one number: the interior pressure every 0.025 s, each zero crossing of the
//! mode-2 moment with its extreme, and, with `--contact`, the cap measure beside the angle of
//! the circle through the chain's particles, every 0.025 s with one `--angle`. A model
//! written outside the crate against the `SurfaceTension` trait is
//! `examples/surface_tension_3d.rs` (the same tension in 3D, on the triangulated surface).

use clap::Parser;
use sph_sim::Shifting;
use sph_sim::boundary::WallTreatment;
use sph_sim::core::{D2, lattice};
use sph_sim::glam::DVec2;
use sph_sim::prelude::*;
use sph_verify::cases::{
    ANGLES, CAP_R, CAP_T, DROP_ETA, LINE_SHIFTING, cap_angle, cap_scene_on, drop_broke_up, drop_period,
    ellipse_scene, fitted_cap_angle, print_mode_crossings,
};

type S = D2<f64>;

#[derive(Parser, Debug)]
#[command(about = "A user-written surface-tension model (2D line tension) on the Laplace drop")]
struct Args {
    /// Drop radius over particle spacing, R/d (5 to 40).
    #[arg(long, default_value_t = 10)]
    resolution: usize,
    /// Run the mode-2 oscillation (the `oscillating-drop` case's ellipse) instead of the
    /// Laplace drop.
    #[arg(long)]
    oscillate: bool,
    /// Damping ratio beta of the surface viscosity (>= 0; 0 switches it off).
    #[arg(long, default_value_t = 3.0)]
    damping: f64,
    /// Run the static contact angle (the `contact-angle` case's block on a wetting floor, for
    /// each of its requested angles) instead of the Laplace drop.
    #[arg(long, conflicts_with = "oscillate")]
    contact: bool,
    /// With `--contact`: run this one contact angle, degrees (0 to 180), instead of the
    /// case's five.
    #[arg(long, requires = "contact")]
    angle: Option<f64>,
    /// With `--contact`: damping ratio of the contact line's friction along the wall (>= 0).
    #[arg(long, default_value_t = 6.0)]
    line_friction: f64,
    /// With `--contact`: the case's own floor of dynamic boundary particles instead of Adami
    /// walls.
    #[arg(long, requires = "contact")]
    dynamic_walls: bool,
    /// Particle shifting with its free-surface band (`sph_sim::Shifting::FreeSurface`) with
    /// this coefficient A (dimensionless, >= 0; default 2, the cases' scheme; 0 runs
    /// without shifting).
    #[arg(long, default_value_t = LINE_A)]
    shifting: f64,
    /// With `--shifting A`: `band` (default), the cases' shift with its free-surface band;
    /// `fickian`, the plain Fickian shift (`sph_sim::Shifting::Fickian`), which pushes the
    /// rows beneath a fast surface out through it.
    #[arg(long, value_enum, default_value_t = ShiftRule::Band)]
    shift_rule: ShiftRule,
}

/// The cases' shifting coefficient for the line tension.
const LINE_A: f64 = match LINE_SHIFTING {
    Shifting::FreeSurface { coefficient } | Shifting::Fickian { coefficient } => coefficient,
    _ => 0.0,
};

/// Which shifting `--shifting A` runs.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ShiftRule {
    /// `Shifting::FreeSurface`.
    Band,
    /// `Shifting::Fickian`.
    Fickian,
}

/// The drop simulation: the crate's defaults with the line tension as the surface model.
type Drop = Simulation<S, WendlandC4<S>, Tait<f64>, (), sph_sim::rheology::Newtonian<f64>, LineTension>;

const RHO0: f64 = 1000.0;
const SIGMA: f64 = 1.0;

fn centroid(p: &[DVec2]) -> DVec2 {
    p.iter().copied().sum::<DVec2>() / p.len() as f64
}

/// A zero-gravity 2D drop of `fluid` particles at spacing `d` (m) with viscosity `eta` (Pa s)
/// and the surface model `tension`.
fn drop(
    d: f64,
    eta: f64,
    tension: &LineTension,
    shifting: Shifting,
    fluid: &[DVec2],
) -> Result<Drop, BuildError> {
    SimulationBuilder::<S>::new(d)
        .shifting(shifting)
        .smoothing_ratio(1.15)
        .reference_density(RHO0)
        .sound_speed(20.0)
        .viscosity(eta)
        .fluid_positions(fluid)
        .surface_tension(tension.clone())
        .build()
}

/// A square of `n sqrt(pi)` particles a side, the area of a disc of radius `radius` (m) at
/// R/d = `n`; also the spacing, m.
fn square(radius: f64, n: usize) -> (Vec<DVec2>, f64) {
    let side = (n as f64 * core::f64::consts::PI.sqrt()).round() as usize;
    let d = radius * core::f64::consts::PI.sqrt() / side as f64;
    (lattice::cell_centred_lattice::<S>(DVec2::ZERO, [side, side, 1], d), d)
}

/// The Laplace drop of physics.md §B.8(a): interior virial pressure against sigma / R.
fn laplace(n: usize, tension: &LineTension, shifting: Shifting) -> Result<(), Box<dyn std::error::Error>> {
    let radius = 0.01 / core::f64::consts::PI.sqrt();
    let (fluid, d) = square(radius, n);
    let h = 1.15 * d;
    let mut sim = drop(d, 0.1, tension, shifting, &fluid)?;
    let (t_end, want) = (0.3, SIGMA / radius);
    println!(
        "Laplace drop: R = {:.2} mm, R/d = {n}, {} particles; sigma/R = {want:.1} Pa",
        1e3 * radius,
        fluid.len()
    );
    println!("{:>8} {:>16}", "t (s)", "interior p (Pa)");
    let (mut sum, mut samples, mut next_print) = (0.0, 0usize, 0.0);
    while sim.time() < t_end {
        sim.step()?;
        if sim.steps() % 10 != 0 {
            continue;
        }
        let p = sim.virial_pressure().ok_or("no virial pressure")?;
        let c = centroid(sim.fluid().pos());
        let inside: Vec<f64> = sim
            .fluid()
            .pos()
            .iter()
            .zip(&p)
            .filter(|(x, _)| (**x - c).length() < radius - 2.0 * h)
            .map(|(_, p)| *p)
            .collect();
        let mean = inside.iter().sum::<f64>() / inside.len().max(1) as f64;
        if sim.time() >= next_print {
            println!("{:>8.3} {:>16.1}", sim.time(), mean);
            next_print += 0.025;
        }
        if sim.time() > 0.5 * t_end {
            sum += mean;
            samples += 1;
        }
    }
    let mean = sum / samples.max(1) as f64;
    println!(
        "mean over {:.2}-{t_end} s: {mean:.1} Pa, {:+.1} % of sigma/R ({} steps)",
        0.5 * t_end,
        100.0 * (mean / want - 1.0),
        sim.steps()
    );
    Ok(())
}

/// The mode-2 oscillation of physics.md §B.8(b) from a smooth start.
fn oscillate(n: usize, tension: &LineTension, shifting: Shifting) -> Result<(), Box<dyn std::error::Error>> {
    // The case's own scene: the ellipse a = R (1 + e), b = R / (1 + e) (R = 10 mm, e = 0.1) cut
    // from the lattice at R/d = n, at rest, with the case's viscosity.
    let e = 0.1;
    let mut sim = ellipse_scene(n, DROP_ETA).shifting(shifting).surface_tension(tension.clone()).build()?;
    let period = drop_period();
    println!("Mode-2 drop: R = 10 mm, R/d = {n}, e = {e}; Rayleigh period {:.2} ms", 1e3 * period);
    let moment = |x: &[DVec2]| {
        let c = centroid(x);
        x.iter().map(|x| (x.x - c.x).powi(2) - (x.y - c.y).powi(2)).sum::<f64>()
    };
    let q0 = moment(sim.fluid().pos());
    print_mode_crossings(q0, period, 2.3 * period, || {
        sim.step()?;
        Ok::<_, Box<dyn std::error::Error>>((sim.time(), moment(sim.fluid().pos()), sim.steps()))
    })?;
    Ok(())
}

/// The static contact angle of physics.md §B.8(c) on the `contact-angle` case's scene (its
/// block on a floor, R = 5 mm, 0.15 s), on the walls `walls`: the cap measure [`cap_angle`]
/// and, beside it, the angle of the circle the chain lies on ([`fitted_cap_angle`] through
/// the chain's particles, the case's own measure through its free-surface particles); each
/// angle's run is reported, a blow-up included, and with one angle the angle every 0.025 s
/// too.
fn contact(
    n: usize,
    tension: &LineTension,
    shifting: Shifting,
    walls: WallTreatment,
    angles: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let d = CAP_R / n as f64;
    println!(
        "Contact angle: half-disc R = {:.1} mm at R/d = {n} on {walls:?} walls, {CAP_T} s (the contact-angle case's scene)",
        1e3 * CAP_R
    );
    println!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "requested", "measured", "error", "circle", "error", "steps"
    );
    let circle = |sim: &Drop| {
        let x = sim.fluid().pos();
        let mut chain: Vec<usize> = sim.surface_tension().edges().iter().flat_map(|&(i, j)| [i, j]).collect();
        chain.sort_unstable();
        chain.dedup();
        let points: Vec<DVec2> = chain.into_iter().map(|i| x[i]).collect();
        let area = sim.fluid().mass().iter().sum::<f64>() / RHO0;
        if drop_broke_up(x, d) {
            return f64::NAN;
        }
        fitted_cap_angle(&points, d, area).map_or(f64::NAN, |f| f.angle)
    };
    for &theta in angles {
        let mut sim =
            cap_scene_on(n, theta, walls)?.shifting(shifting).surface_tension(tension.clone()).build()?;
        let mut next_print = 0.0;
        while sim.time() < CAP_T {
            if let Err(e) = sim.step() {
                println!(
                    "{theta:>10.0} {:>10} {:>10} {:>10} {:>10} {:>8}  ({e})",
                    "-",
                    "-",
                    "-",
                    "-",
                    sim.steps()
                );
                break;
            }
            if angles.len() == 1 && sim.time() >= next_print {
                println!(
                    "    t = {:.3} s: {:.1} deg (circle {:.1} deg)",
                    sim.time(),
                    cap_angle(sim.fluid().pos(), d),
                    circle(&sim)
                );
                next_print += 0.025;
            }
        }
        if sim.time() >= CAP_T {
            let (angle, fitted) = (cap_angle(sim.fluid().pos(), d), circle(&sim));
            println!(
                "{theta:>10.0} {angle:>10.1} {:>+10.1} {fitted:>10.1} {:>+10.1} {:>8}{}",
                angle - theta,
                fitted - theta,
                sim.steps(),
                if angle.is_nan() { "  (the drop broke up)" } else { "" }
            );
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if !(5..=40).contains(&args.resolution) {
        return Err(format!("--resolution {} must be within 5..=40", args.resolution).into());
    }
    // The model names a bad ratio in its error.
    let tension =
        LineTension::new(SIGMA)?.with_damping(args.damping)?.with_line_friction(args.line_friction)?;
    // The builder names a bad coefficient in its error.
    let shifting = match (args.shifting, args.shift_rule) {
        (0.0, _) => Shifting::Off,
        (coefficient, ShiftRule::Fickian) => Shifting::Fickian { coefficient },
        (coefficient, ShiftRule::Band) => Shifting::FreeSurface { coefficient },
    };
    if args.contact {
        let angles = args.angle.map_or(ANGLES.to_vec(), |a| vec![a]);
        if angles.iter().any(|a| !(0.0..=180.0).contains(a)) {
            return Err(format!("--angle {:?} must be within 0..=180 degrees", args.angle).into());
        }
        let walls = if args.dynamic_walls { WallTreatment::Dynamic } else { WallTreatment::Adami2012 };
        contact(args.resolution, &tension, shifting, walls, &angles)
    } else if args.oscillate {
        oscillate(args.resolution, &tension, shifting)
    } else {
        laplace(args.resolution, &tension, shifting)
    }
}
