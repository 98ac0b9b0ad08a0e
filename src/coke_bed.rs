//! Slag trickling through a packed coke bed (physics.md §A.7, §A.8), reduced in size.
//!
//! The scene: a bed of coke-like pieces ([`sph_sim::boundary::bed`]) in a square box with side
//! walls and an open bottom (fluid below the bed floor leaves through the outflow), a layer of
//! slag above it (rho 2600 kg/m^3, sigma 0.5 N/m, Cross/Bingham with eta_B 0.1 Pa s and the
//! chosen tau_B), the Kondo surface tension with a slag/coke contact angle (default 160 deg,
//! poor wetting), no-slip Adami walls. [`run`] steps it, classifies static liquid, and writes
//! VTU files, CSV tables and a JSON summary under the output folder.

use std::path::PathBuf;
use std::time::Instant;

use sph_sim::boundary::bed::{Bed, BedReport, BedSpec, generate_bed};
use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::boundary::{WallSet, Wetting};
use sph_sim::core::{D3, Periodicity, lattice};
use sph_sim::glam::DVec3;
use sph_sim::post::output::{Field, write_csv, write_text, write_vtu};
use sph_sim::post::plot::Chart;
use sph_sim::post::{
    Bin, StaticClassifier, droplets, fit_through_origin, holdup, log_histogram, piece_contacts,
    projected_areas, vertical_profile,
};
use sph_sim::rheology::{Cross, CrossMapping};
use sph_sim::surface_tension::Kondo;
use sph_sim::{NegativePressure, SimulationBuilder};

type S = D3<f64>;
type Error = Box<dyn std::error::Error>;

/// The run's settings. [`Config::default`] is the reduced case the example runs with no
/// arguments; [`Config::paper`] is the paper's case.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::struct_excessive_bools)] // independent run switches
pub struct Config {
    /// Box side, m (square cross-section; paper 0.2).
    pub box_size: f64,
    /// Particle spacing d, m (paper 1e-3).
    pub spacing: f64,
    /// Mean equivalent diameter of a coke piece, m (paper: not given; 0.024 fills its box).
    pub piece_size: f64,
    /// Distinct piece shapes (paper 15).
    pub shapes: usize,
    /// Copies of each shape (paper 40).
    pub copies: usize,
    /// Slag layer thickness, m (paper 0.01).
    pub layer: f64,
    /// Bingham yield stress tau_B, Pa (paper 0, 0.2, 2, 20).
    pub tau_b: f64,
    /// Bingham viscosity eta_B, Pa s (paper 0.1).
    pub eta_b: f64,
    /// eta0 / eta_B of the Cross regularisation (paper 1000).
    pub eta_ratio: f64,
    /// Slag density, kg/m^3 (paper 2600).
    pub density: f64,
    /// Surface tension, N/m (paper 0.5).
    pub sigma: f64,
    /// Slag/coke contact angle, degrees (default 160: poor wetting, physics.md §A.3).
    pub contact_angle: f64,
    /// Sound speed, m/s (paper: not given; default 20, 20x the free-fall speed over the
    /// reduced box; 10 m/s stopped at t = 0.08 s before the continuity equation's support
    /// gate, and has not been rerun since).
    pub sound_speed: f64,
    /// Simulated time, s (paper: 2).
    pub end_time: f64,
    /// Interval between outputs, s.
    pub output_every: f64,
    /// Seed of the bed.
    pub seed: u64,
    /// Static-liquid speed threshold, m/s (physics.md §A.7: 1e-3).
    pub static_speed: f64,
    /// Static-liquid window, s (physics.md §A.7: 0.05).
    pub static_window: f64,
    /// Output folder (created).
    pub out: PathBuf,
    /// Whether to write VTU files of the fluid at every output.
    pub vtu: bool,
    /// Monaghan artificial viscosity alpha (default 0.02, as for the dam break's splashing
    /// front).
    pub artificial_viscosity: f64,
    /// Coke wall treatment (default Adami 2012).
    pub dynamic_coke: bool,
    /// Backward-Euler viscosity ([`sph_sim::ViscousIntegration::implicit`]; default off):
    /// dt is then the acoustic limit instead of the eta0 viscous limit.
    pub implicit_viscosity: bool,
    /// Fraction of the smallest stability limit used as dt (0, 1]; default 1.
    pub dt_safety: f64,
    /// Steps between MLS re-initialisations of the continuity density (default 100).
    pub reinit_every: u32,
    /// Whether the re-initialisation also applies next to walls (default false: the MLS
    /// re-initialisation drives a near-wall instability, docs/verification.md).
    pub reinit_near_walls: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            box_size: 0.06,
            spacing: 2e-3,
            piece_size: 0.012,
            shapes: 5,
            copies: 12,
            layer: 0.01,
            tau_b: 2.0,
            eta_b: 0.1,
            eta_ratio: 1000.0,
            density: 2600.0,
            sigma: 0.5,
            contact_angle: 160.0,
            sound_speed: 20.0,
            end_time: 0.25,
            output_every: 0.025,
            seed: 1,
            static_speed: 1e-3,
            static_window: 0.05,
            out: PathBuf::from("coke_bed_output"),
            vtu: true,
            artificial_viscosity: 0.02,
            dynamic_coke: false,
            implicit_viscosity: false,
            dt_safety: 1.0,
            reinit_every: 100,
            reinit_near_walls: false,
        }
    }
}

