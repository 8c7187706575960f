//! NURBS geometry input (curvo): curves and surfaces in a documented JSON form, validated,
//! and cross-sections given as points fitted to a NURBS curve (thesis §3.3.1, eq. 11–14).
//!
//! JSON forms (all lengths in metres):
//!
//! ```json
//! {"type": "curve", "degree": 3, "knots": [0,0,0,0,1,1,1,1],
//!  "control_points": [[x, y], [x, y, z], ...], "weights": [1, ...]}
//! {"type": "surface", "degree": [p, q], "knots": [[u...], [v...]],
//!  "control_points": [[[x, y, z], ...], ...], "weights": [[...], ...]}
//! {"type": "points", "points": [[a, b, c], ...], "columns": [1, 2],
//!  "control_points": 24, "degree": 3}
//! ```
//!
//! Curves may be 2-D (z = 0) or 3-D; weights default to 1. Knots must number
//! control points + degree + 1, be non-decreasing and have a non-empty domain; weights must be
//! positive and the degree at least 1. `points` rows pick two (or three) `columns` as
//! coordinates and are fitted by least squares (Piegl & Tiller §9.4.1: chord-length
//! parameters, averaged knots, end points interpolated); the fit reports its maximum and RMS
//! distance from the points. Evaluation and basis functions are curvo's; the fit's normal
//! equations are the project's own (nalgebra).

use curvo::prelude::{KnotVector, NurbsCurve3D, NurbsSurface3D};
use nalgebra::{DMatrix, Point4, Vector3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Invalid NURBS input, naming the file (or entity) and the field.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NurbsError {
    #[error("{what}: degree {degree} must be at least 1")]
    Degree { what: String, degree: usize },
    #[error("{what}: {count} control points are too few for degree {degree}")]
    TooFewPoints {
        what: String,
        count: usize,
        degree: usize,
    },
    #[error("{what}: {got} knots, expected control points + degree + 1 = {expected}")]
    KnotCount {
        what: String,
        got: usize,
        expected: usize,
    },
    #[error("{what}: knot {index} ({value}) is smaller than the one before it")]
    KnotOrder {
        what: String,
        index: usize,
        value: f64,
    },
    #[error("{what}: the knot domain is empty")]
    EmptyDomain { what: String },
    #[error("{what}: weight {index} is {value}; weights must be positive")]
    Weight {
        what: String,
        index: usize,
        value: f64,
    },
    #[error("{what}: {detail}")]
    Shape { what: String, detail: String },
    #[error("{path}: {detail}")]
    Read { path: PathBuf, detail: String },
}

/// A validated NURBS curve in 3-D (2-D input has z = 0).
#[derive(Debug, Clone)]
pub struct Curve {
    curve: NurbsCurve3D<f64>,
}

/// Point-fit quality: distances from the given points to the fitted curve (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitReport {
    pub points: usize,
    pub control_points: usize,
    pub max_error: f64,
    pub rms_error: f64,
}

/// A validated NURBS surface.
#[derive(Debug, Clone)]
pub struct Surface {
    surface: NurbsSurface3D<f64>,
}

fn check_knots(what: &str, degree: usize, count: usize, knots: &[f64]) -> Result<(), NurbsError> {
    let what = what.to_string();
    if degree < 1 {
        return Err(NurbsError::Degree { what, degree });
    }
    if count <= degree {
        return Err(NurbsError::TooFewPoints {
            what,
            count,
            degree,
        });
    }
    if knots.len() != count + degree + 1 {
        return Err(NurbsError::KnotCount {
            what,
            got: knots.len(),
            expected: count + degree + 1,
        });
    }
    if let Some(i) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1] || !knots[i].is_finite()) {
        return Err(NurbsError::KnotOrder {
            what,
            index: i,
            value: knots[i],
        });
    }
    if knots[count] <= knots[degree] {
        return Err(NurbsError::EmptyDomain { what });
    }
    Ok(())
}

