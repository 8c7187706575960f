//! Contact-patch maps (`--contact-png`): each contact set's points in contact drawn in the
//! ground's tangent plane at the patch centre (mm; "along" is world x projected on the
//! plane, "across" completes the frame with the ground normal), coloured by their normal
//! force (viridis, 0 to the largest point force), as PNG through plotters.
//!
//! Labels need a TrueType font: the first of `ICADA_FONT` and the usual system DejaVu and
//! Liberation paths that exists; without one the map is drawn without text.

use icada_solver::contact::{ContactSummary, Ground};
use nalgebra::Vector3;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Registers the first usable font once; whether text can be drawn.
pub fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| {
        let from_env = std::env::var_os("ICADA_FONT").map(PathBuf::from);
        from_env
            .into_iter()
            .chain(FONT_PATHS.iter().map(PathBuf::from))
            .filter_map(|p| std::fs::read(p).ok())
            .any(|bytes| {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            })
    })
}

/// The PNG of set `summary` beside `prefix`: `{prefix}-{set}.png`.
pub fn patch_path(prefix: &Path, set: &str) -> PathBuf {
    let stem = prefix
        .file_name()
        .map(|s| s.to_string_lossy().trim_end_matches(".png").to_string())
        .unwrap_or_else(|| "contact".to_string());
    prefix.with_file_name(format!("{stem}-{set}.png"))
}

/// Draws the contact patch of `summary` on `ground` at time `time` (None: statics) into
/// `path`.
pub fn write_patch(
    path: &Path,
    summary: &ContactSummary,
    ground: &Ground,
    time: Option<f64>,
) -> anyhow::Result<()> {
    let centre = summary
        .patch_centre
        .map(Vector3::from)
        .ok_or_else(|| anyhow::anyhow!("contact set `{}` has no point in contact", summary.name))?;
    anyhow::ensure!(
        summary.points.len() == summary.points_in_contact,
        "contact set `{}`: {} points in contact but {} given to draw",
        summary.name,
        summary.points_in_contact,
        summary.points.len()
    );
    let n = ground.closest(&centre).normal;
    let project = |w: Vector3<f64>| w - n * w.dot(&n);
    let along = [Vector3::x(), Vector3::y()]
        .into_iter()
        .map(project)
        .find(|w| w.norm() > 1e-6)
        .expect("x or y leaves the plane")
        .normalize();
    let across = n.cross(&along);
    let points: Vec<(f64, f64, f64)> = summary
        .points
        .iter()
        .map(|(p, f)| {
            let d = Vector3::from(*p) - centre;
            (1e3 * d.dot(&along), 1e3 * d.dot(&across), *f)
        })
        .collect();
    let half = points
        .iter()
        .fold(1.0_f64, |m, (x, y, _)| m.max(x.abs()).max(y.abs()))
        * 1.15;
    let peak = summary.max_point_force.max(f64::MIN_POSITIVE);
    let text = font_ready();
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (760, 720)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut builder = ChartBuilder::on(&root);
        builder.margin(16);
        if text {
            let when = time.map_or("static".to_string(), |t| format!("t = {t:.3} s"));
            builder
                .caption(
                    format!(
                        "{}: {} points, Σf_n = {:.2} N, peak {:.3} N ({when})",
                        summary.name, summary.points_in_contact, summary.normal_force, peak
                    ),
                    ("sans-serif", 18),
                )
                .x_label_area_size(42)
                .y_label_area_size(56);
        }
        let mut chart = builder.build_cartesian_2d(-half..half, -half..half)?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("along (mm); colour: point normal force, 0 (violet) to peak (yellow)")
                .y_desc("across (mm)");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw()?;
        chart.draw_series(points.iter().map(|&(x, y, f)| {
            Circle::new(
                (x, y),
                7,
                ViridisRGB::get_color_normalized(f, 0.0, peak).filled(),
            )
        }))?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}
