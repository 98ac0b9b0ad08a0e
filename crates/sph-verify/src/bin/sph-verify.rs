//! The verification runner: `sph-verify [CASE...] [--resolution N] [--json] [--list]`.

use std::process::ExitCode;

use clap::Parser;
use sph_verify::{CaseResult, RunOptions, find, registry, run_case};

/// Runs the reference cases of physics.md §B and prints each metric's error against its
/// reference and tolerance. Exits with status 1 if any metric fails, 2 on a usage error.
#[derive(Parser, Debug)]
#[command(name = "sph-verify", version, about)]
struct Cli {
    /// Cases to run (all when none is given); see --list.
    cases: Vec<String>,
    /// Resolution of each case (particles along its reference length; cases document it).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    resolution: Option<u32>,
    /// One JSON object per result line instead of a table.
    #[arg(long)]
    json: bool,
    /// Lists the cases and exits.
    #[arg(long)]
    list: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.list {
        for c in registry() {
            println!("{:<22} {}", c.name, c.description);
        }
        return ExitCode::SUCCESS;
    }
    let mut selected = Vec::new();
    for name in &cli.cases {
        let Some(c) = find(name) else {
            let names: Vec<_> = registry().iter().map(|c| c.name).collect();
            eprintln!("error: unknown case '{name}'; known cases: {}", names.join(", "));
            return ExitCode::from(2);
        };
        selected.push(c);
    }
    if selected.is_empty() {
        selected.extend(registry());
    }
    let options = RunOptions { resolution: cli.resolution.map(|r| r as usize) };
    let mut failed = 0;
    let mut total = 0;
    if !cli.json {
        println!(
            "{:<22} {:<38} {:>12} {:>10} {:>6} {:>9} {:>6} {:>8}",
            "case", "metric", "value", "tolerance", "pass", "particles", "steps", "wall_s"
        );
    }
    for case in selected {
        for r in run_case(case, &options) {
            total += 1;
            failed += usize::from(!r.passed);
            print_result(&r, cli.json);
        }
    }
    if !cli.json {
        println!("{} passed, {} failed", total - failed, failed);
    }
    if failed == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

fn print_result(r: &CaseResult, json: bool) {
    if json {
        match serde_json::to_string(r) {
            Ok(line) => println!("{line}"),
            Err(e) => eprintln!("error: cannot serialise result of {}: {e}", r.case),
        }
    } else {
        println!(
            "{:<22} {:<38} {:>12.3e} {:>10.1e} {:>6} {:>9} {:>6} {:>8.3}",
            r.case,
            r.metric,
            r.value,
            r.tolerance,
            if r.passed { "ok" } else { "FAIL" },
            r.particles,
            r.steps,
            r.wall_s
        );
    }
}
