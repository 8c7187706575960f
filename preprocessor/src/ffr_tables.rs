//! FFR frames from node, element and section tables (CSV), as in
//! `../shared/data/fe_chassis_frame_xangoer/`, with errors that name the file and line.
//! The project's own.

use crate::ffr_frame::{mesh_frame_with_nodes, Frame, FrameError, Member};
use icada_solver::ffr_beam::{BeamMaterial, Section};
use nalgebra::Vector3;

/// A frame given as node and element tables (CSV, as in
/// `../shared/data/fe_chassis_frame_xangoer/`): `nodes.csv` (node_id, x, y, z in m),
/// `elements.csv` (element_id, node_i, node_j, section) and a section table (name, E, G,
/// diameter, wall, density, Poisson, `Circular` or `Square`, side). Each element becomes
/// a member meshed with `per_member` beam elements; frame node i is table node i. Sections: a circular tube of outer
/// diameter D and wall t, or a square tube of side s and wall t (J by Bredt's thin-wall
/// formula, 4A_m²t/p_m = t(s − t)³).
pub fn read_frame_tables(
    nodes_csv: &std::path::Path,
    elements_csv: &std::path::Path,
    sections_csv: &std::path::Path,
    per_member: usize,
) -> Result<Frame, FrameTableError> {
    let read = |p: &std::path::Path| {
        std::fs::read_to_string(p).map_err(|e| FrameTableError::Read {
            path: p.to_path_buf(),
            detail: e.to_string(),
        })
    };
    let rows = |p: &std::path::Path,
                text: &str,
                min: usize|
     -> Result<Vec<(usize, Vec<String>)>, FrameTableError> {
        let mut out = Vec::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            if line.trim().is_empty() {
                continue;
            }
            let cells: Vec<String> = line.split(',').map(|c| c.trim().to_string()).collect();
            if cells.len() < min {
                return Err(FrameTableError::Row {
                    path: p.to_path_buf(),
                    line: i + 1,
                    detail: format!("{} columns, expected {min}", cells.len()),
                });
            }
            out.push((i + 1, cells));
        }
        Ok(out)
    };
    let num =
        |p: &std::path::Path, line: usize, s: &str, what: &str| -> Result<f64, FrameTableError> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| FrameTableError::Row {
                    path: p.to_path_buf(),
                    line,
                    detail: format!("{what} `{s}` is not a number"),
                })
        };
    let mut sections = std::collections::HashMap::new();
    let mut material = None;
    let text = read(sections_csv)?;
    for (line, c) in rows(sections_csv, &text, 8)? {
        let p = sections_csv;
        let (e, g, rho) = (
            num(p, line, &c[1], "E")?,
            num(p, line, &c[2], "G")?,
            num(p, line, &c[5], "density")?,
        );
        let wall = num(p, line, &c[4], "wall")?;
        let section = match c[7].as_str() {
            "Circular" => {
                let d = num(p, line, &c[3], "diameter")?;
                Section::tube(0.5 * d, 0.5 * d - wall)
            }
            "Square" => {
                let s = num(p, line, c.get(8).map(|x| x.as_str()).unwrap_or(""), "side")?;
                let inner = s - 2.0 * wall;
                if inner.is_nan() || inner <= 0.0 {
                    return Err(FrameTableError::Row {
                        path: p.to_path_buf(),
                        line,
                        detail: format!("wall {wall} m closes the {s} m square"),
                    });
                }
                let i = (s.powi(4) - inner.powi(4)) / 12.0;
                Section::from_properties(
                    s * s - inner * inner,
                    i,
                    i,
                    wall * (s - wall).powi(3),
                    [0.5 * s, 0.5 * s],
                    false,
                )
            }
            other => {
                return Err(FrameTableError::Row {
                    path: p.to_path_buf(),
                    line,
                    detail: format!("unknown shape `{other}` (Circular or Square)"),
                })
            }
        }
        .map_err(|e| FrameTableError::Row {
            path: p.to_path_buf(),
            line,
            detail: format!("section `{}`: {e}", c[0]),
        })?;
        let m = BeamMaterial {
            youngs_modulus: e,
            shear_modulus: g,
            density: rho,
        };
        if !(e > 0.0 && g > 0.0 && rho > 0.0) {
            return Err(FrameTableError::Row {
                path: p.to_path_buf(),
                line,
                detail: "E, G and density must be positive".into(),
            });
        }
        match material {
            None => material = Some(m),
            Some(first) if first != m => {
                return Err(FrameTableError::Row {
                    path: p.to_path_buf(),
                    line,
                    detail: "sections of different materials in one frame are not supported yet"
                        .into(),
                })
            }
            _ => {}
        }
        sections.insert(c[0].clone(), section);
    }
    let text = read(nodes_csv)?;
    let mut nodes = Vec::new();
    for (line, c) in rows(nodes_csv, &text, 4)? {
        let p = nodes_csv;
        let id = num(p, line, &c[0], "node_id")? as usize;
        if id != nodes.len() {
            return Err(FrameTableError::Row {
                path: p.to_path_buf(),
                line,
                detail: format!("node id {id} out of order (expected {})", nodes.len()),
            });
        }
        nodes.push(Vector3::new(
            num(p, line, &c[1], "x")?,
            num(p, line, &c[2], "y")?,
            num(p, line, &c[3], "z")?,
        ));
    }
    let text = read(elements_csv)?;
    let mut members = Vec::new();
    for (line, c) in rows(elements_csv, &text, 4)? {
        let p = elements_csv;
        let node = |s: &str| -> Result<Vector3<f64>, FrameTableError> {
            let i = num(p, line, s, "node")? as usize;
            nodes.get(i).copied().ok_or_else(|| FrameTableError::Row {
                path: p.to_path_buf(),
                line,
                detail: format!("node {i} does not exist ({} nodes)", nodes.len()),
            })
        };
        let section = *sections.get(&c[3]).ok_or_else(|| FrameTableError::Row {
            path: p.to_path_buf(),
            line,
            detail: format!("no section `{}`", c[3]),
        })?;
        members.push(Member {
            name: format!("element {}", c[0]),
            points: vec![node(&c[1])?, node(&c[2])?],
            section,
            elements_per_segment: per_member,
            up: None,
        });
    }
    let material = material.ok_or_else(|| FrameTableError::Row {
        path: sections_csv.to_path_buf(),
        line: 1,
        detail: "no sections".into(),
    })?;
    mesh_frame_with_nodes(nodes, members, material, 1e-9).map_err(FrameTableError::Frame)
}

/// [`read_frame_tables`] on a directory holding `nodes.csv`, `elements.csv` and one
/// `sections*.csv`.
pub fn read_frame_dir(dir: &std::path::Path, per_member: usize) -> Result<Frame, FrameTableError> {
    let listing = std::fs::read_dir(dir).map_err(|e| FrameTableError::Read {
        path: dir.to_path_buf(),
        detail: e.to_string(),
    })?;
    let sections = listing
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("sections") && n.ends_with(".csv"))
        })
        .ok_or_else(|| FrameTableError::Read {
            path: dir.to_path_buf(),
            detail: "no sections*.csv table".into(),
        })?;
    read_frame_tables(
        &dir.join("nodes.csv"),
        &dir.join("elements.csv"),
        &sections,
        per_member,
    )
}

/// Frame-table reading errors, naming the file and line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameTableError {
    #[error("{path}: {detail}")]
    Read {
        path: std::path::PathBuf,
        detail: String,
    },
    #[error("{path}:{line}: {detail}")]
    Row {
        path: std::path::PathBuf,
        line: usize,
        detail: String,
    },
    #[error(transparent)]
    Frame(FrameError),
}
