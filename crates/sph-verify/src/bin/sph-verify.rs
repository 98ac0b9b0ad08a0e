//! The verification runner:
//! `sph-verify [stress] [CASE...] [--resolution N] [--steps N] [--implicit-viscosity] [--eta-ratio R]
//! [--quick] [--json | --markdown] [--list]`,
//! the run-time-against-error runner:
//! `sph-verify pareto [CASE...] [--quick] [--out DIR] [--json] [--from-csv FILE]`,
//! and the throughput bench:
//! `sph-verify throughput [--precision f32|f64] [--h-ratio R] [--threads 1,2] [--spacing D] [--steps N] [--repeat K] [--json]`.

use std::process::ExitCode;

/// `println!` that ends the process when standard output is closed (the runner piped into
/// `head`) instead of panicking: exit status 141, as a process stopped by `SIGPIPE`, so that a
/// truncated run does not read as a passed one; 1 for any other write error.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout().lock(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(141);
            }
            eprintln!("error: cannot write the output: {e}");
            std::process::exit(1);
        }
    }};
}

use clap::Parser;
use sph_verify::throughput::{Precision, ThroughputOptions, throughput};
use sph_verify::{Case, CaseResult, RunOptions, registry, run_case, stress_registry};

/// Runs the reference cases of physics.md §B (or, after the word `stress`, the stress tests of
/// §C) and prints each metric's error against its reference and tolerance. Exits with status 1
/// if any metric fails, 2 on a usage error.
#[derive(Parser, Debug)]
#[command(name = "sph-verify", version, about)]
#[allow(clippy::struct_excessive_bools)] // independent command-line switches
struct Cli {
    /// Cases to run (all when none is given); see --list. A first word `stress` selects the
    /// stress suite (`sph-verify stress [NAME...]`, `sph-verify stress --list`).
    cases: Vec<String>,
    /// Resolution of each case (particles along its reference length; cases document it).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    resolution: Option<u32>,
    /// Steps of the long-run stress tests (default 1e5; `--steps 1000000` for 1e6).
    #[arg(long, value_parser = clap::value_parser!(u64).range(400..=100_000_000))]
    steps: Option<u64>,
    /// Solves the viscous term implicitly (backward Euler, BiCGSTAB) in `poiseuille`,
    /// `bingham-poiseuille` and `viscous-stiffness`: dt is then acoustic.
    #[arg(long)]
    implicit_viscosity: bool,
    /// eta0 / eta_B of the Cross regularisation in `bingham-poiseuille` (default 100).
    #[arg(long, value_parser = parse_ratio)]
    eta_ratio: Option<f64>,
    /// Runs every case at its quick (test-tier) resolution instead of its default.
    #[arg(long, conflicts_with = "resolution")]
    quick: bool,
    /// One JSON object per result line instead of a table.
    #[arg(long, conflicts_with = "markdown")]
    json: bool,
    /// A Markdown table (the format of docs/verification.md).
    #[arg(long)]
    markdown: bool,
    /// Lists the cases and exits.
    #[arg(long)]
    list: bool,
}

/// The throughput bench of the peers' 3D dam break (shared/peers/README.md): fluid
/// particle-steps and neighbor-pair evaluations per second, memory per particle, time per
/// stage, for each thread count, and the speed-up over the first.
#[derive(Parser, Debug)]
#[command(name = "sph-verify throughput")]
struct ThroughputCli {
    /// Precision.
    #[arg(long, value_enum, default_value_t = PrecisionArg::F32)]
    precision: PrecisionArg,
    /// h/d (1.15 the paper's; 1.3 comparable to the DualSPHysics row).
    #[arg(long, default_value_t = 1.15)]
    h_ratio: f64,
    /// Thread counts to run, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2])]
    threads: Vec<usize>,
    /// Particle spacing, m (0.025: 64,000 fluid particles; 0.01: 1e6).
    #[arg(long, default_value_t = 0.025)]
    spacing: f64,
    /// Timed steps (after 20 warm-up steps).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    steps: u64,
    /// One JSON object per run instead of a table.
    #[arg(long)]
    json: bool,
    /// Reorder the fluid into cell order every N steps (0: never).
    #[arg(long, default_value_t = 0)]
    sort_every: u32,
    /// Verlet skin of the neighbor lists, in h (default: the library's 0.2; 0: a cell query
    /// every step).
    #[arg(long)]
    skin: Option<f64>,
    /// Rounds: each runs every thread count once, in order, and the summary gives each
    /// count's best and median rate and the speed-ups between them (the best is the least
    /// disturbed by other load on a shared machine). Memory figures after a process's first
    /// run are not that run's own.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeat: u32,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum PrecisionArg {
    F32,
    F64,
}

