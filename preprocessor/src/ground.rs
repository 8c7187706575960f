//! Ground surfaces as triangle meshes: a height map read from a CSV grid (measured road
//! profiles come as grids), a generated curb-like bump track (the durability track of
//! thesis §5.4.2.3, Fig. 58), and a mesh file (OBJ through tobj, STL through stl_io).
//! Triangles are wound so that their normals point up (+z), the ground's outward side; a
//! mesh file whose triangles face down on average is refused. The grid and track meshers
//! are written here by hand.

use std::path::{Path, PathBuf};

/// A triangle mesh: vertices (m) and counter-clockwise (seen from above) triangles.
pub type TriangleMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Ground-mesh input errors, naming the file and line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroundError {
    #[error("{path}: cannot read the ground: {detail}")]
    Read { path: PathBuf, detail: String },
    #[error("{path}:{line}: {detail}")]
    Row {
        path: PathBuf,
        line: usize,
        detail: String,
    },
    #[error("{path}: {detail}")]
    Grid { path: PathBuf, detail: String },
}

/// The triangles of an nx × ny vertex grid (row-major, x fastest), two per cell.
fn grid_triangles(nx: usize, ny: usize) -> Vec<[u32; 3]> {
    let id = |i: usize, j: usize| (j * nx + i) as u32;
    let mut out = Vec::with_capacity(2 * (nx - 1) * (ny - 1));
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            out.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            out.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    out
}

/// A height map: the CSV holds one row of heights z (m) per grid line y = y₀ + j Δy, one
/// column per x = x₀ + i Δx; `#` starts a comment line. Every row must have the same count
/// (at least two), and there must be at least two rows.
pub fn height_map(
    path: &Path,
    text: &str,
    origin: [f64; 2],
    spacing: [f64; 2],
) -> Result<TriangleMesh, GroundError> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let row_err = |detail: String| GroundError::Row {
            path: path.to_path_buf(),
            line: k + 1,
            detail,
        };
        let row = line
            .split(',')
            .map(|c| {
                c.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|z| z.is_finite())
                    .ok_or_else(|| row_err(format!("`{}` is not a finite height", c.trim())))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        if let Some(first) = rows.first() {
            if row.len() != first.len() {
                return Err(row_err(format!(
                    "{} heights, but the first row has {}",
                    row.len(),
                    first.len()
                )));
            }
        }
        rows.push(row);
    }
    let (ny, nx) = (rows.len(), rows.first().map_or(0, Vec::len));
    if nx < 2 || ny < 2 {
        return Err(GroundError::Grid {
            path: path.to_path_buf(),
            detail: format!("needs at least 2 × 2 heights, got {nx} × {ny}"),
        });
    }
    let mut vertices = Vec::with_capacity(nx * ny);
    for (j, row) in rows.iter().enumerate() {
        for (i, z) in row.iter().enumerate() {
            vertices.push([
                origin[0] + i as f64 * spacing[0],
                origin[1] + j as f64 * spacing[1],
                *z,
            ]);
        }
    }
    Ok((vertices, grid_triangles(nx, ny)))
}

/// A bump track along x: `count` bumps of `height` and top `width`, their fronts `spacing`
/// apart from x = `start`, each flank a quarter-cosine ramp of length `rounding` (0: a
/// step), across y ∈ [−half_width, half_width], flat (z = 0) from x = `start` − `lead` to the
/// end of the last bump + `lead`, sampled every `resolution` along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BumpTrack {
    pub count: usize,
    pub height: f64,
    pub width: f64,
    pub spacing: f64,
    pub rounding: f64,
    pub start: f64,
    pub lead: f64,
    pub half_width: f64,
    pub resolution: f64,
    /// z of the flat track (m).
    pub base: f64,
}

impl BumpTrack {
    /// The track's height at x.
    pub fn height_at(&self, x: f64) -> f64 {
        let r = self.rounding;
        (0..self.count)
            .map(|k| {
                let a = self.start + k as f64 * self.spacing;
                let (b, c, d) = (a + r, a + r + self.width, a + 2.0 * r + self.width);
                let ramp = |s: f64| 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
                if x < a || x > d {
                    0.0
                } else if x < b {
                    self.height * ramp((x - a) / r)
                } else if x <= c {
                    self.height
                } else {
                    self.height * ramp((d - x) / r)
                }
            })
            .fold(0.0, f64::max)
    }

