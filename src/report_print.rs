//! The human-readable tables of `icada validate` and `icada inspect` (their `--json`
//! forms are the reports themselves).

/// `icada validate`'s table: per result the value, the reference, the relative error and
/// pass or fail against the case's tolerance.
pub fn print_validation(report: &icada_validation::ValidationReport) {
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
            let verdict = match (r.passed, r.tolerance) {
                (Some(true), Some(tol)) => format!(" ≤ {tol:.0e} pass"),
                (Some(false), Some(tol)) => format!(" > {tol:.0e} FAIL"),
                (Some(false), None) => " FAIL".to_string(),
                _ => String::new(),
            };
            let extra = match (&r.error, r.relative_error) {
                (Some(e), _) => format!("  FAIL error: {e}"),
                (None, Some(rel)) => format!("  rel.err {rel:.1e}{verdict}"),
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

pub fn print_inspection(s: &crate::package_io::Inspection) {
    println!(
        "{} (package format {}, hash {})",
        s.model,
        s.format_version,
        &s.content_hash[..16]
    );
    println!("  total mass {:.6} kg", s.total_mass);
    for b in &s.bodies {
        let visuals = match b.visuals {
            0 => String::new(),
            n => format!(", {n} visual shape{}", if n == 1 { "" } else { "s" }),
        };
        println!(
            "  body {:<20} {:<24} {:.6} kg{visuals}",
            b.name, b.kind, b.mass
        );
    }
    for j in &s.joints {
        println!(
            "  joint {:<19} {:<12} {} -> {}",
            j.name, j.kind, j.parent, j.child
        );
    }
    if s.joints.len() > 1 {
        println!(
            "  joints by kind: {}",
            tally(s.joints.iter().map(|j| j.kind.as_str()))
        );
    }
    if s.springs.len() > 1 {
        println!(
            "  spring-dampers and bushings by kind: {}",
            tally(s.springs.iter().map(|sp| sp.kind.as_str()))
        );
    }
    for sp in &s.springs {
        println!(
            "  spring {:<18} {:<12} {} -> {}  k {}, c {}",
            sp.name,
            sp.kind,
            sp.parent,
            sp.child,
            exponents(&sp.stiffness),
            exponents(&sp.damping)
        );
    }
    for c in &s.contacts {
        println!(
            "  contact {:<17} {} points on a {}  k {:.4e}, c {:.4e}, μ {}, v_s {:.1e}",
            c.name,
            c.points,
            c.ground,
            c.law.stiffness,
            c.law.damping,
            c.law.friction,
            c.law.slip_velocity
        );
    }
    for d in &s.drives {
        println!(
            "  drive {:<19} torque {:.4e} N m about joint {}",
            d.name, d.torque, d.joint
        );
    }
    for t in &s.brush_tires {
        println!(
            "  brush tire {:<14} on {} r {} m, k {:.4e} N/m, μ {}, C {:.4e} N",
            t.name, t.body, t.radius, t.radial_stiffness, t.friction, t.slip_stiffness
        );
    }
    for d in &s.radial_dampers {
        println!(
            "  radial damping {:<10} {} elements against rim {}, c {:.4e} N s/m³",
            d.name, d.elements, d.rim, d.damping
        );
    }
    for (k, n) in &s.elements {
        println!("  elements {k}: {n}");
    }
    println!(
        "  coordinates: {} full, {} independent, {} fixed",
        s.coordinates.full, s.coordinates.independent, s.coordinates.fixed
    );
    let l = &s.linear_constraints;
    println!(
        "  linear constraints: {} equations, rank {}, {} redundant, |C_p B| {:.1e}, {}",
        l.equations,
        l.rank,
        l.redundant,
        l.max_cb,
        if l.eliminated {
            "eliminated"
        } else {
            "kept with multipliers"
        }
    );
    for (k, n) in &l.by_kind {
        println!("    {k}: {n}");
    }
    for (row, owner) in &l.redundant_rows {
        println!("    redundant row {row} ({owner})");
    }
    println!(
        "  nonlinear constraints: {}",
        s.nonlinear_constraints.equations
    );
    for (k, n) in &s.nonlinear_constraints.by_kind {
        println!("    {k}: {n}");
    }
    for d in &s.discontinuities {
        println!(
            "  discontinuity at {:?}: {:.4} rad between {}",
            d.location,
            d.angle,
            d.elements.join(", ")
        );
    }
    for f in &s.ffr_bodies {
        let axes = ["x", "y", "z", "rx", "ry", "rz"];
        let conditions: Vec<String> = f
            .conditions
            .iter()
            .map(|&(n, c)| format!("{n}.{}", axes[c]))
            .collect();
        println!(
            "  ffr body {}: {} frame nodes, {} beam elements, {} nodal coordinates -> {} modes, {:.6} kg",
            f.name,
            f.frame_nodes,
            f.beam_elements,
            f.coordinates,
            f.frequencies.len(),
            f.mass
        );
        if f.reference_frame == "mean-axis" {
            println!("    reference frame: mean axes (Tisserand; free-free elastic modes)");
        } else {
            println!("    reference conditions: {}", conditions.join(" "));
        }
        let freqs: Vec<String> = f
            .frequencies
            .iter()
            .zip(&f.damping)
            .map(|(h, z)| format!("{h:.3} Hz ({:.0} %)", 100.0 * z))
            .collect();
        println!("    modes: {}", freqs.join(", "));
    }
    for t in &s.tires {
        println!(
            "  tire {} ({}): {} x {} = {} elements, {:.6} kg, {} grooved",
            t.name, t.kind, t.around, t.across, t.elements, t.mass, t.grooved_elements
        );
        if let (Some(max), Some(rms)) = (t.fit_max_error, t.fit_rms_error) {
            println!("    profile fit: max {max:.3e} m, rms {rms:.3e} m");
        }
        if t.max_surface_distance.is_finite() {
            println!(
                "    mid-surface vs exact: max {:.3e} m, mean {:.3e} m",
                t.max_surface_distance, t.mean_surface_distance
            );
        }
        println!(
            "    volume: ANCF {:.6e} m3, exact {:.6e} m3, error {:+.3e}",
            t.ancf_volume, t.exact_volume, t.volume_error
        );
    }
    for p in &s.pressures {
        println!(
            "  {}: {:.4e} Pa on {} elements",
            p.name, p.pressure, p.elements
        );
    }
}

/// Values as `1.0000e4` (one) or `[1.0000e4, …]` (several).
fn exponents(values: &[f64]) -> String {
    let each: Vec<String> = values.iter().map(|x| format!("{x:.4e}")).collect();
    match each.as_slice() {
        [one] => one.clone(),
        _ => format!("[{}]", each.join(", ")),
    }
}

/// `kind count` pairs in order of first appearance: `revolute 20, spherical 16`.
fn tally<'a>(kinds: impl Iterator<Item = &'a str>) -> String {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for k in kinds {
        match counts.iter_mut().find(|(name, _)| *name == k) {
            Some((_, n)) => *n += 1,
            None => counts.push((k, 1)),
        }
    }
    counts
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}