impl Config {
    /// The paper's case (physics.md §A.8): 0.2 m box, d = 1 mm, 15 x 40 pieces of 24 mm,
    /// 2 s of flow.
    pub fn paper() -> Self {
        Self {
            box_size: 0.2,
            spacing: 1e-3,
            piece_size: 0.024,
            shapes: 15,
            copies: 40,
            end_time: 2.0,
            output_every: 0.05,
            ..Self::default()
        }
    }

    /// Rough particle counts (fluid, wall) and steps of the run, from the viscous time-step
    /// limit `0.136 h^2 rho / eta0` (3D, Wendland C4 at h/d = 1.15; it binds for the Cross
    /// model).
    pub fn estimate(&self) -> (f64, f64, f64) {
        let d = self.spacing;
        let fluid = self.box_size * self.box_size * self.layer / d.powi(3);
        let pieces = (self.shapes * self.copies) as f64;
        // Wall particles fill each piece to 3 d below its surface (area about pi D^2 / 0.85).
        let piece_volume = core::f64::consts::PI / 6.0 * self.piece_size.powi(3);
        let piece_area = core::f64::consts::PI * self.piece_size.powi(2) / 0.85;
        let shell = piece_volume.min(piece_area * 3.0 * d) / d.powi(3);
        let h = 1.15 * d;
        let eta0 = if self.tau_b > 0.0 { self.eta_b * self.eta_ratio } else { self.eta_b };
        let dt_visc = 0.136 * h * h * self.density / eta0;
        let dt_acoustic = 0.25 * h / (self.sound_speed + 1.0);
        (fluid, pieces * shell, self.end_time / dt_visc.min(dt_acoustic))
    }
}

/// What one output reports while the run goes.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Simulated time, s.
    pub time: f64,
    /// End time, s.
    pub end_time: f64,
    /// Steps so far.
    pub steps: u64,
    /// Wall-clock time so far, s.
    pub wall: f64,
    /// Fluid particles left.
    pub fluid: usize,
    /// Total holdup (liquid in the bed over the bed volume).
    pub holdup: f64,
}

/// The run's figures (also written as `summary.json`).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The bed.
    pub bed: BedReport,
    /// Bed volume (box cross-section x bed height), m^3.
    pub bed_volume: f64,
    /// Fluid and wall particles at the start.
    pub particles: (usize, usize),
    /// Steps and wall time, s.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Liquid mass at the start, kg.
    pub mass_initial: f64,
    /// Liquid mass that left through the outflow, kg.
    pub mass_drained: f64,
    /// Liquid mass left in the box at the end, kg.
    pub mass_final: f64,
    /// Liquid volume (sum of m / rho) at the start and the end, m^3.
    pub volume: (f64, f64),
    /// Holdup at the end: total, static, dynamic (m^3 / m^3).
    pub holdup: (f64, f64, f64),
    /// Droplets at the end: count and volumes (m^3), largest first.
    pub droplets: Vec<f64>,
    /// Sum of the last vertical profile, m^3 (equals the in-box liquid volume above the bed
    /// floor).
    pub profile_volume: f64,
    /// The static (held-up) particles inside the bed at the end: position (m) and volume (m^3),
    /// for site coincidence between runs ([`sph_sim::post::coincidence`]).
    pub held: Vec<(DVec3, f64)>,
    /// Per coke piece (the paper's Fig. 9): projected area A_proj (m^2), the number of holdup
    /// droplets touching it n_d and their volume V_d (m^3).
    pub pieces: Vec<(f64, usize, f64)>,
    /// The slope k of V_d = k A_proj fitted through the origin, m (None without holdup).
    pub fig9_slope: Option<f64>,
    /// [`sph_sim::Simulation::state_hash`] of the final state (determinism checks).
    pub state_hash: u64,
    /// Static holdup at the end for the speed thresholds [`SENSITIVITY_SPEEDS`] (m/s) with the
    /// same window: `(v_s, h_s)`.
    pub static_sensitivity: Vec<(f64, f64)>,
}

