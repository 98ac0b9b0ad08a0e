//! The main job: slag trickling through a packed coke bed (Natsui et al. 2020), reduced.
//!
//! `cargo run --release --example coke_bed` runs the default reduced case (0.06 m box, d = 2 mm,
//! 60 pieces of 12 mm, tau_B = 2 Pa, 0.3 s) and writes VTU files (fluid frames and the bed),
//! CSV tables (holdup over time, vertical profiles, droplet histogram) and summary.json under
//! the output folder it names. `--help` lists the flags; `--sweep` runs tau_B = 0, 0.2, 2 and
//! 20 Pa; `--preset paper` prints the paper case's estimated cost (and runs it with `--yes`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use sph_examples::coke_bed::{Config, Progress, Summary, run};

/// Slag trickle flow through a packed coke bed.
// Command-line switches are naturally bools.
#[allow(clippy::struct_excessive_bools)]
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Bingham yield stress tau_B, Pa.
    #[arg(long, default_value_t = 2.0)]
    tau_b: f64,
    /// Run the paper's sweep tau_B = 0, 0.2, 2, 20 Pa (one sub-folder each).
    #[arg(long)]
    sweep: bool,
    /// Run a sweep over these tau_B values instead, Pa (comma-separated, e.g. `0,20`).
    #[arg(long, value_delimiter = ',')]
    taus: Option<Vec<f64>>,
    /// Particle spacing d, m.
    #[arg(long)]
    spacing: Option<f64>,
    /// Box side, m.
    #[arg(long)]
    box_size: Option<f64>,
    /// Simulated time, s.
    #[arg(long)]
    end_time: Option<f64>,
    /// Fraction of the smallest stability limit used as dt, (0, 1].
    #[arg(long)]
    dt_safety: Option<f64>,
    /// Steps between MLS re-initialisations of the density.
    #[arg(long)]
    reinit_every: Option<u32>,
    /// Also re-initialise the density next to walls.
    #[arg(long)]
    reinit_near_walls: bool,
    /// Sound speed, m/s.
    #[arg(long)]
    sound_speed: Option<f64>,
    /// Surface tension, N/m.
    #[arg(long)]
    sigma: Option<f64>,
    /// Slag/coke contact angle, degrees.
    #[arg(long)]
    contact_angle: Option<f64>,
    /// Seed of the bed.
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "coke_bed_output")]
    out: PathBuf,
    /// `paper`: the paper's exact case (0.2 m box, d = 1 mm, 600 pieces, 2 s).
    #[arg(long)]
    preset: Option<String>,
    /// Start a preset whose estimated cost is printed first.
    #[arg(long)]
    yes: bool,
    /// Do not write fluid VTU frames.
    #[arg(long)]
    no_vtu: bool,
    /// Monaghan artificial viscosity alpha.
    #[arg(long)]
    artificial_viscosity: Option<f64>,
    /// Dynamic boundary particles for the coke (default: Adami walls).
    #[arg(long)]
    dynamic_coke: bool,
    /// Implicit (backward-Euler) viscosity: dt from the acoustic limit, not eta0's viscous one.
    #[arg(long)]
    implicit_viscosity: bool,
}

