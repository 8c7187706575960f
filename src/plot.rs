//! `icada plot RUN.mcap SERIES… -o FIG.png|svg`: time histories of any numeric field of a
//! run's MCAP channels ([`icada_formats::run_channels`]), several on one plot, through
//! plotters. A series is `TOPIC.FIELD`, the field a dotted path into the channel's JSON with
//! `[i]` for array components: `/energy.kinetic`, `/probes.probes.tip.position[2]`,
//! `/ffr/chassis/hoop-top.deformation[2]`, `/contact/front.normal_force`. The unit on the
//! axis comes from the field's name (J, m, m/s, N, Pa). `--compare OTHER.mcap` draws the same
//! series of other runs (variants of one model) beside them.

use plotters::prelude::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// One named time series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub unit: &'static str,
    pub points: Vec<(f64, f64)>,
}

/// The unit of a field by its last name (the layout of [`icada_formats::run_channels`]).
pub fn unit_of(topic: &str, path: &[&str]) -> &'static str {
    let last = path
        .last()
        .map(|p| p.split('[').next().unwrap_or(p))
        .unwrap_or("");
    match last {
        "kinetic" | "strain" | "potential" | "external_work" => "J",
        "position"
        | "deformation"
        | "deformation_filtered"
        | "max_penetration"
        | "patch_centre" => "m",
        "velocity" => "m/s",
        "normal_force" | "friction_force" | "total_force" | "max_point_force" => "N",
        "newton_iterations" | "jacobian_evaluations" | "points_in_contact" => "count",
        _ if path
            .iter()
            .any(|p| p.starts_with("axial_stress") || p.starts_with("bending_stress")) =>
        {
            "Pa"
        }
        _ if topic == "/constraints" => "m",
        _ => "",
    }
}