/// Speed thresholds, m/s, at which the static holdup's sensitivity is reported.
pub const SENSITIVITY_SPEEDS: [f64; 3] = [1e-3, 3e-3, 1e-2];

impl Summary {
    /// The modified capillary number of this bed and the static holdup Ohgusu et al.'s
    /// correlation predicts for it (physics.md §A.7), with the bed's measured porosity,
    /// piece sphericity and equivalent diameter and the run's contact angle.
    pub fn ohgusu(&self, cfg: &Config) -> (f64, f64) {
        let cp = sph_sim::post::modified_capillary_number(
            cfg.density,
            9.81,
            self.bed.sphericity,
            self.bed.porosity,
            self.bed.equivalent_diameter,
            cfg.sigma,
            cfg.contact_angle,
        );
        (cp, sph_sim::post::ohgusu_static_holdup(cp))
    }

    /// The summary as a few lines of text (also written as `summary.txt`).
    pub fn to_text(&self, cfg: &Config) -> String {
        let (cp, hs) = self.ohgusu(cfg);
        let g = 1e3;
        format!(
            concat!(
                "coke bed, tau_B = {} Pa, d = {} m, box {} m, contact angle {} deg\n",
                "bed: porosity {:.3}, height {:.4} m, piece diameter {:.4} m, sphericity {:.3}\n",
                "particles: {} fluid, {} wall; {} steps in {:.0} s\n",
                "liquid: {:.2} g at the start, {:.2} g drained, {:.2} g left\n",
                "holdup: total {:.4}, static {:.4}, dynamic {:.4}\n",
                "droplets: {} (largest {:.3e} m^3)\n",
                "Fig. 9 slope V_d / A_proj: {}\n",
                "static holdup by speed threshold: {}\n",
                "Ohgusu: Cp*_m = {:.2}, predicted static holdup {:.4}\n",
                "state hash {:016x}\n"
            ),
            cfg.tau_b,
            cfg.spacing,
            cfg.box_size,
            cfg.contact_angle,
            self.bed.porosity,
            self.bed.height,
            self.bed.equivalent_diameter,
            self.bed.sphericity,
            self.particles.0,
            self.particles.1,
            self.steps,
            self.wall_s,
            self.mass_initial * g,
            self.mass_drained * g,
            self.mass_final * g,
            self.holdup.0,
            self.holdup.1,
            self.holdup.2,
            self.droplets.len(),
            self.droplets.first().copied().unwrap_or(0.0),
            self.fig9_slope.map_or_else(|| "none (no holdup droplets)".to_string(), |k| format!("{k:.3e} m")),
            self.static_sensitivity
                .iter()
                .map(|(v, h)| format!("{h:.4} at {v:e} m/s"))
                .collect::<Vec<_>>()
                .join(", "),
            cp,
            hs,
            self.state_hash,
        )
    }