/// The configuration the flags ask for; `None` for an unknown preset.
fn config(args: &Args) -> Option<Config> {
    let mut base = match args.preset.as_deref() {
        None => Config::default(),
        Some("paper") => Config::paper(),
        Some(_) => return None,
    };
    if let Some(v) = args.spacing {
        base.spacing = v;
    }
    if let Some(v) = args.box_size {
        base.box_size = v;
    }
    if let Some(v) = args.end_time {
        base.end_time = v;
    }
    if let Some(v) = args.dt_safety {
        base.dt_safety = v;
    }
    base.reinit_near_walls = args.reinit_near_walls;
    if let Some(v) = args.reinit_every {
        base.reinit_every = v;
    }
    if let Some(v) = args.sound_speed {
        base.sound_speed = v;
    }
    if let Some(v) = args.sigma {
        base.sigma = v;
    }
    if let Some(v) = args.contact_angle {
        base.contact_angle = v;
    }
    if let Some(v) = args.seed {
        base.seed = v;
    }
    base.vtu = !args.no_vtu;
    base.dynamic_coke = args.dynamic_coke;
    base.implicit_viscosity = args.implicit_viscosity;
    if let Some(v) = args.artificial_viscosity {
        base.artificial_viscosity = v;
    }
    Some(base)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let Some(base) = config(&args) else {
        eprintln!("unknown preset {:?} (known: paper)", args.preset.unwrap_or_default());
        return ExitCode::from(2);
    };
    let taus: Vec<f64> = match (&args.taus, args.sweep) {
        (Some(t), _) => t.clone(),
        (None, true) => vec![0.0, 0.2, 2.0, 20.0],
        (None, false) => vec![args.tau_b],
    };
    let sweep = taus.len() > 1 || args.sweep;
    if let Some(bad) = taus.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        eprintln!("tau_B = {bad} Pa: a yield stress must be finite and >= 0");
        return ExitCode::from(2);
    }
    let (fluid, walls, steps) =
        Config { tau_b: taus.iter().copied().fold(0.0, f64::max), ..base.clone() }.estimate();
    println!(
        "estimated: {fluid:.2e} fluid and {walls:.2e} coke particles, {steps:.2e} steps per run, about {:.1e} particle-steps",
        fluid * steps * taus.len() as f64
    );
    if args.preset.is_some() && !args.yes {
        println!(
            "(at the ~3e5 fluid particle-steps/s of the default case on 2 cores: {:.0} h per run; pass --yes to start)",
            fluid * steps / 3e5 / 3600.0
        );
        return ExitCode::SUCCESS;
    }
    let mut runs = Vec::new();
    let mut failed = false;
    for tau in taus {
        let out = if sweep { args.out.join(format!("tau_{tau}")) } else { args.out.clone() };
        let cfg = Config { tau_b: tau, out: out.clone(), ..base.clone() };
        println!("tau_B = {tau} Pa: writing to {}", out.display());
        let report = |p: &Progress| {
            let rate = if p.wall > 0.0 { p.steps as f64 / p.wall } else { 0.0 };
            // No estimate before the first simulated time has passed.
            let eta = if p.time > 0.0 {
                format!("{:.0} s", (p.wall * (p.end_time - p.time) / p.time).max(0.0))
            } else {
                "-".to_owned()
            };
            println!(
                "  t = {:.3} / {:.3} s  steps {}  {:.0} steps/s  ETA {eta}  fluid {}  holdup {:.4}",
                p.time, p.end_time, p.steps, rate, p.fluid, p.holdup
            );
        };
        match run(&cfg, report) {
            Ok(s) => {
                println!(
                    "  bed: porosity {:.3}, height {:.4} m, pieces {:.4} m, sphericity {:.3}",
                    s.bed.porosity, s.bed.height, s.bed.equivalent_diameter, s.bed.sphericity
                );
                println!(
                    "  holdup total {:.4}, static {:.4}, dynamic {:.4}; drained {:.3e} of {:.3e} kg; {} droplets; {} steps in {:.0} s",
                    s.holdup.0,
                    s.holdup.1,
                    s.holdup.2,
                    s.mass_drained,
                    s.mass_initial,
                    s.droplets.len(),
                    s.steps,
                    s.wall_s
                );
                let (cp, hs) = s.ohgusu(&cfg);
                println!("  Ohgusu: Cp*_m = {cp:.1}, predicted static holdup {hs:.4}");
                println!("  state hash {:016x}; outputs: {}", s.state_hash, out.display());
                runs.push((tau, s));
            }
            Err(e) => {
                // The other runs of a sweep still go.
                eprintln!("tau_B = {tau} Pa failed: {e}");
                failed = true;
            }
        }
    }
    if runs.len() > 1 {
        if let Err(e) = sweep_table(&runs, &args.out) {
            eprintln!("sweep table: {e}");
            return ExitCode::FAILURE;
        }
    }
    if runs.len() > 1 && runs[0].0 == 0.0 {
        if let Err(e) = coincidences(&runs, &args.out, base.spacing) {
            eprintln!("coincidence: {e}");
            return ExitCode::FAILURE;
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

/// The sweep's holdup against tau_B: `sweep.csv` and `holdup_vs_tau.png` (tau_B = 0 is drawn at
/// 0.02 Pa on the log axis).
fn sweep_table(runs: &[(f64, Summary)], out: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    use sph_sim::post::plot::Chart;
    let rows: Vec<Vec<f64>> = runs
        .iter()
        .map(|(tau, s)| {
            vec![
                *tau,
                s.holdup.0,
                s.holdup.1,
                s.holdup.2,
                s.mass_drained,
                s.droplets.len() as f64,
                s.fig9_slope.unwrap_or(0.0),
            ]
        })
        .collect();
    sph_sim::post::output::write_csv(
        &out.join("sweep.csv"),
        &[
            "tau_b_pa",
            "holdup_total",
            "holdup_static",
            "holdup_dynamic",
            "drained_kg",
            "droplets",
            "fig9_slope_m",
        ],
        &rows,
    )?;
    let x = |tau: f64| if tau > 0.0 { tau } else { 0.02 };
    let series = |k: usize| rows.iter().map(|r| (x(r[0]), r[k])).collect::<Vec<_>>();
    Chart::new("Holdup against yield stress (tau_B = 0 at 0.02 Pa)", "tau_B (Pa)", "holdup (m^3 / m^3 bed)")
        .log_x()
        .line("total", &series(1))
        .line("static", &series(2))
        .line("dynamic", &series(3))
        .write_png(&out.join("holdup_vs_tau.png"), 900, 560)?;
    println!("sweep: {} and {}", out.join("sweep.csv").display(), out.join("holdup_vs_tau.png").display());
    Ok(())
}

/// Holdup-site coincidence of every run with the first (tau_B = 0) one, within r_c = h and
/// 2h (physics.md §A.7, the paper's Fig. 6), printed and written to `coincidence.csv`.
fn coincidences(
    runs: &[(f64, Summary)],
    out: &std::path::Path,
    d: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    use sph_sim::core::{D3, Periodicity};
    use sph_sim::post::coincidence;
    let (_, reference) = &runs[0];
    let ref_pos: Vec<_> = reference.held.iter().map(|h| h.0).collect();
    let ref_vol: f64 = reference.held.iter().map(|h| h.1).sum();
    let mut rows = Vec::new();
    for (tau, s) in &runs[1..] {
        let pos: Vec<_> = s.held.iter().map(|h| h.0).collect();
        let vol: Vec<f64> = s.held.iter().map(|h| h.1).collect();
        for radius in [1.15 * d, 2.3 * d] {
            if ref_vol > 0.0 {
                let c = coincidence::<D3<f64>>(&ref_pos, ref_vol, &pos, &vol, radius, &Periodicity::none())?;
                println!(
                    "tau_B = {tau} Pa vs 0: r_c = {radius:.4} m: at Newtonian sites {:.3}, elsewhere {:.3}",
                    c.site, c.off
                );
                rows.push(vec![*tau, radius, c.site, c.off]);
            } else {
                println!("tau_B = {tau} Pa vs 0: the Newtonian run holds no static liquid; no coincidence");
            }
        }
    }
    sph_sim::post::output::write_csv(
        &out.join("coincidence.csv"),
        &["tau_b_pa", "r_c_m", "f_site", "f_off"],
        &rows,
    )?;
    Ok(())
}