/// Run time against error (physics.md §B cases `poiseuille`, `taylor-green`,
/// `bingham-poiseuille`, `dam-break`): three resolutions each under the baseline scheme (f64,
/// Wendland C4, h/d = 1.15, periodic density correction, explicit viscosity) and each single
/// change of it; writes `pareto.csv` and `pareto-<case>.png` with the Pareto front marked.
#[derive(Parser, Debug)]
#[command(name = "sph-verify pareto")]
struct ParetoCli {
    /// Cases to run (all four when none is given).
    cases: Vec<String>,
    /// Smaller resolutions (seconds instead of minutes), for a smoke run.
    #[arg(long)]
    quick: bool,
    /// Folder the CSV and PNGs are written to (created if missing).
    #[arg(long, default_value = "target/pareto")]
    out: std::path::PathBuf,
    /// One JSON object per run on standard output instead of a table.
    #[arg(long)]
    json: bool,
    /// Re-plots an earlier run's CSV (fronts recomputed) instead of running anything.
    #[arg(long, conflicts_with_all = ["cases", "quick"])]
    from_csv: Option<std::path::PathBuf>,
}

fn pareto_main(args: &[String]) -> ExitCode {
    use sph_verify::pareto::{ParetoCase, from_csv, mark_fronts, run_case};
    let cli =
        ParetoCli::parse_from(std::iter::once("sph-verify pareto".to_owned()).chain(args.iter().cloned()));
    if let Some(path) = &cli.from_csv {
        let points = std::fs::read_to_string(path)
            .map_err(|e| e.to_string())
            .and_then(|text| from_csv(&text).map_err(|e| e.to_string()));
        let mut points = match points {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: reading {}: {e}", path.display());
                return ExitCode::from(2);
            }
        };
        mark_fronts(&mut points);
        return write_pareto(&cli.out, &points, false);
    }
    let mut cases = Vec::new();
    for name in &cli.cases {
        let Some(c) = ParetoCase::from_name(name) else {
            let known: Vec<_> = ParetoCase::ALL.iter().map(|c| c.name()).collect();
            eprintln!("error: unknown case '{name}'; known cases: {}", known.join(", "));
            return ExitCode::from(2);
        };
        cases.push(c);
    }
    if cases.is_empty() {
        cases.extend(ParetoCase::ALL);
    }
    if !cli.json {
        out!(
            "{:<20} {:<36} {:>5} {:>9} {:>9} {:>9} {:>10}",
            "case",
            "scheme",
            "res",
            "particles",
            "steps",
            "wall_s",
            "error"
        );
    }
    let mut points = Vec::new();
    for case in cases {
        let mut done = run_case(case, cli.quick, |p| {
            if !cli.json {
                out!(
                    "{:<20} {:<36} {:>5} {:>9} {:>9} {:>9.3} {:>10.3e}{}",
                    p.case.name(),
                    p.scheme,
                    p.resolution,
                    p.particles,
                    p.steps,
                    p.wall_s,
                    p.error,
                    p.failure.as_ref().map(|f| format!("  ({f})")).unwrap_or_default()
                );
            }
        });
        if cli.json {
            for p in &done {
                match serde_json::to_string(p) {
                    Ok(line) => out!("{line}"),
                    Err(e) => eprintln!("error: {e}"),
                }
            }
        }
        points.append(&mut done);
    }
    write_pareto(&cli.out, &points, !cli.json)
}