    /// The summary as JSON (one object, one line).
    pub fn to_json(&self, cfg: &Config) -> String {
        let (cp, hs) = self.ohgusu(cfg);
        let v = serde_json::json!({
            "tau_b_pa": cfg.tau_b,
            "contact_angle_deg": cfg.contact_angle,
            "spacing_m": cfg.spacing,
            "box_m": cfg.box_size,
            "porosity": self.bed.porosity,
            "bed_height_m": self.bed.height,
            "piece_diameter_m": self.bed.equivalent_diameter,
            "sphericity": self.bed.sphericity,
            "fluid_particles": self.particles.0,
            "wall_particles": self.particles.1,
            "steps": self.steps,
            "wall_s": self.wall_s,
            "mass_initial_kg": self.mass_initial,
            "mass_drained_kg": self.mass_drained,
            "mass_final_kg": self.mass_final,
            "holdup_total": self.holdup.0,
            "holdup_static": self.holdup.1,
            "holdup_dynamic": self.holdup.2,
            "static_holdup_by_speed": self.static_sensitivity,
            "droplets": self.droplets.len(),
            "largest_droplet_m3": self.droplets.first().copied().unwrap_or(0.0),
            "fig9_slope_m": self.fig9_slope,
            "ohgusu_capillary_number": cp,
            "ohgusu_static_holdup": hs,
            "state_hash": format!("{:016x}", self.state_hash),
        });
        format!("{v}\n")
    }
}

fn xyz(v: DVec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

type Sim =
    sph_sim::Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), Cross<f64>, Kondo>;

/// The assembled scene: the bed, its wall particles, the simulation, the outflow level and the
/// top of the side walls (m).
struct Scene {
    bed: Bed,
    coke: Vec<DVec3>,
    /// The piece of each coke particle.
    piece_of: Vec<u32>,
    sim: Sim,
    z_lo: f64,
    z_hi: f64,
}

/// Generates the bed, writes `bed.vtu`, and builds the simulation.
fn build_scene(cfg: &Config) -> Result<Scene, Error> {
    std::fs::create_dir_all(&cfg.out)?;
    let d = cfg.spacing;
    let l = cfg.box_size;
    let bed = generate_bed(&BedSpec {
        lo: DVec3::ZERO,
        hi: DVec3::new(l, l, l),
        shapes: cfg.shapes,
        copies: cfg.copies,
        size: cfg.piece_size,
        seed: cfg.seed,
        ..BedSpec::default()
    })?;
    let layers = layers_for_support(2.0 * 1.15 * d, d)?;
    let n_side = (l / d).round() as usize;
    let origin = DVec3::ZERO;
    let coke = bed.wall_particles(d, layers, origin);
    let piece_of = piece_labels(&bed, &coke);
    write_bed(cfg, &bed, &coke, &piece_of)?;
    // Slag layer above the bed, on the fluid lattice.
    let z0 = ((bed.report.height / d).ceil() + 1.0) * d;
    let nz = (cfg.layer / d).round().max(1.0) as usize;
    let slag = lattice::cell_centred_lattice::<S>(DVec3::new(0.0, 0.0, z0), [n_side, n_side, nz], d);
    // Side walls from below the bed floor (the outflow) to above the slag.
    let z_lo = -4.0 * d;
    let z_hi = z0 + (nz as f64 + 4.0) * d;
    let sides = box_walls::<S>(
        DVec3::new(0.0, 0.0, z_lo),
        DVec3::new(n_side as f64 * d, n_side as f64 * d, z_lo + ((z_hi - z_lo) / d).round() * d),
        d,
        layers,
        Faces { closed: [[true; 2], [true; 2], [false; 2]] },
    )?;
    let wetting = Wetting::ContactAngle(cfg.contact_angle);
    let slag_model = Cross::bingham_with(cfg.eta_b, cfg.tau_b, cfg.eta_ratio, CrossMapping::Matched)?;
    let sim = SimulationBuilder::<S>::new(d)
        .reference_density(cfg.density)
        .sound_speed(cfg.sound_speed)
        .gravity(DVec3::new(0.0, 0.0, -9.81))
        .negative_pressure(NegativePressure::ClampToZero)
        .artificial_viscosity(cfg.artificial_viscosity)
        .density_mode(sph_sim::DensityMode::Continuity { reinit_every: cfg.reinit_every })
        .reinit_near_walls(cfg.reinit_near_walls)
        .time_step(sph_sim::TimeStep::Adaptive { safety: cfg.dt_safety, max: f64::INFINITY })
        .rheology(slag_model)
        .viscous_integration(if cfg.implicit_viscosity {
            sph_sim::ViscousIntegration::implicit()
        } else {
            sph_sim::ViscousIntegration::Explicit
        })
        .domain(DVec3::new(-l, -l, z_lo - l), DVec3::new(2.0 * l, 2.0 * l, z_hi + l))
        .fluid_positions(&slag)
        .wall(WallSet::new(sides)?.with_wetting(wetting)?)
        .wall({
            let w = WallSet::new(coke.clone())?.with_wetting(wetting)?;
            if cfg.dynamic_coke { w.with_treatment(sph_sim::boundary::WallTreatment::Dynamic) } else { w }
        })
        .surface_tension(Kondo::new(cfg.sigma)?)
        .build()?;
    Ok(Scene { bed, coke, piece_of, sim, z_lo, z_hi })
}