fn check_weights<'a>(what: &str, w: impl Iterator<Item = &'a f64>) -> Result<(), NurbsError> {
    for (index, &value) in w.enumerate() {
        if !(value > 0.0 && value.is_finite()) {
            return Err(NurbsError::Weight {
                what: what.to_string(),
                index,
                value,
            });
        }
    }
    Ok(())
}

fn point3(what: &str, p: &[f64]) -> Result<Vector3<f64>, NurbsError> {
    match p.len() {
        2 if p.iter().all(|v| v.is_finite()) => Ok(Vector3::new(p[0], p[1], 0.0)),
        3 if p.iter().all(|v| v.is_finite()) => Ok(Vector3::new(p[0], p[1], p[2])),
        _ => Err(NurbsError::Shape {
            what: what.to_string(),
            detail: format!("control point {p:?} must have 2 or 3 finite coordinates"),
        }),
    }
}

impl Curve {
    /// A curve from degree, knots, control points and optional weights; `what` names it in
    /// errors.
    pub fn new(
        what: &str,
        degree: usize,
        knots: Vec<f64>,
        points: &[Vec<f64>],
        weights: Option<&[f64]>,
    ) -> Result<Self, NurbsError> {
        check_knots(what, degree, points.len(), &knots)?;
        let ones = vec![1.0; points.len()];
        let weights = weights.unwrap_or(&ones);
        if weights.len() != points.len() {
            return Err(NurbsError::Shape {
                what: what.to_string(),
                detail: format!(
                    "{} weights for {} control points",
                    weights.len(),
                    points.len()
                ),
            });
        }
        check_weights(what, weights.iter())?;
        let mut control = Vec::with_capacity(points.len());
        for (p, &w) in points.iter().zip(weights) {
            let p = point3(what, p)?;
            control.push(Point4::new(w * p.x, w * p.y, w * p.z, w));
        }
        let curve =
            NurbsCurve3D::try_new(degree, control, knots).map_err(|e| NurbsError::Shape {
                what: what.to_string(),
                detail: e.to_string(),
            })?;
        Ok(Curve { curve })
    }

    /// The same curve moved by (dx, dy) in its plane.
    pub fn translated(&self, dx: f64, dy: f64) -> Self {
        let mut curve = self.curve.clone();
        for p in curve.control_points_iter_mut() {
            let w = p.w;
            p.x += dx * w;
            p.y += dy * w;
        }
        Curve { curve }
    }

    /// Parameter domain [u₀, u₁].
    pub fn domain(&self) -> (f64, f64) {
        self.curve.knots_domain()
    }

    pub fn degree(&self) -> usize {
        self.curve.degree()
    }

    /// c(u).
    pub fn point(&self, u: f64) -> Vector3<f64> {
        self.curve.point_at(u).coords
    }

    /// c(u), c'(u), c''(u).
    pub fn derivatives(&self, u: f64) -> [Vector3<f64>; 3] {
        let d = self.curve.rational_derivatives(u, 2);
        [d[0], d[1], d[2]]
    }

    /// Arc length by Gauss quadrature on each knot span (m).
    pub fn length(&self) -> f64 {
        self.arc_table(1).last().map(|v| v.1).unwrap_or(0.0)
    }

