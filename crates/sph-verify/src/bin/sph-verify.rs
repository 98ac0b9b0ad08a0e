//! The verification runner:
//! `sph-verify [stress] [CASE...] [--resolution N] [--steps N] [--quick] [--json | --markdown] [--list]`.

use std::process::ExitCode;

use clap::Parser;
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (suite, names): (&[Case], &[String]) = match cli.cases.split_first() {
        Some((first, rest)) if first == "stress" => (stress_registry(), rest),
        _ => (registry(), &cli.cases),
    };
    if cli.list {
        for c in suite {
            println!("{:<22} {}", c.name, c.description);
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
        Format::Table => println!(
            "{:<22} {:<42} {:>12} {:>10} {:>6} {:>9} {:>6} {:>8}",
            "case", "metric", "value", "tolerance", "pass", "particles", "steps", "wall_s"
        ),
        Format::Markdown => {
            println!("| case | metric | value | tolerance | pass | particles | steps | wall s |");
            println!("|---|---|---:|---:|---|---:|---:|---:|");
        }
        Format::Json => {}
    }
    for case in selected {
        let resolution = if cli.quick { case.quick } else { cli.resolution.map(|r| r as usize) };
        let options = RunOptions { resolution, steps: cli.steps };
        for r in run_case(case, &options) {
            total += 1;
            failed += usize::from(!r.passed);
            print_result(&r, format);
        }
    }
    match format {
        Format::Table => println!("{} passed, {} failed", total - failed, failed),
        Format::Markdown => println!("\n{} passed, {} failed.", total - failed, failed),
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

fn print_result(r: &CaseResult, format: Format) {
    match format {
        Format::Json => match serde_json::to_string(r) {
            Ok(line) => println!("{line}"),
            Err(e) => eprintln!("error: cannot serialise result of {}: {e}", r.case),
        },
        Format::Markdown => println!(
            "| {} | {} | {:.3e} | {:.1e} | {} | {} | {} | {:.2} |",
            r.case,
            r.metric,
            r.value,
            r.tolerance,
            if r.passed { "ok" } else { "**FAIL**" },
            r.particles,
            r.steps,
            r.wall_s
        ),
        Format::Table => println!(
            "{:<22} {:<42} {:>12.3e} {:>10.1e} {:>6} {:>9} {:>6} {:>8.3}",
            r.case,
            r.metric,
            r.value,
            r.tolerance,
            if r.passed { "ok" } else { "FAIL" },
            r.particles,
            r.steps,
            r.wall_s
        ),
    }
}
