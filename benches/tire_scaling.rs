//! Cost of the HMMWV-profile tire (`samples/cases/hmmwv_tire.toml`: Chrono's HMMWV ANCF
//! tire profile and layup, 200 kPa ramped over 1 ms, gravity, rim held) against its mesh,
//! and the runs of issue 17, each as a child `icada run --json` process. Not part of CI:
//!
//! `cargo bench --bench tire_scaling [-- [--large] [--settle] [--steps N] [--out DIR] [--baseline ICADA]]`
//!
//! Per mesh it prints the unknowns, time per step inside the integrator (the JSON's
//! `wall_time_s` over its steps), whole-process wall time, peak resident memory (the
//! report's `peak_memory_mb`) and the integrator's time split, then the log–log slope of time per
//! step against unknowns (least squares) and the ratio to Chrono's 1.4–1.6 s per step for
//! its 90 × 24 tire on this machine kind (issue 17). It writes `tire_scaling.csv` and the
//! plot `tire_scaling.png` under `--out` (default `target/bench`). `--large` adds 180 × 48;
//! `--baseline` runs each mesh with another `icada` binary too, paired with this one, and
//! prints the time and memory ratios (baseline / this). `--settle` adds issue 17's whole
//! runs: 2 ms of the tire and 0.1 s of the damped tire settling (`hmmwv_tire_settle.toml`).

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Chrono's per-step time for the 90 × 24 tire (midpoint of 1.4–1.6 s, issue 17).
const CHRONO_STEP_S: f64 = 1.5;

struct Row {
    mesh: [usize; 2],
    steps: usize,
    unknowns: usize,
    step_s: f64,
    process_s: f64,
    peak_mb: f64,
    profile: serde_json::Value,
}

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/cases/hmmwv_tire.toml")
}

/// The sample with another mesh, the crown probe at mid-width, absolute data paths.
fn variant(mesh: [usize; 2], dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(sample()).expect("the bundled tire sample");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared");
    let text = text
        .replace(
            "mesh = [90, 24]",
            &format!("mesh = [{}, {}]", mesh[0], mesh[1]),
        )
        .replace("node = [0, 12]", &format!("node = [0, {}]", mesh[1] / 2))
        .replace("../../../shared", &data.display().to_string());
    let path = dir.join(format!("tire_{}x{}.toml", mesh[0], mesh[1]));
    std::fs::write(&path, text).expect("writable bench directory");
    path
}

/// Runs `icada run MODEL --t-end T --json`: its report, wall time and peak RSS (MB, the
/// report's own `peak_memory_mb`).
fn run(icada: &Path, model: &Path, t_end: f64) -> (serde_json::Value, f64, f64) {
    let start = Instant::now();
    let out = std::process::Command::new(icada)
        .args(["run", &model.display().to_string(), "--json", "--t-end"])
        .arg(t_end.to_string())
        .output()
        .expect("the icada binary runs");
    let wall = start.elapsed().as_secs_f64();
    assert!(out.status.success(), "icada run {} failed", model.display());
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a JSON report");
    let peak = report["peak_memory_mb"].as_f64().unwrap_or(f64::NAN);
    (report, wall, peak)
}

fn unknowns(model: &Path) -> usize {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_icada"))
        .args(["inspect", &model.display().to_string(), "--json"])
        .output()
        .expect("icada inspect runs");
    let view: serde_json::Value = serde_json::from_slice(&out.stdout).expect("inspect JSON");
    view["coordinates"]["independent"].as_u64().unwrap_or(0) as usize
}

