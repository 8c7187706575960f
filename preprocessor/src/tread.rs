//! Localized surface geometry on plate elements: tread grooves and protrusions by
//! *trimming* or *overlapping* (thesis ch. 3, He, Patel & Shabana 2017), with the
//! ANCF-to-NURBS parameter mapping of §3.3.2 and global-domain (eq. 16) or subdomain
//! (eq. 17) Gauss integration. The result is an explicit quadrature rule per element
//! (`PlateSpec::rule`), so the mass matrix (still constant) and the elastic forces include
//! the feature.
//!
//! A feature spans η ∈ [η_a, η_b] of an element (η = y/w) and runs along x. Its shape is a
//! NURBS curve c(u) = (g, d): g ∈ [0, 1] across the feature, d the depth (or height) as a
//! fraction of `amplitude`. At an integration abscissa η the mapping of §3.3.2 is
//! Step 1: g = ḡ_a + (η − η_a)/(η_b − η_a)(ḡ_b − ḡ_a); Step 2: u₀ = g (on the normalized
//! domain); Step 3–4: Newton u ← u − (Bᵀc(u) − g)/(Bᵀc′(u)) with B = [1 0]ᵀ to |Δu| < ε;
//! Step 5: d = c_d(u). Step 6: the thickness interval in ζ = z/t becomes
//! trimming a bottom feature  [−½ + a d, ½],   trimming a top feature    [−½, ½ − a d],
//! overlapping a top feature  [−½, ½ + a d],   overlapping a bottom one  [−½ − a d, ½],
//! with a = amplitude/t, and Gauss points and weights are laid in it. Overlapping extends the
//! element's own position field r̄ + z r_z past the surface; in the reference configuration
//! r_z is the unit normal, so this is eq. 15's r̄ + h n there, and the added material then
//! deforms with the element (Step 7).
//!
//! Global-domain integration puts n_g Gauss abscissae on η ∈ [0, 1] whatever the feature;
//! the subdomain method splits η at the feature edges and each feature into `subdomains`
//! pieces, with n̄ points in each, so no Gauss rule straddles the slope jump at a groove
//! edge. This module is the project's own.

use crate::nurbs::Curve;
use icada_solver::elements::RulePoint;
use icada_solver::quadrature::gauss_legendre;

/// Which surface a feature is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// z = +t/2 (the tread side of a tire).
    Top,
    /// z = −t/2.
    Bottom,
}

/// How a feature changes the element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Remove material: the thickness domain is trimmed (a groove).
    Trim,
    /// Add material along the normal (a protrusion, eq. 15).
    Overlap,
}

/// A feature's cross-section shape: c(u) = (g, d) with g from 0 to 1 across it.
#[derive(Debug, Clone)]
pub struct Shape {
    pub curve: Curve,
}

impl Shape {
    /// d at the across coordinate g ∈ [0, 1]: Steps 2–5 of §3.3.2.
    pub fn depth_at(&self, g: f64) -> f64 {
        let (u0, u1) = self.curve.domain();
        let mut u = u0 + g.clamp(0.0, 1.0) * (u1 - u0);
        for _ in 0..50 {
            let [c, d, _] = self.curve.derivatives(u);
            if d.x.abs() < 1e-300 {
                break;
            }
            let next = (u - (c.x - g) / d.x).clamp(u0, u1);
            let step = (next - u).abs();
            u = next;
            if step < 1e-14 * (u1 - u0) {
                break;
            }
        }
        self.curve.point(u).y
    }
}

/// One feature on one element.
#[derive(Debug, Clone)]
pub struct Feature {
    pub shape: Shape,
    pub side: Side,
    pub method: Method,
    /// Depth or height at d = 1, as a fraction of the thickness.
    pub amplitude: f64,
    /// Element η range [η_a, η_b] ⊂ [0, 1] the feature covers here.
    pub eta: (f64, f64),
    /// The range of g that range maps to (a feature cut by the element edge covers part).
    pub g: (f64, f64),
}

impl Feature {
    fn g_at(&self, eta: f64) -> f64 {
        let f = (eta - self.eta.0) / (self.eta.1 - self.eta.0);
        self.g.0 + f * (self.g.1 - self.g.0)
    }
}

/// Quadrature choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integration {
    /// Eq. 16: `points` Gauss abscissae on η ∈ [0, 1].
    Global { points: usize },
    /// Eq. 17: `points` per subdomain; each feature split into `subdomains`.
    Subdomain { points: usize, subdomains: usize },
}

/// The ζ interval of the material at η.
pub fn thickness_interval(features: &[Feature], eta: f64) -> (f64, f64) {
    let (mut lo, mut hi): (f64, f64) = (-0.5, 0.5);
    for f in features {
        if eta < f.eta.0 || eta > f.eta.1 {
            continue;
        }
        let a = f.amplitude * f.shape.depth_at(f.g_at(eta));
        match (f.method, f.side) {
            (Method::Trim, Side::Bottom) => lo = lo.max(-0.5 + a),
            (Method::Trim, Side::Top) => hi = hi.min(0.5 - a),
            (Method::Overlap, Side::Top) => hi = hi.max(0.5 + a),
            (Method::Overlap, Side::Bottom) => lo = lo.min(-0.5 - a),
        }
    }
    (lo, hi.max(lo))
}

