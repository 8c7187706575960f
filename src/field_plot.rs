//! `icada export MODEL --results RUN.mcap --png OUT.png [--at T] [--field E_yy]
//! [--only NAME] [--view xz]`: the deformed plate and tire surfaces at one recorded time,
//! filled and coloured by a strain field (the same surfaces and Green–Lagrange strains as
//! the VTU series), seen along the axis `view` leaves out from its negative side, drawn far
//! to near (painter's order), with the field's range on a colour bar.

use crate::results_view::model_states;
use icada_formats::mesh_export::SurfaceMesh;
use icada_preprocessor::package::Package;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;

/// What to draw: the field, a name filter, the view plane and the time.
#[derive(Debug, Clone)]
pub struct FieldView<'a> {
    pub field: &'a str,
    pub only: Option<&'a str>,
    pub view: &'a str,
    pub at: Option<f64>,
}

/// A triangle's projected corners, depth and field values.
struct Face {
    corners: [(f64, f64); 3],
    depth: f64,
    value: f64,
}

/// Draws the PNG; returns the time drawn and the field's range.
pub fn draw_field(
    pkg: &Package,
    results: &Path,
    out: &Path,
    view: &FieldView,
    divisions: usize,
) -> anyhow::Result<(f64, f64, f64)> {
    let (axes, depth_axis): ([usize; 2], usize) = match view.view {
        "xz" => ([0, 2], 1),
        "yz" => ([1, 2], 0),
        "xy" => ([0, 1], 2),
        other => anyhow::bail!("--view `{other}`: one of xy, xz, yz"),
    };
    anyhow::ensure!(
        out.extension().and_then(|e| e.to_str()) == Some("png"),
        "{}: --png writes a .png",
        out.display()
    );
    let s = &pkg.model.system.structural;
    let states = model_states(pkg, results)?;
    let (t, q) = match view.at {
        Some(at) => states
            .iter()
            .min_by(|a, b| (a.0 - at).abs().total_cmp(&(b.0 - at).abs())),
        None => states.last(),
    }
    .expect("read_states returns at least one state");
    let mut p0 = s.reference.clone();
    s.fill_dependents(&mut p0);
    let grooves = pkg.grooved_surfaces();
    let meshes: Vec<SurfaceMesh> =
        icada_preprocessor::tessellate::deformed_plate_surfaces(s, &p0, q, &grooves, divisions)
            .into_iter()
            .filter(|m| view.only.is_none_or(|n| m.name.contains(n)))
            .collect();
    anyhow::ensure!(
        !meshes.is_empty(),
        "model `{}`: no plate or tire surface{}",
        s.name,
        view.only
            .map_or(String::new(), |n| format!(" named like `{n}`"))
    );
    let mut faces = Vec::new();
    for m in &meshes {
        let field = m
            .fields
            .iter()
            .find(|f| f.name == view.field && f.components == 1)
            .ok_or_else(|| {
                let names: Vec<&str> = m
                    .fields
                    .iter()
                    .filter(|f| f.components == 1)
                    .map(|f| f.name.as_str())
                    .collect();
                anyhow::anyhow!("--field `{}`: one of {}", view.field, names.join(", "))
            })?;
        for tri in m.indices.chunks_exact(3) {
            let p = |i: u32| m.positions[i as usize].map(f64::from);
            let corners = [p(tri[0]), p(tri[1]), p(tri[2])];
            faces.push(Face {
                corners: corners.map(|c| (c[axes[0]], c[axes[1]])),
                depth: corners.iter().map(|c| c[depth_axis]).sum::<f64>() / 3.0,
                value: tri
                    .iter()
                    .map(|&i| f64::from(field.values[i as usize]))
                    .sum::<f64>()
                    / 3.0,
            });
        }
    }
    // Seen from the negative side of the depth axis: the farthest (largest) first.
    faces.sort_by(|a, b| b.depth.total_cmp(&a.depth));
    let (lo, hi) = faces.iter().fold((f64::MAX, f64::MIN), |(l, h), f| {
        (l.min(f.value), h.max(f.value))
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (mut min, mut max) = ([f64::MAX; 2], [f64::MIN; 2]);
    for (u, v) in faces.iter().flat_map(|f| f.corners) {
        min = [min[0].min(u), min[1].min(v)];
        max = [max[0].max(u), max[1].max(v)];
    }
    let half = 0.55 * (max[0] - min[0]).max(max[1] - min[1]).max(1e-9);
    let centre = [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])];
    let root = BitMapBackend::new(out, (800, 880)).into_drawing_area();
    root.fill(&WHITE)?;
    let (plot, bar) = root.split_vertically(800);
    let title = format!(
        "{} at t = {t:.3} s, {} in [{lo:.3e}, {hi:.3e}]",
        view.only.unwrap_or(&s.name),
        view.field
    );
    let names = ["x", "y", "z"];
    let text = crate::contact_plot::font_ready();
    let mut builder = ChartBuilder::on(&plot);
    builder
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60);
    if text {
        builder.caption(title, ("sans-serif", 20));
    }
    let mut chart = builder.build_cartesian_2d(
        centre[0] - half..centre[0] + half,
        centre[1] - half..centre[1] + half,
    )?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc(format!("{} (m)", names[axes[0]]))
            .y_desc(format!("{} (m)", names[axes[1]]));
    } else {
        mesh.disable_x_axis().disable_y_axis();
    }
    mesh.draw()?;
    chart.draw_series(faces.iter().map(|f| {
        let colour = ViridisRGB::get_color_normalized(f.value, lo, lo + span);
        Polygon::new(f.corners.to_vec(), colour.filled())
    }))?;
    // The colour bar: the field's range left to right.
    let (width, _) = bar.dim_in_pixel();
    let strip = bar.margin(10, 30, 70, 70);
    let steps = 200;
    for k in 0..steps {
        let value = lo + span * (k as f64 + 0.5) / steps as f64;
        let colour = ViridisRGB::get_color_normalized(value, lo, lo + span);
        let w = (width as i32 - 140) / steps;
        strip.draw(&Rectangle::new(
            [(k * w, 0), ((k + 1) * w, 20)],
            colour.filled(),
        ))?;
    }
    if text {
        bar.draw(&Text::new(
            format!("{lo:.2e}"),
            (5, 15),
            ("sans-serif", 14).into_font(),
        ))?;
        bar.draw(&Text::new(
            format!("{hi:.2e}"),
            (width as i32 - 65, 15),
            ("sans-serif", 14).into_font(),
        ))?;
    }
    root.present()?;
    Ok((*t, lo, hi))
}