    /// The mesh: the x samples include every flank end, so the bumps' corners are exact.
    pub fn mesh(&self) -> TriangleMesh {
        let end = self.start
            + (self.count.max(1) - 1) as f64 * self.spacing
            + 2.0 * self.rounding
            + self.width
            + self.lead;
        let begin = self.start - self.lead;
        let mut xs: Vec<f64> = Vec::new();
        let n = ((end - begin) / self.resolution).ceil().max(1.0) as usize;
        xs.extend((0..=n).map(|i| begin + (end - begin) * i as f64 / n as f64));
        for k in 0..self.count {
            let a = self.start + k as f64 * self.spacing;
            xs.extend([
                a,
                a + self.rounding,
                a + self.rounding + self.width,
                a + 2.0 * self.rounding + self.width,
            ]);
        }
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let ys = [-self.half_width, self.half_width];
        let mut vertices = Vec::with_capacity(2 * xs.len());
        for y in ys {
            for &x in &xs {
                vertices.push([x, y, self.base + self.height_at(x)]);
            }
        }
        (vertices, grid_triangles(xs.len(), 2))
    }
}

/// Reads a triangle mesh file: `.obj` (every object, polygons triangulated) or `.stl`
/// (ASCII or binary).
pub fn read_mesh_file(path: &Path) -> Result<TriangleMesh, GroundError> {
    let fail = |detail: String| GroundError::Read {
        path: path.to_path_buf(),
        detail,
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let (vertices, triangles): TriangleMesh = match ext.as_str() {
        "obj" => {
            let options = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ..Default::default()
            };
            let (models, _) = tobj::load_obj(path, &options).map_err(|e| fail(e.to_string()))?;
            let mut vertices: Vec<[f64; 3]> = Vec::new();
            let mut triangles = Vec::new();
            for m in models {
                let offset = vertices.len() as u32;
                vertices.extend(m.mesh.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
                triangles.extend(
                    m.mesh
                        .indices
                        .chunks_exact(3)
                        .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
                );
            }
            (vertices, triangles)
        }
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| fail(e.to_string()))?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
                .collect();
            let triangles = mesh
                .faces
                .iter()
                .map(|f| f.vertices.map(|i| i as u32))
                .collect();
            (vertices, triangles)
        }
        other => {
            return Err(fail(format!(
                "unknown mesh format `.{other}` (give an .obj or .stl file)"
            )))
        }
    };
    if triangles.is_empty() {
        return Err(fail("the file has no triangles".to_string()));
    }
    let mut up = 0.0;
    for t in &triangles {
        let Some([a, b, c]) = t
            .iter()
            .map(|&i| vertices.get(i as usize).copied())
            .collect::<Option<Vec<_>>>()
            .map(|v| [v[0], v[1], v[2]])
        else {
            continue;
        };
        up += (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    }
    if up < 0.0 {
        return Err(GroundError::Grid {
            path: path.to_path_buf(),
            detail: "its triangles face down (−z) on average: the ground's outward side must be up; reverse their winding".to_string(),
        });
    }
    Ok((vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn height_map_is_a_grid_with_upward_triangles() {
        let (v, t) = height_map(
            Path::new("road.csv"),
            "# z\n0, 0.1, 0\n0, 0, 0.2\n",
            [1.0, 2.0],
            [0.5, 0.25],
        )
        .unwrap();
        assert_eq!((v.len(), t.len()), (6, 4));
        assert_eq!(v[4], [1.5, 2.25, 0.0]);
        assert_eq!(v[5], [2.0, 2.25, 0.2]);
        for tri in &t {
            let [a, b, c] = tri.map(|i| v[i as usize]);
            let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            assert!(u[0] * w[1] - u[1] * w[0] > 0.0, "{tri:?} faces down");
        }
    }

    #[test]
    fn ragged_or_bad_height_maps_name_the_line() {
        let e =
            height_map(Path::new("road.csv"), "0, 0\n0, 0, 0\n", [0.0; 2], [1.0; 2]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "road.csv:2: 3 heights, but the first row has 2"
        );
        let e = height_map(Path::new("road.csv"), "0, x\n", [0.0; 2], [1.0; 2]).unwrap_err();
        assert_eq!(e.to_string(), "road.csv:1: `x` is not a finite height");
        let e = height_map(Path::new("road.csv"), "0, 1\n", [0.0; 2], [1.0; 2]).unwrap_err();
        assert!(e.to_string().contains("at least 2 × 2"));
    }

    #[test]
    fn bump_track_has_flat_tops_and_rounded_flanks() {
        let track = BumpTrack {
            count: 2,
            height: 0.1,
            width: 0.3,
            spacing: 2.0,
            rounding: 0.05,
            start: 1.0,
            lead: 1.0,
            half_width: 2.0,
            resolution: 0.02,
            base: 0.0,
        };
        assert_eq!(track.height_at(0.5), 0.0);
        assert!((track.height_at(1.025) - 0.05).abs() < 1e-12);
        assert_eq!(track.height_at(1.2), 0.1);
        assert_eq!(track.height_at(3.2), 0.1);
        assert_eq!(track.height_at(2.0), 0.0);
        let (v, t) = track.mesh();
        assert_eq!(t.len(), 2 * (v.len() / 2 - 1));
        assert!(v
            .iter()
            .all(|p| (p[2] - track.height_at(p[0])).abs() < 1e-15));
    }
}