    /// Knot-span breakpoints of the domain (distinct knots within it).
    pub fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        let mut out = vec![a];
        for &k in self.curve.knots().iter() {
            if k > *out.last().expect("non-empty") && k < b {
                out.push(k);
            }
        }
        out.push(b);
        out
    }

    /// Cumulative arc length at `per_span` + 1 equally spaced parameters in each knot span:
    /// (u, s(u)).
    fn arc_table(&self, per_span: usize) -> Vec<(f64, f64)> {
        let bp = self.breakpoints();
        let mut table = vec![(bp[0], 0.0)];
        let mut s = 0.0;
        for w in bp.windows(2) {
            for j in 0..per_span {
                let a = w[0] + (w[1] - w[0]) * j as f64 / per_span as f64;
                let b = w[0] + (w[1] - w[0]) * (j + 1) as f64 / per_span as f64;
                for (u, wt) in icada_solver::quadrature::gauss_legendre(8, a, b) {
                    s += wt * self.derivatives(u)[1].norm();
                }
                table.push((b, s));
            }
        }
        table
    }

    /// Parameters at which the arc length is s_k·L for the given fractions s_k ∈ [0, 1]
    /// (Newton on s(u) from a tabulated start).
    pub fn parameters_at_length_fractions(&self, fractions: &[f64]) -> Vec<f64> {
        let table = self.arc_table(8);
        let total = table.last().expect("non-empty").1;
        fractions
            .iter()
            .map(|&f| {
                let target = f.clamp(0.0, 1.0) * total;
                let i = table
                    .partition_point(|e| e.1 < target)
                    .clamp(1, table.len() - 1);
                let (u0, s0) = table[i - 1];
                let mut u = u0;
                let mut s = s0;
                for _ in 0..30 {
                    let ds = self.derivatives(u)[1].norm();
                    let du = (target - s) / ds;
                    let next = (u + du).clamp(table[0].0, table[table.len() - 1].0);
                    s += icada_solver::quadrature::gauss_legendre(8, u, next)
                        .iter()
                        .map(|&(x, w)| w * self.derivatives(x)[1].norm())
                        .sum::<f64>();
                    u = next;
                    if du.abs() < 1e-15 * (1.0 + u.abs()) {
                        break;
                    }
                }
                u
            })
            .collect()
    }

    /// Closest parameter to `p` by Newton on (c − p)·c' = 0 from the best of a sampled start.
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        let (a, b) = self.domain();
        let samples = 16 * (self.curve.control_points().len() + 1);
        let mut best = (f64::INFINITY, a);
        for i in 0..=samples {
            let u = a + (b - a) * i as f64 / samples as f64;
            let d = (self.point(u) - p).norm_squared();
            if d < best.0 {
                best = (d, u);
            }
        }
        self.closest_parameter_from(p, best.1)
    }

    /// Closest parameter to `p` by Newton from the guess `u`.
    pub fn closest_parameter_from(&self, p: &Vector3<f64>, mut u: f64) -> f64 {
        let (a, b) = self.domain();
        for _ in 0..50 {
            let [c, d1, d2] = self.derivatives(u);
            let r = c - p;
            let g = r.dot(&d1);
            let h = d1.dot(&d1) + r.dot(&d2);
            if h <= 0.0 {
                break;
            }
            let next = (u - g / h).clamp(a, b);
            let done = (next - u).abs() < 1e-15 * (b - a);
            u = next;
            if done {
                break;
            }
        }
        u
    }

    /// Distance from `p` to the curve (m).
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        (self.point(self.closest_parameter(p)) - p).norm()
    }

    /// Least-squares fit of a degree-`degree` curve with `count` control points to `points`
    /// (Piegl & Tiller §9.4.1), end points interpolated.
    pub fn fit(
        what: &str,
        points: &[Vector3<f64>],
        count: usize,
        degree: usize,
    ) -> Result<(Self, FitReport), NurbsError> {
        let m = points.len();
        let shape = |detail: String| NurbsError::Shape {
            what: what.to_string(),
            detail,
        };
        if degree < 1 {
            return Err(NurbsError::Degree {
                what: what.to_string(),
                degree,
            });
        }
        if count <= degree || count > m {
            return Err(shape(format!(
                "{count} control points for {m} points of degree {degree}: need degree < count ≤ points"
            )));
        }
        // Chord-length parameters.
        let mut ubar = vec![0.0; m];
        for k in 1..m {
            ubar[k] = ubar[k - 1] + (points[k] - points[k - 1]).norm();
        }
        let total = ubar[m - 1];
        if total <= 0.0 || !total.is_finite() {
            return Err(shape("the points do not span a curve".into()));
        }
        ubar.iter_mut().for_each(|u| *u /= total);
        let n = count - 1;
        let mut knots = vec![0.0; degree + 1];
        let d = (m as f64) / (n - degree + 1) as f64;
        for j in 1..=(n - degree) {
            let i = (j as f64 * d).floor() as usize;
            let alpha = j as f64 * d - i as f64;
            knots.push((1.0 - alpha) * ubar[i - 1] + alpha * ubar[i]);
        }
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        let kv = KnotVector::new(knots.clone());
        let basis = |u: f64| {
            let span = kv.find_knot_span_index(n, degree, u);
            let b = kv.basis_functions(span, u, degree);
            let mut row = vec![0.0; count];
            for (j, v) in b.into_iter().enumerate() {
                row[span - degree + j] = v;
            }
            row
        };
        let mut control = vec![points[0]; count];
        control[n] = points[m - 1];
        if count > 2 {
            let inner = count - 2;
            let mut a = DMatrix::<f64>::zeros(m - 2, inner);
            let mut rhs = DMatrix::<f64>::zeros(m - 2, 3);
            for k in 1..m - 1 {
                let row = basis(ubar[k]);
                let mut r = points[k] - row[0] * points[0] - row[n] * points[m - 1];
                for j in 0..inner {
                    a[(k - 1, j)] = row[j + 1];
                }
                for c in 0..3 {
                    rhs[(k - 1, c)] = r[c];
                    r[c] = 0.0;
                }
            }
            let normal = a.transpose() * &a;
            let solved = normal
                .cholesky()
                .ok_or_else(|| shape("the fit's normal equations are singular".into()))?
                .solve(&(a.transpose() * rhs));
            for j in 0..inner {
                control[j + 1] = Vector3::new(solved[(j, 0)], solved[(j, 1)], solved[(j, 2)]);
            }
        }
        let rows: Vec<Vec<f64>> = control.iter().map(|p| vec![p.x, p.y, p.z]).collect();
        let curve = Curve::new(what, degree, knots, &rows, None)?;
        let d: Vec<f64> = points.iter().map(|p| curve.distance(p)).collect();
        let report = FitReport {
            points: m,
            control_points: count,
            max_error: d.iter().cloned().fold(0.0, f64::max),
            rms_error: (d.iter().map(|v| v * v).sum::<f64>() / m as f64).sqrt(),
        };
        Ok((curve, report))
    }
}