/// The static-liquid classifier of the run and those of the sensitivity thresholds.
struct Classifiers {
    main: StaticClassifier,
    extra: Vec<StaticClassifier>,
}

impl Classifiers {
    fn new(cfg: &Config) -> Result<Self, Error> {
        let extra = SENSITIVITY_SPEEDS.iter().map(|&v| StaticClassifier::new(v, cfg.static_window));
        Ok(Self {
            main: StaticClassifier::new(cfg.static_speed, cfg.static_window)?,
            extra: extra.collect::<Result<_, _>>()?,
        })
    }

    fn update(&mut self, t: f64, vel: &[DVec3]) {
        self.main.update::<S>(t, vel);
        for c in &mut self.extra {
            c.update::<S>(t, vel);
        }
    }

    /// `(v_s, h_s)` for each sensitivity threshold.
    fn sensitivity(
        &self,
        pos: &[DVec3],
        vol: &[f64],
        bed_top: f64,
        bed_volume: f64,
    ) -> Result<Vec<(f64, f64)>, Error> {
        let in_bed: Vec<bool> = pos.iter().map(|x| x.z >= 0.0 && x.z <= bed_top).collect();
        let mut rows = Vec::new();
        for (c, &v) in self.extra.iter().zip(&SENSITIVITY_SPEEDS) {
            rows.push((v, holdup(vol, &in_bed, &c.is_static(), bed_volume)?.static_));
        }
        Ok(rows)
    }

    fn retain(&mut self, keep: &[bool]) {
        self.main.retain(keep);
        for c in &mut self.extra {
            c.retain(keep);
        }
    }
}

