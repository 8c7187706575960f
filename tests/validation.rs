//! Validation against the thesis tables (chapter 4) and beam theory, through the same
//! runner as `icada validate`.

use icada::validate::run_one;
use icada_samples::{cases, Case};

fn case(name: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name == name)
        .expect("case exists")
}

/// Every run of `source` reproduces its published value within the run's tolerance.
fn assert_table(case_name: &str, source: &str) {
    let c = case(case_name);
    let runs: Vec<_> = c.runs.iter().filter(|r| r.source == source).collect();
    assert!(!runs.is_empty(), "no runs cite {source}");
    for run in runs {
        let r = run_one(&c, run);
        let value = r.value.unwrap_or_else(|| {
            panic!(
                "{} {} {:?} failed: {:?}",
                r.formulation, r.element, r.elements, r.error
            )
        });
        let reference = run.reference.expect("tabulated");
        let tol = run.tolerance.expect("tabulated runs carry a tolerance");
        let rel = ((value - reference) / reference).abs();
        assert!(
            rel <= tol,
            "{source}: {} {} plane {:?}, {:?} elements: {value:.10} vs {reference} (rel {rel:.2e} > {tol:.0e})",
            r.formulation,
            r.element,
            r.plane,
            r.elements
        );
    }
}

#[test]
fn tip_deflection_matches_table13_plane_stress_and_strain() {
    assert_table("slender-cantilever", "thesis Table 13");
}

#[test]
fn tip_deflection_matches_table15_every_formulation() {
    assert_table("slender-cantilever", "thesis Table 15");
}

/// Table 16/17 values are held out: every formulation and element count must run; EAS-2 may
/// break down in the thick beam past ~25 elements (§4.6.2) and must then report an error.
#[test]
fn held_out_cases_run_for_every_formulation_and_mesh() {
    for name in ["thick-cantilever", "curved-cantilever"] {
        let c = case(name);
        for run in &c.runs {
            let r = run_one(&c, run);
            let eas2_breakdown =
                name == "thick-cantilever" && run.formulation == "EAS-2" && run.elements > Some(25);
            match (r.value, &r.error) {
                (Some(v), None) => assert!(v.is_finite()),
                (None, Some(e)) if eas2_breakdown => assert!(e.contains("no convergence"), "{e}"),
                other => panic!(
                    "{name} {} {:?} elements: {other:?}",
                    r.formulation, r.elements
                ),
            }
            assert!(run.reference.is_none(), "held-out values must stay null");
        }
    }
}

/// Relative error of a 3-D run against beam theory.
fn beam3d_error(
    case_name: &str,
    formulation: &str,
    elements: usize,
    quantity: Option<&str>,
) -> f64 {
    let c = case(case_name);
    let run = c
        .runs
        .iter()
        .find(|r| {
            r.formulation == formulation && r.elements == Some(elements) && r.quantity == quantity
        })
        .expect("run exists");
    let r = run_one(&c, run);
    r.relative_error.expect("converged with a reference")
}

/// SSM (eq. 26–29) removes the Poisson locking of GCM in the spatial beam: with 50 elements
/// SSM is within 2e-4 of Timoshenko theory (discretization + shear-correction modelling),
/// GCM stays more than 20 % too stiff.
#[test]
fn beam3d_tip_load_ssm_matches_beam_theory_and_gcm_locks() {
    for q in ["tip u_y", "tip u_z"] {
        let ssm = beam3d_error("beam3d-cantilever", "SSM", 50, Some(q));
        let ecm = beam3d_error("beam3d-cantilever", "ECM", 50, Some(q));
        let gcm = beam3d_error("beam3d-cantilever", "GCM", 50, Some(q));
        assert!(ssm <= 2e-4, "{q}: SSM rel. error {ssm:e}");
        assert!(ecm <= 2e-4, "{q}: ECM rel. error {ecm:e}");
        assert!(gcm >= 0.2, "{q}: GCM should lock, rel. error {gcm:e}");
        let coarse = beam3d_error("beam3d-cantilever", "SSM", 5, Some(q));
        assert!(coarse > ssm, "{q}: SSM must converge with refinement");
    }
}

/// Gravity sag: SSM within 5e-4 of Timoshenko at 50 elements, converging; GCM locked.
#[test]
fn beam3d_gravity_sag_matches_beam_theory() {
    let ssm = beam3d_error("beam3d-gravity", "SSM", 50, None);
    assert!(ssm <= 5e-4, "SSM rel. error {ssm:e}");
    assert!(beam3d_error("beam3d-gravity", "SSM", 10, None) > ssm);
    assert!(beam3d_error("beam3d-gravity", "GCM", 50, None) >= 0.2);
}

/// Axial bar: the clamped section cannot contract, so the ANCF bar is slightly stiff near
/// the clamp; the error shrinks with refinement and is below 0.5 % at 50 elements.
#[test]
fn beam3d_axial_elongation_converges_to_bar_theory() {
    let fine = beam3d_error("beam3d-axial", "SSM", 50, None);
    let coarse = beam3d_error("beam3d-axial", "SSM", 5, None);
    assert!(fine <= 5e-3, "rel. error {fine:e}");
    assert!(coarse > fine);
}