/// Reads every JSON channel of an MCAP: topic → [(t, payload)].
fn read_channels(path: &Path) -> anyhow::Result<BTreeMap<String, Vec<(f64, Value)>>> {
    let bytes = std::fs::read(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut out: BTreeMap<String, Vec<(f64, Value)>> = BTreeMap::new();
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a readable MCAP file: {e}", path.display()))?;
    for message in stream {
        let m = message.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if m.channel.message_encoding != "json" {
            continue;
        }
        let Ok(value) = serde_json::from_slice::<Value>(&m.data) else {
            continue;
        };
        let t = value
            .get("t")
            .and_then(Value::as_f64)
            .unwrap_or(m.log_time as f64 * 1e-9);
        out.entry(m.channel.topic.clone())
            .or_default()
            .push((t, value));
    }
    Ok(out)
}

/// Follows `path` (names with optional `[i]`) into `value`; the keys at the level where it
/// stops when a name is missing.
fn field<'a>(value: &'a Value, path: &[&str]) -> Result<&'a Value, String> {
    let mut at = value;
    let mut parts = path.iter().map(|p| p.to_string()).peekable();
    while let Some(mut part) = parts.next() {
        // A key with dots in it (an FFR element `left-rail.56`): the longest run of parts
        // that names a key.
        if let Value::Object(map) = at {
            let mut joined = part.clone();
            let mut taken = Vec::new();
            for next in parts.clone() {
                joined = format!("{joined}.{next}");
                taken.push(next);
                if map.contains_key(joined.split('[').next().unwrap_or(&joined)) {
                    part = joined.clone();
                    for _ in 0..taken.len() {
                        parts.next();
                    }
                    taken.clear();
                }
            }
        }
        let part = part.as_str();
        let (name, indices) = match part.find('[') {
            Some(k) => (&part[..k], &part[k..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            at = at.get(name).ok_or_else(|| match at {
                Value::Object(map) => format!(
                    "no field `{name}` (fields: {})",
                    map.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
                _ => format!("no field `{name}`: the value there is not an object"),
            })?;
        }
        for index in indices
            .split(']')
            .filter(|s| !s.is_empty())
            .map(|s| s.trim_start_matches('['))
        {
            let i: usize = index
                .parse()
                .map_err(|_| format!("`[{index}]` is not an index"))?;
            at = at.get(i).ok_or_else(|| match at {
                Value::Array(a) => format!("index {i} beyond the {} components", a.len()),
                _ => format!("`{name}` is not an array"),
            })?;
        }
    }
    Ok(at)
}

/// The series `specs` read from the MCAP at `path`; a spec `A - B` is the difference of two
/// series of one unit sampled at the same times (a relative motion, or a gradient as a probe
/// at r + r_x minus the node's).
pub fn read_series(path: &Path, specs: &[String]) -> anyhow::Result<Vec<Series>> {
    let channels = read_channels(path)?;
    specs
        .iter()
        .map(|spec| match spec.split_once(" - ") {
            None => one_series(path, &channels, spec),
            Some((a, b)) => {
                let (a, b) = (
                    one_series(path, &channels, a.trim())?,
                    one_series(path, &channels, b.trim())?,
                );
                let same_times = a.points.len() == b.points.len()
                    && a.points.iter().zip(&b.points).all(|(p, q)| p.0 == q.0);
                if !same_times || a.unit != b.unit {
                    anyhow::bail!(
                        "{}: `{spec}`: the two series need the same unit and sample times",
                        path.display()
                    );
                }
                Ok(Series {
                    name: spec.clone(),
                    unit: a.unit,
                    points: a
                        .points
                        .iter()
                        .zip(&b.points)
                        .map(|(p, q)| (p.0, p.1 - q.1))
                        .collect(),
                })
            }
        })
        .collect()
}

/// One `TOPIC.FIELD` series of the channels read from `path`.
fn one_series(
    path: &Path,
    channels: &BTreeMap<String, Vec<(f64, Value)>>,
    spec: &str,
) -> anyhow::Result<Series> {
    // The longest topic that the spec starts with, followed by a field path.
    let topic = channels
        .keys()
        .filter(|t| spec.starts_with(t.as_str()) && spec[t.len()..].starts_with('.'))
        .max_by_key(|t| t.len())
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: `{spec}` names no channel with a field (TOPIC.FIELD; topics: {})",
                path.display(),
                channels.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })?;
    let rest: Vec<&str> = spec[topic.len() + 1..].split('.').collect();
    let mut points = Vec::new();
    for (t, value) in &channels[topic] {
        let v = field(value, &rest)
            .map_err(|e| anyhow::anyhow!("{}: `{spec}`: {e}", path.display()))?;
        let y = v.as_f64().ok_or_else(|| {
            anyhow::anyhow!(
                "{}: `{spec}` is not a number (add a component, e.g. `[0]`, or a field)",
                path.display()
            )
        })?;
        points.push((*t, y));
    }
    Ok(Series {
        name: spec.to_string(),
        unit: unit_of(topic, &rest),
        points,
    })
}

/// The series `specs` of each run in `runs`, named `RUN: SPEC` (RUN the file's stem) when
/// there are several, so that variants of one model share a plot.
pub fn read_runs(runs: &[&Path], specs: &[String]) -> anyhow::Result<Vec<Series>> {
    let mut out = Vec::new();
    for run in runs {
        let mut series = read_series(run, specs)?;
        if runs.len() > 1 {
            let stem = run
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned());
            for s in &mut series {
                s.name = format!("{stem}: {}", s.name);
            }
        }
        out.extend(series);
    }
    Ok(out)
}

/// Draws `series` against time into `out` (.png or .svg).
pub fn draw(series: &[Series], out: &Path, title: &str) -> anyhow::Result<()> {
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let size = (1000, 600);
    match ext.as_str() {
        "png" => draw_on(
            BitMapBackend::new(out, size).into_drawing_area(),
            series,
            title,
        )?,
        "svg" => draw_on(
            SVGBackend::new(out, size).into_drawing_area(),
            series,
            title,
        )?,
        other => anyhow::bail!(
            "{}: unsupported plot format `.{other}` (use .png or .svg)",
            out.display()
        ),
    }
    Ok(())
}