impl Surface {
    /// A surface from degrees, knots, a grid of control points (rows along u) and optional
    /// weights.
    pub fn new(
        what: &str,
        degree: [usize; 2],
        knots: [Vec<f64>; 2],
        points: &[Vec<Vec<f64>>],
        weights: Option<&[Vec<f64>]>,
    ) -> Result<Self, NurbsError> {
        let nu = points.len();
        let nv = points.first().map(|r| r.len()).unwrap_or(0);
        if points.iter().any(|r| r.len() != nv) {
            return Err(NurbsError::Shape {
                what: what.to_string(),
                detail: "control point rows differ in length".into(),
            });
        }
        check_knots(&format!("{what} (u)"), degree[0], nu, &knots[0])?;
        check_knots(&format!("{what} (v)"), degree[1], nv, &knots[1])?;
        let mut control = Vec::with_capacity(nu);
        for (i, row) in points.iter().enumerate() {
            let wrow: Vec<f64> = match weights {
                Some(w) => w.get(i).cloned().unwrap_or_default(),
                None => vec![1.0; nv],
            };
            if wrow.len() != nv {
                return Err(NurbsError::Shape {
                    what: what.to_string(),
                    detail: format!("weight row {i} has {} entries for {nv} points", wrow.len()),
                });
            }
            check_weights(what, wrow.iter())?;
            let mut out = Vec::with_capacity(nv);
            for (p, &w) in row.iter().zip(&wrow) {
                let p = point3(what, p)?;
                out.push(Point4::new(w * p.x, w * p.y, w * p.z, w));
            }
            control.push(out);
        }
        let [ku, kv] = knots;
        Ok(Surface {
            surface: NurbsSurface3D::new(degree[0], degree[1], ku, kv, control),
        })
    }