/// Builds the bed and runs the scene, calling `progress` at every output.
pub fn run(cfg: &Config, mut progress: impl FnMut(&Progress)) -> Result<Summary, Error> {
    let Scene { bed, coke, piece_of, mut sim, z_lo, z_hi } = build_scene(cfg)?;
    let d = cfg.spacing;
    let l = cfg.box_size;
    let wall_particles = sim.wall(0).map_or(0, sph_sim::core::Particles::len) + coke.len();
    let fluid0 = sim.fluid().len();
    let mass_initial: f64 = sim.fluid().mass().iter().sum();
    let volume_of = |f: &sph_sim::core::Particles<S>| -> Vec<f64> {
        f.mass().iter().zip(f.density()).map(|(m, r)| m / r).collect()
    };
    let volume_initial: f64 = volume_of(sim.fluid()).iter().sum();
    let bed_top = bed.report.height;
    let bed_volume = l * l * bed_top;
    let mut classifiers = Classifiers::new(cfg)?;
    let (mut mass_drained, mut history, mut profiles) = (0.0, Vec::new(), Vec::new());
    let dz = 0.005f64.min(bed_top / 4.0).max(d);
    let bins = (z_hi / dz).ceil() as usize;
    let start = Instant::now();
    let mut next_output = 0.0;
    let mut frame = 0;
    let mut last_holdup = (0.0, 0.0, 0.0);
    loop {
        let t = sim.time();
        classifiers.update(t, sim.fluid().vel());
        let classifier = &classifiers.main;
        if t >= next_output - 1e-12 || t >= cfg.end_time {
            let f = sim.fluid();
            let vol = volume_of(f);
            let in_bed: Vec<bool> = f.pos().iter().map(|x| x.z >= 0.0 && x.z <= bed_top).collect();
            let held = classifier.is_static();
            let h = holdup(&vol, &in_bed, &held, bed_volume)?;
            last_holdup = (h.total, h.static_, h.dynamic);
            history.push(vec![t, h.total, h.static_, h.dynamic, mass_drained, f.len() as f64]);
            let profile = vertical_profile::<S>(f.pos(), &vol, 2, 0.0, dz, bins)?;
            let held_vol: Vec<f64> = vol.iter().zip(&held).map(|(v, s)| if *s { *v } else { 0.0 }).collect();
            let held_profile = vertical_profile::<S>(f.pos(), &held_vol, 2, 0.0, dz, bins)?;
            for k in 0..bins {
                profiles.push(vec![t, (k as f64 + 0.5) * dz, profile[k], held_profile[k]]);
            }
            if cfg.vtu {
                write_fluid(cfg, &sim, &vol, &held, frame)?;
            }
            progress(&Progress {
                time: t,
                end_time: cfg.end_time,
                steps: sim.steps(),
                wall: start.elapsed().as_secs_f64(),
                fluid: f.len(),
                holdup: h.total,
            });
            frame += 1;
            next_output += cfg.output_every;
        }
        if t >= cfg.end_time * (1.0 - 1e-12) || sim.fluid().is_empty() {
            break;
        }
        step_or_explain(&mut sim, &bed, d)?;
        // The outflow: liquid below the bed floor leaves. Most steps nothing reaches it, so
        // look before copying anything.
        let outflow = z_lo + 2.0 * d;
        let f = sim.fluid();
        if f.pos().iter().any(|x| x.z < outflow) {
            let keep: Vec<bool> = f.pos().iter().map(|x| x.z >= outflow).collect();
            mass_drained += f.mass().iter().zip(&keep).filter(|(_, k)| !**k).map(|(m, _)| m).sum::<f64>();
            sim.remove_fluid(|i, _| !keep[i]);
            classifiers.retain(&keep);
        }
    }
    let f = sim.fluid();
    let vol = volume_of(f);
    let summary = Summary {
        bed: bed.report,
        bed_volume,
        particles: (fluid0, wall_particles),
        steps: sim.steps(),
        wall_s: start.elapsed().as_secs_f64(),
        mass_initial,
        mass_drained,
        mass_final: f.mass().iter().sum(),
        volume: (volume_initial, vol.iter().sum()),
        holdup: last_holdup,
        droplets: Vec::new(),
        profile_volume: profiles.iter().rev().take(bins).map(|r| r[2]).sum(),
        held: f
            .pos()
            .iter()
            .zip(&vol)
            .zip(classifiers.main.is_static())
            .filter(|((x, _), s)| *s && x.z >= 0.0 && x.z <= bed_top)
            .map(|((x, v), _)| (*x, *v))
            .collect(),
        pieces: Vec::new(),
        fig9_slope: None,
        state_hash: sim.state_hash(),
        static_sensitivity: classifiers.sensitivity(f.pos(), &vol, bed_top, bed_volume)?,
    };
    let coke_set = CokeSet { pos: &coke, piece_of: &piece_of, pieces: bed.pieces.len() };
    finish(cfg, &sim, &vol, summary, &history, &profiles, &coke_set)
}

/// The coke particles and the piece of each.
struct CokeSet<'a> {
    pos: &'a [DVec3],
    piece_of: &'a [u32],
    pieces: usize,
}