fn slope(rows: &[Row]) -> f64 {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((r.unknowns as f64).ln(), r.step_s.ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

fn plot(rows: &[Row], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    icada::contact_plot::font_ready();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let x: Vec<f64> = rows.iter().map(|r| r.unknowns as f64).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.step_s).collect();
    let (x0, x1) = (x[0] * 0.7, x[x.len() - 1] * 1.4);
    let (y0, y1) = (
        y.iter().cloned().fold(f64::INFINITY, f64::min) * 0.5,
        y.iter().cloned().fold(CHRONO_STEP_S, f64::max) * 2.0,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "HMMWV-profile tire: time per step (slope {:.2})",
                slope(rows)
            ),
            ("sans-serif", 24),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("unknowns")
        .y_desc("time per step (s)")
        .draw()?;
    let pts: Vec<(f64, f64)> = x.iter().cloned().zip(y.iter().cloned()).collect();
    chart
        .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))?
        .label("icada (in-process, 2 cores)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))?;
    for (r, &(px, py)) in rows.iter().zip(&pts) {
        chart.draw_series(std::iter::once(Text::new(
            format!("{}x{}", r.mesh[0], r.mesh[1]),
            (px * 1.05, py * 0.8),
            ("sans-serif", 16),
        )))?;
    }
    chart
        .draw_series(std::iter::once(Circle::new(
            (13_500.0, CHRONO_STEP_S),
            6,
            RED.filled(),
        )))?
        .label("Chrono ANCF 3423 tire, 90x24 (issue 17)")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.filled()));
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Issue 17's two whole runs of the 90 × 24 tire: 2 ms of `hmmwv_tire.toml` (fixed 0.1 ms
/// steps, goal ≤ 0.32 s) and 0.1 s of `hmmwv_tire_settle.toml` (Chrono's structural damping,
/// error-controlled steps; Chrono: 1,000 steps × 1.5 s), whole-process.
fn settle_runs(icada: &Path) {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/cases");
    for (file, t_end, chrono_s) in [
        ("hmmwv_tire.toml", 2e-3, 20.0 * CHRONO_STEP_S),
        ("hmmwv_tire_settle.toml", 0.1, 1000.0 * CHRONO_STEP_S),
    ] {
        let (report, process_s, peak_mb) = run(icada, &cases.join(file), t_end);
        let crown = report["final_probes"][0]["position"][2]
            .as_f64()
            .unwrap_or(f64::NAN);
        println!(
            "{file}, {t_end} s: {process_s:.2} s process, {} steps, {} Newton iterations, {} Jacobians, {peak_mb:.0} MB, crown z {crown:.9} m; Chrono {chrono_s:.0} s: {:.1}x less",
            report["steps"],
            report["newton_iterations"],
            report["jacobian_evaluations"],
            chrono_s / process_s
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let steps: usize = value("--steps").and_then(|s| s.parse().ok()).unwrap_or(5);
    let out = value("--out").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&out).expect("bench output directory");
    let mut meshes = vec![[12, 3], [24, 6], [45, 12], [90, 24]];
    if args.iter().any(|a| a == "--large") {
        meshes.push([180, 48]);
    }
    let h = 1e-4;
    let this = PathBuf::from(env!("CARGO_BIN_EXE_icada"));
    let baseline = value("--baseline").map(PathBuf::from);
    let mut rows = Vec::new();
    println!(
        "mesh     unknowns  steps  s/step   process s  peak MB  residual tangent factor solve (s)"
    );
    for mesh in meshes {
        let model = variant(mesh, &out);
        let (report, process_s, peak_mb) = run(&this, &model, steps as f64 * h);
        if let Some(base) = &baseline {
            let (b, b_process, b_peak) = run(base, &model, steps as f64 * h);
            let b_step = b["wall_time_s"].as_f64().unwrap_or(f64::NAN)
                / b["steps"].as_u64().unwrap_or(1).max(1) as f64;
            let step = report["wall_time_s"].as_f64().unwrap_or(f64::NAN)
                / report["steps"].as_u64().unwrap_or(1).max(1) as f64;
            println!(
                "  baseline {:>3}x{:<3}: {:.4} s/step, {:.2} s process, {:.0} MB; ratios step {:.2}, process {:.2}, memory {:.2}",
                mesh[0],
                mesh[1],
                b_step,
                b_process,
                b_peak,
                b_step / step,
                b_process / process_s,
                b_peak / peak_mb
            );
        }
        let done = report["steps"].as_u64().unwrap_or(1).max(1) as usize;
        let row = Row {
            mesh,
            steps: done,
            unknowns: unknowns(&model),
            step_s: report["wall_time_s"].as_f64().unwrap_or(f64::NAN) / done as f64,
            process_s,
            peak_mb,
            profile: report["profile"].clone(),
        };
        let p = &row.profile;
        println!(
            "{:>3}x{:<3} {:>9} {:>6} {:>8.4} {:>10.2} {:>8.0}  {:.3} {:.3} {:.3} {:.3}",
            mesh[0],
            mesh[1],
            row.unknowns,
            row.steps,
            row.step_s,
            row.process_s,
            row.peak_mb,
            p["residual_s"].as_f64().unwrap_or(0.0),
            p["tangent_s"].as_f64().unwrap_or(0.0),
            p["factor_s"].as_f64().unwrap_or(0.0),
            p["solve_s"].as_f64().unwrap_or(0.0),
        );
        rows.push(row);
    }
    println!(
        "log-log slope of time per step against unknowns: {:.3}",
        slope(&rows)
    );
    if let Some(r) = rows.iter().find(|r| r.mesh == [90, 24]) {
        println!(
            "90x24: {:.3} s per step, Chrono {CHRONO_STEP_S} s: {:.2}x faster",
            r.step_s,
            CHRONO_STEP_S / r.step_s
        );
    }
    if args.iter().any(|a| a == "--settle") {
        settle_runs(&this);
    }
    let mut csv = String::from("mesh_u,mesh_v,unknowns,steps,step_s,process_s,peak_mb\n");
    for r in &rows {
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            r.mesh[0], r.mesh[1], r.unknowns, r.steps, r.step_s, r.process_s, r.peak_mb
        );
    }
    std::fs::write(out.join("tire_scaling.csv"), csv).expect("writable CSV");
    let png = out.join("tire_scaling.png");
    match plot(&rows, &png) {
        Ok(()) => println!("wrote {}", png.display()),
        Err(e) => eprintln!("plot not written: {e}"),
    }
}
