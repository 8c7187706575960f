//! Looking at a run's results without scripts: `icada export --results RUN.mcap
//! --vtu-series OUT.pvd` (the deformed plate and tire surfaces over time for ParaView, with
//! displacement and Green–Lagrange strain fields, from the MCAP's `/state` coordinates and
//! the model), and `icada plot RUN.mcap --scene` (a wireframe of the `/scene` triangles at
//! one time, decoded from the MCAP alone).

use foxglove::messages::SceneUpdate;
use foxglove::Decode;
use icada_formats::results::STATE_ENCODING;
use icada_preprocessor::package::Package;
use plotters::prelude::*;
use std::path::Path;

/// The `/state` records of an MCAP: (t, coordinates).
pub fn read_states(path: &Path) -> anyhow::Result<Vec<(f64, Vec<f64>)>> {
    let bytes = std::fs::read(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a readable MCAP file: {e}", path.display()))?;
    let mut out = Vec::new();
    for message in stream {
        let m = message.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if m.channel.topic != "/state" || m.channel.message_encoding != STATE_ENCODING {
            continue;
        }
        let q = m
            .data
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        out.push((m.log_time as f64 * 1e-9, q));
    }
    anyhow::ensure!(
        !out.is_empty(),
        "{}: no `/state` channel (written by `icada run -o` since the structural coordinates are kept)",
        path.display()
    );
    Ok(out)
}

/// The `/state` records of an MCAP of `pkg`'s model; the results of another model (another
/// coordinate count) are refused.
pub fn model_states(pkg: &Package, results: &Path) -> anyhow::Result<Vec<(f64, Vec<f64>)>> {
    let s = &pkg.model.system.structural;
    let states = read_states(results)?;
    let n = s.coordinate_count();
    if let Some((t, q)) = states.iter().find(|(_, q)| q.len() != n) {
        anyhow::bail!(
            "{}: the state at t = {t} s has {} coordinates, model `{}` has {n}: results of another model",
            results.display(),
            q.len(),
            s.name
        );
    }
    Ok(states)
}

/// Writes one `.vtu` per state whose time lies in `window` beside `pvd` (`STEM_0000.vtu`, …)
/// and the `.pvd` collection.
pub fn export_vtu_series(
    pkg: &Package,
    results: &Path,
    pvd: &Path,
    divisions: usize,
    window: &std::ops::RangeInclusive<f64>,
) -> anyhow::Result<usize> {
    anyhow::ensure!(
        pvd.extension().and_then(|e| e.to_str()) == Some("pvd"),
        "{}: the series index is a ParaView collection (.pvd)",
        pvd.display()
    );
    let s = &pkg.model.system.structural;
    let states = model_states(pkg, results)?;
    let grooves = pkg.grooved_surfaces();
    let mut p0 = s.reference.clone();
    s.fill_dependents(&mut p0);
    let stem = pvd
        .file_stem()
        .map_or("series".into(), |s| s.to_string_lossy().into_owned());
    let mut datasets = Vec::new();
    let inside = states.iter().filter(|(t, _)| window.contains(t));
    for (k, (t, q)) in inside.enumerate() {
        let meshes =
            icada_preprocessor::tessellate::deformed_plate_surfaces(s, &p0, q, &grooves, divisions);
        anyhow::ensure!(
            !meshes.is_empty(),
            "{}: the model has no plate or tire surfaces",
            pkg.record.name
        );
        let file = format!("{stem}_{k:04}.vtu");
        icada_formats::mesh_export::write_surface_vtu(&pvd.with_file_name(&file), &meshes)?;
        datasets.push((*t, file));
    }
    anyhow::ensure!(
        !datasets.is_empty(),
        "{}: no recorded time lies in {:?} s",
        results.display(),
        window
    );
    icada_formats::mesh_export::write_pvd(pvd, &datasets)?;
    Ok(datasets.len())
}

/// The `/scene` update of deformed surfaces (triangle lists; the bodies' visual shapes are
/// another update) nearest time `at` (s; the last when None): its time and content.
pub fn read_scene(path: &Path, at: Option<f64>) -> anyhow::Result<(f64, SceneUpdate)> {
    let bytes = std::fs::read(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a readable MCAP file: {e}", path.display()))?;
    let mut best: Option<(f64, SceneUpdate)> = None;
    for message in stream {
        let m = message.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if m.channel.topic != "/scene" {
            continue;
        }
        let t = m.log_time as f64 * 1e-9;
        let scene = SceneUpdate::decode(&m.data[..])
            .map_err(|e| anyhow::anyhow!("{}: /scene at t = {t} s: {e}", path.display()))?;
        if scene.entities.iter().all(|e| e.triangles.is_empty()) {
            continue;
        }
        let better = |b: f64| match at {
            Some(at) => (t - at).abs() < (b - at).abs(),
            None => t >= b,
        };
        if best.as_ref().is_none_or(|(b, _)| better(*b)) {
            best = Some((t, scene));
        }
    }
    best.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no deformed surfaces on `/scene` (a run of a model with plate or tire meshes, written with -o)",
            path.display()
        )
    })
}

