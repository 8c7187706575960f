//! `icada`: build, inspect, solve and validate flexible multibody models.

use anyhow::Context;
use clap::{Parser, Subcommand};
use icada::{run_dynamic, run_static, validate};
use icada_preprocessor::structural::Overrides;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "icada",
    version,
    about = "I-CAD-A preprocessor and implicit multibody solver (ANCF, FFR, rigid)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve the static equilibrium of a model file and report its probes.
    Static {
        /// Model file (TOML).
        model: PathBuf,
        /// Print one JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Integrate a model in time (implicit HHT-α) and report its probes.
    Run {
        /// Model file (TOML) with a [dynamics] table, or give --t-end and --dt.
        model: PathBuf,
        /// End time (s), overriding the model's.
        #[arg(long, allow_negative_numbers = true)]
        t_end: Option<f64>,
        /// Time step (s), overriding the model's.
        #[arg(long, allow_negative_numbers = true)]
        dt: Option<f64>,
        /// Print one JSON summary on stdout.
        #[arg(long)]
        json: bool,
        /// Write the sampled history (t, kinetic energy, probe positions) as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write results as MCAP (probes, energies, constraint residuals, solver statistics, body poses).
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
    },
    /// Run validation cases against the thesis and analytic solutions.
    Validate {
        /// Case names (all when none): slender-cantilever, thick-cantilever, curved-cantilever, beam3d-cantilever, beam3d-gravity.
        cases: Vec<String>,
        /// Print one JSON document on stdout.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Static { model, json } => {
            let (built, solution) = run_static::solve_file(&model, &Overrides::default())?;
            let report = run_static::report(&built, &solution);
            if json {
                print_json(&report)?;
            } else {
                println!(
                    "{}: converged in {} load step(s), {} Newton iterations ({} coordinates, {} free, {} elements)",
                    report.model, report.load_steps, report.iterations, report.coordinates, report.free_coordinates, report.elements
                );
                for p in &report.probes {
                    println!(
                        "  probe {:<12} position {:?}  displacement {:?}",
                        p.name,
                        fmt(&p.position),
                        fmt(&p.displacement)
                    );
                }
            }
        }
        Command::Run {
            model,
            t_end,
            dt,
            json,
            csv,
            output,
        } => {
            let (built, settings, solution, wall) = run_dynamic::run_file(
                &model,
                &Overrides::default(),
                &run_dynamic::RunOptions {
                    t_end,
                    dt,
                    ..Default::default()
                },
            )?;
            if let Some(path) = csv {
                std::fs::write(&path, run_dynamic::csv(&built, &solution))
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            if let Some(path) = &output {
                run_dynamic::write_mcap(path, &built, &settings, &solution)?;
            }
            let report = run_dynamic::report(&built, &settings, &solution, wall);
            if json {
                print_json(&report)?;
            } else {
                println!(
                    "{}: {} steps to t = {} s, {} Newton iterations, {} Jacobians, {:.3} s",
                    report.model,
                    report.steps,
                    report.t_end,
                    report.newton_iterations,
                    report.jacobian_evaluations,
                    report.wall_time_s
                );
                for p in &report.final_probes {
                    println!(
                        "  probe {:<12} final position {:?}",
                        p.name,
                        fmt(&p.position)
                    );
                }
            }
        }
        Command::Validate { cases, json } => {
            let report = validate::validate(&cases)?;
            if json {
                print_json(&report)?;
            } else {
                for case in &report.cases {
                    println!(
                        "{} — {} ({}) — {}",
                        case.case, case.quantity, case.unit, case.sample
                    );
                    for r in &case.results {
                        let value = r.value.map_or("—".to_string(), |v| format!("{v:.9}"));
                        let reference = r
                            .reference
                            .map_or("held out".to_string(), |v| format!("{v:.9}"));
                        let extra = match (&r.error, r.relative_error) {
                            (Some(e), _) => format!("  error: {e}"),
                            (None, Some(rel)) => format!("  rel.err {rel:.1e}"),
                            _ => String::new(),
                        };
                        println!(
                            "  {:<6} {:<22} {:<7} {:>7}  {:<8} {:>14}  ref {:>14}  [{}]{}",
                            r.formulation.as_deref().unwrap_or("-"),
                            r.element,
                            r.plane.as_deref().unwrap_or("-"),
                            r.mesh
                                .clone()
                                .or(r.elements.map(|n| format!("{n} el")))
                                .unwrap_or_default(),
                            r.quantity.as_deref().unwrap_or(""),
                            value,
                            reference,
                            r.source,
                            extra
                        );
                    }
                }
            }
        }
    }
    Ok(())
}

/// Prints one JSON document on stdout.
fn print_json(report: &impl serde::Serialize) -> anyhow::Result<()> {
    println!(
        "{}",
        serde_json::to_string_pretty(report).context("serializing report")?
    );
    Ok(())
}

fn fmt(v: &[f64]) -> Vec<String> {
    v.iter().map(|x| format!("{x:.9e}")).collect()
}