    /// ((u₀, u₁), (v₀, v₁)).
    pub fn domain(&self) -> ((f64, f64), (f64, f64)) {
        self.surface.knots_domain()
    }

    /// X, X_u, X_v at (u, v).
    pub fn derivatives(&self, u: f64, v: f64) -> [Vector3<f64>; 3] {
        let d = self.surface.rational_derivatives(u, v, 1);
        [d[0][0], d[1][0], d[0][1]]
    }
}

/// Any geometry a JSON file may hold.
#[derive(Debug, Clone)]
pub enum Geometry {
    Curve(Curve),
    Surface(Surface),
    Fitted(Curve, FitReport),
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum GeometryJson {
    Curve {
        degree: usize,
        knots: Vec<f64>,
        control_points: Vec<Vec<f64>>,
        weights: Option<Vec<f64>>,
    },
    Surface {
        degree: [usize; 2],
        knots: [Vec<f64>; 2],
        control_points: Vec<Vec<Vec<f64>>>,
        weights: Option<Vec<Vec<f64>>>,
    },
    Points {
        points: Vec<Vec<f64>>,
        columns: Option<Vec<usize>>,
        control_points: usize,
        degree: Option<usize>,
    },
}

/// Picks `columns` of each row as (x, y[, z]).
pub fn select_columns(
    what: &str,
    rows: &[Vec<f64>],
    columns: &[usize],
) -> Result<Vec<Vector3<f64>>, NurbsError> {
    if !(2..=3).contains(&columns.len()) {
        return Err(NurbsError::Shape {
            what: what.into(),
            detail: "columns must name 2 or 3 coordinates".into(),
        });
    }
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let mut p = Vector3::zeros();
            for (k, &c) in columns.iter().enumerate() {
                p[k] = *r
                    .get(c)
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| NurbsError::Shape {
                        what: what.into(),
                        detail: format!("point {i} has no finite column {c}"),
                    })?;
            }
            Ok(p)
        })
        .collect()
}

impl Geometry {
    /// Parses the JSON text of a geometry; `what` names it in errors.
    pub fn from_json(what: &str, text: &str) -> Result<Self, NurbsError> {
        let g: GeometryJson = serde_json::from_str(text).map_err(|e| NurbsError::Shape {
            what: what.into(),
            detail: e.to_string(),
        })?;
        Ok(match g {
            GeometryJson::Curve {
                degree,
                knots,
                control_points,
                weights,
            } => Geometry::Curve(Curve::new(
                what,
                degree,
                knots,
                &control_points,
                weights.as_deref(),
            )?),
            GeometryJson::Surface {
                degree,
                knots,
                control_points,
                weights,
            } => Geometry::Surface(Surface::new(
                what,
                degree,
                knots,
                &control_points,
                weights.as_deref(),
            )?),
            GeometryJson::Points {
                points,
                columns,
                control_points,
                degree,
            } => {
                let columns = columns.unwrap_or_else(|| vec![0, 1]);
                let pts = select_columns(what, &points, &columns)?;
                let (c, r) = Curve::fit(what, &pts, control_points, degree.unwrap_or(3))?;
                Geometry::Fitted(c, r)
            }
        })
    }