fn draw_on<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    series: &[Series],
    title: &str,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let text = crate::contact_plot::font_ready();
    let points = series.iter().flat_map(|s| s.points.iter());
    let (mut t0, mut t1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(t, y) in points {
        t0 = t0.min(t);
        t1 = t1.max(t);
        if y.is_finite() {
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    anyhow::ensure!(t0 <= t1 && y0 <= y1, "no finite values to plot");
    if t1 == t0 {
        t1 = t0 + 1.0;
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        y0.abs().max(1.0) * 0.05
    };
    let (y0, y1) = (y0 - pad, y1 + pad);
    let units: Vec<&str> = series.iter().map(|s| s.unit).collect();
    let y_label = if units.iter().all(|u| *u == units[0]) && !units[0].is_empty() {
        format!("value ({})", units[0])
    } else {
        "value".to_string()
    };
    area.fill(&WHITE)
        .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    let mut builder = ChartBuilder::on(&area);
    builder
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80);
    if text {
        builder.caption(title, ("sans-serif", 22));
    }
    let mut chart = builder
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    let mut mesh = chart.configure_mesh();
    let y_tick = tick_format(y0, y1);
    if text {
        mesh.x_desc("t (s)")
            .y_desc(y_label)
            .y_label_formatter(&y_tick);
    } else {
        mesh.disable_x_axis().disable_y_axis();
    }
    mesh.draw().map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    for (k, s) in series.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let drawn = chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
        if text {
            let label = if s.unit.is_empty() {
                s.name.clone()
            } else {
                format!("{} ({})", s.name, s.unit)
            };
            drawn.label(label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    }
    area.present()
        .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_follow_names_and_indices() {
        let v: Value =
            serde_json::json!({"t": 0.5, "probes": {"tip": {"position": [1.0, 2.0, 3.0]}}});
        let got = field(&v, &["probes", "tip", "position[2]"]).unwrap();
        assert_eq!(got.as_f64(), Some(3.0));
        let err = field(&v, &["probes", "toe"]).unwrap_err();
        assert_eq!(err, "no field `toe` (fields: tip)");
        let err = field(&v, &["probes", "tip", "position[3]"]).unwrap_err();
        assert_eq!(err, "index 3 beyond the 3 components");
    }

    #[test]
    fn units_come_from_the_field_names() {
        assert_eq!(unit_of("/energy", &["kinetic"]), "J");
        assert_eq!(unit_of("/probes", &["probes", "tip", "velocity[0]"]), "m/s");
        assert_eq!(unit_of("/ffr/c/p", &["axial_stress", "e12"]), "Pa");
        assert_eq!(unit_of("/contact/f", &["normal_force"]), "N");
    }
}

/// Tick labels that tell neighbouring ticks apart: as many decimals as a tenth of the range
/// needs, or three significant digits in exponent form for very large or small values.
fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let magnitude = lo.abs().max(hi.abs());
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let exponent = !(1e-3..1e5).contains(&magnitude);
    let decimals = (1.0 - (span / 10.0).log10().floor()).clamp(0.0, 8.0) as usize;
    move |v: &f64| {
        if exponent && *v != 0.0 {
            format!("{v:.3e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

#[cfg(test)]
mod tick_tests {
    use super::tick_format;

    /// Ticks 2e-6 apart around −3e-5 (the chassis deformation plot) read as distinct labels.
    #[test]
    fn neighbouring_ticks_have_distinct_labels() {
        let f = tick_format(-4.2e-5, 6e-6);
        assert_ne!(f(&-3.0e-5), f(&-3.2e-5));
        let g = tick_format(0.43, 0.53);
        assert_eq!(
            (g(&0.44), g(&0.45)),
            ("0.440".to_string(), "0.450".to_string())
        );
        let h = tick_format(-2e7, 3e7);
        assert_eq!(h(&1.5e7), "1.500e7");
    }
}