/// Droplets, the per-piece contacts, the CSV tables, the plots and the JSON summary at the end
/// of a run.
fn finish(
    cfg: &Config,
    sim: &Sim,
    vol: &[f64],
    mut summary: Summary,
    history: &[Vec<f64>],
    profiles: &[Vec<f64>],
    coke: &CokeSet<'_>,
) -> Result<Summary, Error> {
    let f = sim.fluid();
    let link = 2.0 * sim.smoothing_length();
    let none = Periodicity::none();
    let drops = droplets::<S>(f.pos(), vol, link, &none)?;
    summary.droplets = drops.droplets.iter().map(|x| x.volume).collect();
    let hist = log_histogram(&summary.droplets, 1e-10, 1e-4, 12)?;
    // Fig. 9: holdup droplets (connected static liquid in the bed) touching each piece.
    let held_pos: Vec<DVec3> = summary.held.iter().map(|h| h.0).collect();
    let held_vol: Vec<f64> = summary.held.iter().map(|h| h.1).collect();
    let held_drops = droplets::<S>(&held_pos, &held_vol, link, &none)?;
    let contacts =
        piece_contacts::<S>(&held_drops, &held_pos, coke.pos, coke.piece_of, coke.pieces, link, &none)?;
    let areas = projected_areas::<S>(coke.pos, coke.piece_of, coke.pieces, 2)?;
    summary.pieces = areas.iter().zip(&contacts).map(|(a, c)| (*a, c.droplets, c.volume)).collect();
    let v_d: Vec<f64> = contacts.iter().map(|c| c.volume).collect();
    summary.fig9_slope = if v_d.iter().any(|&v| v > 0.0) { fit_through_origin(&areas, &v_d) } else { None };
    write_csv(
        &cfg.out.join("pieces.csv"),
        &["piece", "projected_area_m2", "holdup_droplets", "holdup_volume_m3"],
        &summary
            .pieces
            .iter()
            .enumerate()
            .map(|(k, p)| vec![k as f64, p.0, p.1 as f64, p.2])
            .collect::<Vec<_>>(),
    )?;
    write_plots(cfg, history, profiles, &hist, &summary)?;
    write_csv(
        &cfg.out.join("droplet_histogram.csv"),
        &["v_lo_m3", "v_hi_m3", "count", "volume_m3"],
        &hist.iter().map(|b| vec![b.lo, b.hi, b.count as f64, b.sum]).collect::<Vec<_>>(),
    )?;
    write_csv(
        &cfg.out.join("holdup.csv"),
        &["t_s", "total", "static", "dynamic", "drained_kg", "fluid_particles"],
        history,
    )?;
    write_csv(&cfg.out.join("profiles.csv"), &["t_s", "z_m", "liquid_m3", "static_m3"], profiles)?;
    write_text(&cfg.out.join("summary.json"), &summary.to_json(cfg))?;
    write_text(&cfg.out.join("summary.txt"), &summary.to_text(cfg))?;
    Ok(summary)
}

/// The run's PNG plots: holdup over time, the vertical liquid profiles (the paper's Fig. 3) and
/// those of the static liquid (Fig. 4), the droplet-volume histogram (Fig. 8) and the holdup
/// volume per piece against its projected area with the fitted slope (Fig. 9).
fn write_plots(
    cfg: &Config,
    history: &[Vec<f64>],
    profiles: &[Vec<f64>],
    hist: &[Bin],
    summary: &Summary,
) -> Result<(), Error> {
    let (w, h) = (900, 560);
    let column = |k: usize| history.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    Chart::new(&format!("Holdup, tau_B = {} Pa", cfg.tau_b), "t (s)", "holdup (m^3 liquid / m^3 bed)")
        .line("total", &column(1))
        .line("static", &column(2))
        .line("dynamic", &column(3))
        .write_png(&cfg.out.join("holdup.png"), w, h)?;
    // Up to six output times, evenly spread, as (volume, height) curves.
    let times: Vec<f64> = {
        let mut t: Vec<f64> = profiles.iter().map(|r| r[0]).collect();
        t.dedup();
        let step = t.len().div_ceil(6).max(1);
        t.iter().copied().step_by(step).chain(t.last().copied()).collect::<Vec<_>>()
    };
    for (column, name, title) in [
        (2, "profiles.png", "Liquid volume by height (Fig. 3)"),
        (3, "static_profiles.png", "Static (held-up) liquid by height (Fig. 4)"),
    ] {
        let mut chart = Chart::new(
            &format!("{title}, tau_B = {} Pa", cfg.tau_b),
            "liquid volume per slab (m^3)",
            "z (m)",
        );
        let mut last = f64::NAN;
        for &t in &times {
            if t == last {
                continue;
            }
            last = t;
            let curve: Vec<(f64, f64)> =
                profiles.iter().filter(|r| r[0] == t).map(|r| (r[column], r[1])).collect();
            chart = chart.line(&format!("t = {t:.3} s"), &curve);
        }
        chart.write_png(&cfg.out.join(name), w, h)?;
    }
    let bars: Vec<(f64, f64, f64)> = hist.iter().map(|b| (b.lo, b.hi, b.count as f64)).collect();
    Chart::new(
        &format!("Droplet volumes at the end (Fig. 8), tau_B = {} Pa", cfg.tau_b),
        "droplet volume (m^3)",
        "droplets",
    )
    .log_x()
    .bars("droplets", &bars)
    .write_png(&cfg.out.join("droplet_histogram.png"), w, h)?;
    let pts: Vec<(f64, f64)> = summary.pieces.iter().map(|p| (p.0, p.2)).collect();
    let mut fig9 = Chart::new(
        &format!("Holdup droplet volume per coke piece (Fig. 9), tau_B = {} Pa", cfg.tau_b),
        "projected area A_proj (m^2)",
        "V_d (m^3)",
    )
    .points("pieces", &pts);
    if let Some(k) = summary.fig9_slope {
        let a_max = pts.iter().map(|p| p.0).fold(0.0, f64::max);
        fig9 = fig9.line(&format!("V_d = {k:.3e} m x A_proj"), &[(0.0, 0.0), (a_max, k * a_max)]);
    }
    fig9.write_png(&cfg.out.join("fig9_pieces.png"), w, h)?;
    Ok(())
}