/// Draws the edges of every `/scene` triangle at the time nearest `at` (the last when
/// None), projected on the
/// plane of `view` (`xy`, `xz` or `yz`), into a PNG or SVG.
pub fn draw_scene(results: &Path, at: Option<f64>, view: &str, out: &Path) -> anyhow::Result<f64> {
    let axes: [usize; 2] = match view {
        "xy" => [0, 1],
        "xz" => [0, 2],
        "yz" => [1, 2],
        other => anyhow::bail!("--view `{other}`: one of xy, xz, yz"),
    };
    let (t, scene) = read_scene(results, at)?;
    let coordinate = |p: &foxglove::messages::Point3, a: usize| [p.x, p.y, p.z][a];
    let mut edges: Vec<[(f64, f64); 2]> = Vec::new();
    for entity in &scene.entities {
        for list in &entity.triangles {
            let point = |i: u32| {
                let p = &list.points[i as usize];
                (coordinate(p, axes[0]), coordinate(p, axes[1]))
            };
            for tri in list.indices.chunks_exact(3) {
                for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                    edges.push([point(a), point(b)]);
                }
            }
        }
    }
    anyhow::ensure!(
        !edges.is_empty(),
        "{}: the scene at t = {t} s is empty",
        results.display()
    );
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for (x, y) in edges.iter().flatten() {
        lo = [lo[0].min(*x), lo[1].min(*y)];
        hi = [hi[0].max(*x), hi[1].max(*y)];
    }
    // Equal scales on both axes, with a margin.
    let half = 0.55 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let title = format!(
        "{} at t = {t:.4} s",
        results
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    );
    let view = EdgeView {
        edges: &edges,
        axes,
        centre,
        half,
        title: &title,
    };
    match out.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "png" => view.draw(BitMapBackend::new(out, (800, 800)).into_drawing_area())?,
        "svg" => view.draw(SVGBackend::new(out, (800, 800)).into_drawing_area())?,
        other => anyhow::bail!(
            "{}: unsupported plot format `.{other}` (use .png or .svg)",
            out.display()
        ),
    }
    Ok(t)
}

/// Projected triangle edges in a square window.
struct EdgeView<'a> {
    edges: &'a [[(f64, f64); 2]],
    axes: [usize; 2],
    centre: [f64; 2],
    half: f64,
    title: &'a str,
}

impl EdgeView<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: DrawingArea<DB, plotters::coord::Shift>,
    ) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        let names = ["x", "y", "z"];
        let (c, h) = (self.centre, self.half);
        let text = crate::contact_plot::font_ready();
        area.fill(&WHITE)
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        let mut builder = ChartBuilder::on(&area);
        builder
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60);
        if text {
            builder.caption(self.title, ("sans-serif", 20));
        }
        let mut chart = builder
            .build_cartesian_2d(c[0] - h..c[0] + h, c[1] - h..c[1] + h)
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc(format!("{} (m)", names[self.axes[0]]))
                .y_desc(format!("{} (m)", names[self.axes[1]]));
        } else {
            mesh.disable_x_axis().disable_y_axis();
        }
        mesh.draw().map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        chart
            .draw_series(
                self.edges
                    .iter()
                    .map(|e| PathElement::new(e.to_vec(), RGBColor(40, 60, 90).stroke_width(1))),
            )
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        area.present()
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        Ok(())
    }
}
