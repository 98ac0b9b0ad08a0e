//! The paper's appendix case: silicone oil (fs = 0) or an oil-bead suspension (fs = 0.45,
//! Bingham tau_B = 2.3 Pa) draining from a conical funnel with an 8 mm outlet, and where the
//! outflowing column breaks (Natsui et al. 2020, physics.md §A.8).
//!
//! ```sh
//! cargo run --release --example funnel                        # fs = 0, reduced (d = 2 mm, 0.5 s)
//! cargo run --release --example funnel -- --fs 0.45           # the Bingham suspension
//! cargo run --release --example funnel -- --sigma-sweep       # sigma = 0, 0.021, 0.042, 0.084 N/m
//! ```
//!
//! Writes `column.csv` (attached column length, broken-off drops, break height, volumes over
//! time), `column.png` and `summary.json` under the output folder (one sub-folder per sigma in
//! a sweep).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use sph_examples::funnel::{ColumnState, FunnelConfig, run_funnel};

/// Liquid draining from a conical funnel.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Solid fraction of beads: 0 (Newtonian oil) or 0.45 (Bingham, tau_B = 2.3 Pa).
    #[arg(long, default_value_t = 0.0)]
    fs: f64,
    /// Surface tension, N/m.
    #[arg(long, default_value_t = 0.021)]
    sigma: f64,
    /// Run sigma = 0, 0.021, 0.042 and 0.084 N/m (the paper's sensitivity runs).
    #[arg(long)]
    sigma_sweep: bool,
    /// Particle spacing d, m.
    #[arg(long)]
    spacing: Option<f64>,
    /// Liquid fill height above the outlet, m (at most 0.075).
    #[arg(long)]
    fill_height: Option<f64>,
    /// Simulated time, s.
    #[arg(long)]
    end_time: Option<f64>,
    /// Oil/glass contact angle, degrees.
    #[arg(long)]
    contact_angle: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "funnel_output")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let mut base = FunnelConfig { solid_fraction: args.fs, sigma: args.sigma, ..FunnelConfig::default() };
    if let Some(v) = args.spacing {
        base.spacing = v;
    }
    if let Some(v) = args.fill_height {
        base.fill_height = v;
    }
    if let Some(v) = args.end_time {
        base.end_time = v;
    }
    if let Some(v) = args.contact_angle {
        base.contact_angle = v;
    }
    let sigmas = if args.sigma_sweep { vec![0.0, 0.021, 0.042, 0.084] } else { vec![args.sigma] };
    let mut failed = false;
    for sigma in sigmas {
        let out = if args.sigma_sweep { args.out.join(format!("sigma_{sigma}")) } else { args.out.clone() };
        let cfg = FunnelConfig { sigma, out: out.clone(), ..base.clone() };
        println!("fs = {}, sigma = {sigma} N/m: writing to {}", cfg.solid_fraction, out.display());
        let report = |c: &ColumnState| {
            let state =
                c.break_z.map_or_else(|| "continuous".to_string(), |z| format!("broken at z = {z:.4} m"));
            println!(
                "  t = {:.3} s  column {:.4} m  drops {}  {state}  in funnel {:.3e} m^3  drained {:.3e} m^3",
                c.time, c.attached_length, c.drops, c.funnel_volume, c.drained_volume
            );
        };
        match run_funnel(&cfg, report) {
            Ok(s) => {
                let first = s.first_break.map_or_else(|| "never".to_string(), |t| format!("at t = {t:.3} s"));
                println!(
                    "  {} fluid and {} wall particles, {} steps in {:.0} s; the column first broke {first}; state hash {:016x}",
                    s.particles.0, s.particles.1, s.steps, s.wall_s, s.state_hash
                );
            }
            Err(e) => {
                eprintln!("fs = {}, sigma = {sigma} N/m failed: {e}", cfg.solid_fraction);
                failed = true;
            }
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}