    /// Reads a geometry file.
    pub fn read(path: &Path) -> Result<Self, NurbsError> {
        let text = std::fs::read_to_string(path).map_err(|e| NurbsError::Read {
            path: path.to_path_buf(),
            detail: e.to_string(),
        })?;
        Geometry::from_json(&path.display().to_string(), &text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quarter_circle() -> Curve {
        let w = std::f64::consts::FRAC_1_SQRT_2;
        Curve::new(
            "arc",
            2,
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            &[vec![1.0, 0.0], vec![1.0, 1.0], vec![0.0, 1.0]],
            Some(&[1.0, w, 1.0]),
        )
        .unwrap()
    }

    #[test]
    fn rational_quadratic_is_an_exact_circle() {
        let c = quarter_circle();
        for i in 0..=10 {
            let p = c.point(i as f64 / 10.0);
            assert!((p.norm() - 1.0).abs() < 1e-14);
        }
        assert!((c.length() - std::f64::consts::FRAC_PI_2).abs() < 1e-10);
        let u = c.parameters_at_length_fractions(&[0.5])[0];
        let p = c.point(u);
        assert!((p.x - p.y).abs() < 1e-12, "{p}");
        let q = Vector3::new(2.0, 2.0, 0.0);
        assert!((c.distance(&q) - (8f64.sqrt() - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn invalid_input_names_the_field() {
        let pts = [vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]];
        let e = Curve::new("c", 2, vec![0.0, 0.0, 1.0, 1.0, 1.0], &pts, None).unwrap_err();
        assert!(
            matches!(e, NurbsError::KnotCount { expected: 6, .. }),
            "{e}"
        );
        let e = Curve::new("c", 2, vec![0.0, 0.0, 0.0, 1.0, 0.5, 1.0], &pts, None).unwrap_err();
        assert!(matches!(e, NurbsError::KnotOrder { index: 4, .. }), "{e}");
        let e = Curve::new("c", 0, vec![0.0; 4], &pts, None).unwrap_err();
        assert!(matches!(e, NurbsError::Degree { .. }));
        let e = Curve::new(
            "c",
            2,
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            &pts,
            Some(&[1.0, -2.0, 1.0]),
        )
        .unwrap_err();
        assert!(matches!(e, NurbsError::Weight { index: 1, .. }));
        let e = Curve::new("c", 2, vec![1.0; 6], &pts, None).unwrap_err();
        assert!(matches!(e, NurbsError::EmptyDomain { .. }));
        let e = Geometry::from_json("g.json", r#"{"type":"curve","degree":1}"#).unwrap_err();
        assert!(e.to_string().starts_with("g.json: missing field"), "{e}");
    }

    #[test]
    fn fit_of_circle_points_converges_with_control_points() {
        let pts: Vec<Vector3<f64>> = (0..=60)
            .map(|i| {
                let t = std::f64::consts::PI * i as f64 / 60.0;
                Vector3::new(t.cos(), t.sin(), 0.0)
            })
            .collect();
        let (_, coarse) = Curve::fit("half circle", &pts, 6, 3).unwrap();
        let (c, fine) = Curve::fit("half circle", &pts, 12, 3).unwrap();
        assert!(
            fine.max_error < 0.1 * coarse.max_error,
            "{coarse:?} {fine:?}"
        );
        assert!(fine.max_error < 1e-4);
        assert!((c.point(0.0) - pts[0]).norm() < 1e-14);
    }

    #[test]
    fn surface_derivatives_match_finite_differences() {
        let s = Surface::new(
            "patch",
            [2, 1],
            [vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0], vec![0.0, 0.0, 1.0, 1.0]],
            &[
                vec![vec![0.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
                vec![vec![1.0, 0.0, 0.5], vec![1.0, 1.0, 0.7]],
                vec![vec![2.0, 0.0, 0.0], vec![2.0, 1.0, 0.1]],
            ],
            Some(&[vec![1.0, 1.0], vec![0.8, 0.9], vec![1.0, 1.0]]),
        )
        .unwrap();
        let (u, v, h) = (0.37, 0.61, 1e-6);
        let [_, xu, xv] = s.derivatives(u, v);
        let fu = (s.derivatives(u + h, v)[0] - s.derivatives(u - h, v)[0]) / (2.0 * h);
        let fv = (s.derivatives(u, v + h)[0] - s.derivatives(u, v - h)[0]) / (2.0 * h);
        assert!((fu - xu).norm() < 1e-7 && (fv - xv).norm() < 1e-7);
    }
}