/// Writes the runner's CSV and plots into `out` and lists them (with `front`, the Pareto front
/// first); reports a failure on standard error.
fn write_pareto(out: &std::path::Path, points: &[sph_verify::pareto::ParetoPoint], front: bool) -> ExitCode {
    match sph_verify::pareto::write_outputs(out, points) {
        Ok(paths) => {
            if front {
                out!("Pareto front (per case):");
                for p in points.iter().filter(|p| p.pareto) {
                    out!(
                        "  {:<20} {:<36} res {:>3}: {:.3} s, error {:.3e}",
                        p.case.name(),
                        p.scheme,
                        p.resolution,
                        p.wall_s,
                        p.error
                    );
                }
            }
            for path in paths {
                out!("wrote {}", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: writing the outputs into {}: {e}", out.display());
            ExitCode::FAILURE
        }
    }
}

/// An eta0/eta_B ratio: a finite number in [2, 1e7].
fn parse_ratio(s: &str) -> Result<f64, String> {
    let r: f64 = s.parse().map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if r.is_finite() && (2.0..=1e7).contains(&r) { Ok(r) } else { Err(format!("{r} is outside [2, 1e7]")) }
}

fn throughput_main(args: &[String]) -> ExitCode {
    let cli = ThroughputCli::parse_from(
        std::iter::once("sph-verify throughput".to_owned()).chain(args.iter().cloned()),
    );
    let precision = match cli.precision {
        PrecisionArg::F32 => Precision::F32,
        PrecisionArg::F64 => Precision::F64,
    };
    let mut rates: Vec<Vec<f64>> = vec![Vec::new(); cli.threads.len()];
    let mut pair_rates: Vec<Vec<f64>> = vec![Vec::new(); cli.threads.len()];
    for round in 1..=cli.repeat {
        let mut first: Option<f64> = None;
        for (k, &threads) in cli.threads.iter().enumerate() {
            let options = ThroughputOptions {
                precision,
                h_ratio: cli.h_ratio,
                spacing: cli.spacing,
                threads,
                steps: cli.steps,
                sort_every: cli.sort_every,
                skin_over_h: cli.skin,
                ..ThroughputOptions::default()
            };
            let r = match throughput(&options) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: throughput run ({threads} threads): {e}");
                    return ExitCode::from(1);
                }
            };
            rates[k].push(r.particle_steps_per_s);
            pair_rates[k].push(r.pair_evals_per_s);
            let speedup = first.map(|f| r.particle_steps_per_s / f);
            first.get_or_insert(r.particle_steps_per_s);
            if let Err(e) = print_run(&r, speedup, cli.threads[0], round, &cli) {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    }
    if cli.repeat > 1 {
        print_summary(&cli, &rates, &pair_rates);
    }
    ExitCode::SUCCESS
}

/// Prints one throughput run: a JSON line (with `speedup_vs_<n>_threads` over the round's
/// first run and, with `--repeat`, `round`) or two table lines.
fn print_run(
    r: &sph_verify::throughput::ThroughputResult,
    speedup: Option<f64>,
    first_threads: usize,
    round: u32,
    cli: &ThroughputCli,
) -> Result<(), String> {
    if cli.json {
        let mut v = serde_json::to_value(r).map_err(|e| format!("cannot serialise the result: {e}"))?;
        if let Some(map) = v.as_object_mut() {
            if let Some(s) = speedup {
                map.insert(format!("speedup_vs_{first_threads}_threads"), s.into());
            }
            if cli.repeat > 1 {
                map.insert("round".to_owned(), round.into());
            }
        }
        out!("{v}");
    } else {
        out!(
            "{}{:?} h/d {} threads {}: {} fluid + {} wall particles, {} steps in {:.2} s: {:.3e} particle-steps/s, {:.3e} pair evaluations/s, {:.1} neighbours, {:.0} B/particle (peak {:.0} MiB){}",
            if cli.repeat > 1 { format!("round {round}: ") } else { String::new() },
            r.precision,
            r.h_ratio,
            r.threads,
            r.fluid_particles,
            r.wall_particles,
            r.steps,
            r.wall_s,
            r.particle_steps_per_s,
            r.pair_evals_per_s,
            r.neighbours_per_fluid,
            r.bytes_per_particle,
            r.peak_rss_mib,
            speedup.map_or(String::new(), |s| format!(", speed-up {s:.2}"))
        );
        let st = &r.stages;
        out!(
            "  stages: neighbors {:.2} s ({} list builds {:.2} s), density {:.2} s, walls {:.2} s, forces {:.2} s, other {:.2} s",
            st.neighbors_s,
            r.list_builds,
            st.list_builds_s,
            st.density_s,
            st.walls_s,
            st.forces_s,
            st.other_s
        );
    }
    Ok(())
}

/// The median of `v` (the mean of the middle two for an even count; NaN when empty).
fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Prints, per thread count, the best and median particle-step and pair-evaluation rates
/// over the rounds, and the speed-ups of the best over the first count's best and of the
/// median over its median (a JSON line with `"summary": true` under `--json`).
fn print_summary(cli: &ThroughputCli, rates: &[Vec<f64>], pair_rates: &[Vec<f64>]) {
    let best = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let (b0, m0) = (best(&rates[0]), median(&rates[0]));
    for (k, &threads) in cli.threads.iter().enumerate() {
        let (b, m) = (best(&rates[k]), median(&rates[k]));
        let (pb, pm) = (best(&pair_rates[k]), median(&pair_rates[k]));
        if cli.json {
            out!(
                "{}",
                serde_json::json!({
                    "summary": true,
                    "threads": threads,
                    "rounds": cli.repeat,
                    "best_particle_steps_per_s": b,
                    "median_particle_steps_per_s": m,
                    "best_pair_evals_per_s": pb,
                    "median_pair_evals_per_s": pm,
                    "best_speedup": b / b0,
                    "median_speedup": m / m0,
                })
            );
        } else {
            out!(
                "summary, {threads} threads over {} rounds: best {b:.3e} / median {m:.3e} particle-steps/s, best {pb:.3e} / median {pm:.3e} pair evaluations/s, speed-up of the best {:.2}, of the median {:.2}",
                cli.repeat,
                b / b0,
                m / m0
            );
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().is_some_and(|a| a == "throughput") {
        return throughput_main(&args[1..]);
    }
    if args.first().is_some_and(|a| a == "pareto") {
        return pareto_main(&args[1..]);
    }
    let cli = Cli::parse();
    let (suite, names): (&[Case], &[String]) = match cli.cases.split_first() {
        Some((first, rest)) if first == "stress" => (stress_registry(), rest),
        _ => (registry(), &cli.cases),
    };
    if cli.list {
        for c in suite {
            out!("{:<22} {}", c.name, c.description);
        }
        return ExitCode::SUCCESS;
    }
    let mut selected = Vec::new();
    for name in names {
        let Some(c) = suite.iter().find(|c| c.name == name) else {
            let known: Vec<_> = suite.iter().map(|c| c.name).collect();
            eprintln!("error: unknown case '{name}'; known cases: {}", known.join(", "));
            return ExitCode::from(2);
        };
        selected.push(c);
    }
    if selected.is_empty() {
        selected.extend(suite);
    }
    let format = if cli.json {
        Format::Json
    } else if cli.markdown {
        Format::Markdown
    } else {
        Format::Table
    };
    let mut failed = 0;
    let mut total = 0;
    match format {
        Format::Table => out!(
            "{:<22} {:<42} {:>12} {:>10} {:>6} {:>9} {:>6} {:>8}",
            "case",
            "metric",
            "value",
            "tolerance",
            "pass",
            "particles",
            "steps",
            "wall_s"
        ),
        Format::Markdown => {
            out!("| case | metric | value | tolerance | pass | particles | steps | wall s |");
            out!("|---|---|---:|---:|---|---:|---:|---:|");
        }
        Format::Json => {}
    }
    for case in selected {
        let resolution = if cli.quick { case.quick } else { cli.resolution.map(|r| r as usize) };
        let options = RunOptions {
            resolution,
            steps: cli.steps,
            implicit_viscosity: cli.implicit_viscosity,
            eta_ratio: cli.eta_ratio,
        };
        for r in run_case(case, &options) {
            total += 1;
            failed += usize::from(!r.passed);
            print_result(&r, format);
        }
    }
    match format {
        Format::Table => out!("{} passed, {} failed", total - failed, failed),
        Format::Markdown => out!("\n{} passed, {} failed.", total - failed, failed),
        Format::Json => {}
    }
    if failed == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

#[derive(Clone, Copy)]
enum Format {
    Table,
    Json,
    Markdown,
}

/// The value and tolerance columns of a result line: a reported row (no bound, with a
/// measured figure) shows that figure and `reported`; any other row its error and tolerance.
fn columns(r: &CaseResult) -> (f64, String) {
    match r.measured {
        Some(m) if r.tolerance.is_infinite() => (m, "reported".to_string()),
        _ => (r.value, format!("{:.1e}", r.tolerance)),
    }
}

fn print_result(r: &CaseResult, format: Format) {
    let (value, tolerance) = columns(r);
    match format {
        Format::Json => match serde_json::to_string(r) {
            Ok(line) => out!("{line}"),
            Err(e) => eprintln!("error: cannot serialise result of {}: {e}", r.case),
        },
        Format::Markdown => out!(
            "| {} | {} | {:.3e} | {} | {} | {} | {} | {:.2} |",
            r.case,
            r.metric,
            value,
            tolerance,
            if r.passed { "ok" } else { "**FAIL**" },
            r.particles,
            r.steps,
            r.wall_s
        ),
        Format::Table => out!(
            "{:<22} {:<42} {:>12.3e} {:>10} {:>6} {:>9} {:>6} {:>8.3}",
            r.case,
            r.metric,
            value,
            tolerance,
            if r.passed { "ok" } else { "FAIL" },
            r.particles,
            r.steps,
            r.wall_s
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::{columns, median};
    use sph_verify::CaseResult;

    #[test]
    fn a_reported_row_shows_its_measured_figure_and_a_bounded_row_its_error() {
        let mut reported = CaseResult::new("c", "x_reported", 0.0, f64::INFINITY);
        reported.measured = Some(-0.25);
        assert_eq!(columns(&reported), (-0.25, "reported".to_string()));
        let mut bounded = CaseResult::new("c", "y", 0.03, 0.02);
        bounded.measured = Some(0.97);
        assert_eq!(columns(&bounded), (0.03, "2.0e-2".to_string()));
        // A reported row without a figure keeps its value and infinite tolerance.
        let bare = CaseResult::new("c", "z_reported", 0.0, f64::INFINITY);
        assert_eq!(columns(&bare), (0.0, "inf".to_string()));
    }

    #[test]
    fn median_of_odd_even_and_empty_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }
}