/// The η abscissae and weights of an integration choice.
pub fn eta_rule(features: &[Feature], integration: Integration) -> Vec<(f64, f64)> {
    match integration {
        Integration::Global { points } => gauss_legendre(points, 0.0, 1.0),
        Integration::Subdomain { points, subdomains } => {
            let mut cuts = vec![0.0, 1.0];
            for f in features {
                for k in 0..=subdomains.max(1) {
                    let e = f.eta.0 + (f.eta.1 - f.eta.0) * k as f64 / subdomains.max(1) as f64;
                    cuts.push(e.clamp(0.0, 1.0));
                }
            }
            cuts.sort_by(f64::total_cmp);
            cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
            cuts.windows(2)
                .flat_map(|w| gauss_legendre(points, w[0], w[1]))
                .collect()
        }
    }
}

/// Explicit element rule: `x_points` Gauss points along ξ, the η rule of `integration`, and
/// `z_points` Gauss points in each ζ interval; weights are fractions of the parameter
/// volume l·w·t.
pub fn element_rule(
    features: &[Feature],
    integration: Integration,
    x_points: usize,
    z_points: usize,
) -> Vec<RulePoint> {
    let xs = gauss_legendre(x_points, 0.0, 1.0);
    let mut rule = Vec::new();
    for (eta, w_eta) in eta_rule(features, integration) {
        let (lo, hi) = thickness_interval(features, eta);
        if hi <= lo {
            continue;
        }
        let zs = gauss_legendre(z_points, lo, hi);
        for &(xi, w_xi) in &xs {
            for &(z, w_z) in &zs {
                rule.push(([xi, eta, z], w_xi * w_eta * w_z));
            }
        }
    }
    rule
}

/// A groove or rib across a tire (or any structured plate mesh): the g ∈ [0, 1] span is the
/// arc-length range [s_a, s_b] (m) across the columns.
#[derive(Debug, Clone)]
pub struct Band {
    pub shape: Shape,
    pub side: Side,
    pub method: Method,
    /// Depth or height at d = 1 (m).
    pub amplitude: f64,
    /// Arc-length range across the mesh (m).
    pub span: (f64, f64),
}

/// Features a band makes on a column of elements spanning [s0, s0 + w] (m) across, with
/// thickness t; None when it misses the column.
pub fn band_on_column(band: &Band, s0: f64, w: f64, t: f64) -> Option<Feature> {
    let (a, b) = band.span;
    let (lo, hi) = (a.max(s0), b.min(s0 + w));
    if hi - lo <= 1e-12 * w {
        return None;
    }
    Some(Feature {
        shape: band.shape.clone(),
        side: band.side,
        method: band.method,
        amplitude: band.amplitude / t,
        eta: ((lo - s0) / w, (hi - s0) / w),
        g: ((lo - a) / (b - a), (hi - a) / (b - a)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rectangular groove (d = 1 across) is integrated exactly by subdomains.
    fn flat_shape() -> Shape {
        Shape {
            curve: Curve::new(
                "flat",
                1,
                vec![0.0, 0.0, 1.0, 1.0],
                &[vec![0.0, 1.0], vec![1.0, 1.0]],
                None,
            )
            .unwrap(),
        }
    }

    #[test]
    fn rectangular_groove_volume_is_exact_with_subdomains() {
        let f = Feature {
            shape: flat_shape(),
            side: Side::Bottom,
            method: Method::Trim,
            amplitude: 0.4,
            eta: (0.3, 0.5),
            g: (0.0, 1.0),
        };
        let integ = Integration::Subdomain {
            points: 2,
            subdomains: 1,
        };
        let rule = element_rule(std::slice::from_ref(&f), integ, 2, 2);
        let v: f64 = rule.iter().map(|p| p.1).sum();
        assert!((v - (1.0 - 0.2 * 0.4)).abs() < 1e-14, "{v}");
        let over = Feature {
            method: Method::Overlap,
            side: Side::Top,
            ..f
        };
        let v: f64 = element_rule(&[over], integ, 2, 2).iter().map(|p| p.1).sum();
        assert!((v - (1.0 + 0.2 * 0.4)).abs() < 1e-14, "{v}");
    }

    #[test]
    fn mapping_inverts_a_curved_shape() {
        // c(u) = (u², 4u(1 − u)): d at g is 4√g(1 − √g).
        let s = Shape {
            curve: Curve::new(
                "bump",
                2,
                vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
                &[vec![0.0, 0.0], vec![0.0, 2.0], vec![1.0, 0.0]],
                None,
            )
            .unwrap(),
        };
        for g in [0.04f64, 0.25, 0.5, 0.81] {
            let r = g.sqrt();
            assert!((s.depth_at(g) - 4.0 * r * (1.0 - r)).abs() < 1e-12);
        }
    }
}