/// One step; a blow-up's error also names where it happened: the particle's position and
/// its distance to the nearest coke surface.
fn step_or_explain(sim: &mut Sim, bed: &Bed, d: f64) -> Result<(), Error> {
    let Err(e) = sim.step() else { return Ok(()) };
    let at = match e {
        sph_sim::StepError::DensityBlowUp { particle, .. }
        | sph_sim::StepError::NonFinite { particle, .. }
            if particle < sim.fluid().len() =>
        {
            let x = sim.fluid().pos()[particle];
            let s = bed.pieces.iter().map(|p| p.signed_distance(x)).fold(f64::INFINITY, f64::min);
            format!(" (at {x:.4} m, {:.2} d from the nearest coke surface, t = {:.4} s)", s / d, sim.time())
        }
        _ => String::new(),
    };
    Err(format!("{e}{at}").into())
}

/// The piece each coke particle belongs to (the nearest piece surface).
fn piece_labels(bed: &Bed, coke: &[DVec3]) -> Vec<u32> {
    coke.iter()
        .map(|&x| {
            bed.pieces
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.signed_distance(x).total_cmp(&b.1.signed_distance(x)))
                .map_or(0, |(k, _)| k as u32)
        })
        .collect()
}

/// The bed as wall particles with their piece (`bed.vtu`) and as a surface mesh (`bed.stl`).
fn write_bed(cfg: &Config, bed: &Bed, coke: &[DVec3], piece_of: &[u32]) -> Result<(), Error> {
    let pts: Vec<[f64; 3]> = coke.iter().map(|&x| xyz(x)).collect();
    write_vtu(&cfg.out.join("bed.vtu"), &pts, &[Field::Label("piece", piece_of)])?;
    bed.to_mesh(2).write_stl(&cfg.out.join("bed.stl"))?;
    Ok(())
}

fn write_fluid(cfg: &Config, sim: &Sim, vol: &[f64], held: &[bool], frame: usize) -> Result<(), Error> {
    let f = sim.fluid();
    let pts: Vec<[f64; 3]> = f.pos().iter().map(|&x| xyz(x)).collect();
    let vel: Vec<[f64; 3]> = f.vel().iter().map(|&x| xyz(x)).collect();
    let drops = droplets::<S>(f.pos(), vol, 2.0 * sim.smoothing_length(), &Periodicity::none())?;
    let held: Vec<u32> = held.iter().map(|&s| u32::from(s)).collect();
    let n = f.len();
    let (gdot, eta) = if sim.shear_rates().len() == n {
        (sim.shear_rates().to_vec(), sim.viscosities().to_vec())
    } else {
        (vec![0.0; n], vec![0.0; n])
    };
    write_vtu(
        &cfg.out.join(format!("fluid_{frame:04}.vtu")),
        &pts,
        &[
            Field::Vector("velocity_m_s", &vel),
            Field::Scalar("pressure_Pa", f.pressure()),
            Field::Scalar("density_kg_m3", f.density()),
            Field::Scalar("viscosity_Pa_s", &eta),
            Field::Scalar("shear_rate_1_s", &gdot),
            Field::Label("droplet", &drops.label),
            Field::Label("static", &held),
        ],
    )?;
    Ok(())
}
