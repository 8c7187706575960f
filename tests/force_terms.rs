//! Every force term's tangent (K = −∂(F − Q)/∂q through its blocks and the element-block
//! stiffness, D = −∂(F − Q)/∂q̇) against central differences of its own residual, on the
//! samples that exercise it, at a perturbed, moving state; and the nodal damper, the small
//! force added through the force-term registry, against the energy it must dissipate.

mod common;

use icada_solver::multibody::system::{Loading, MultibodySystem};
use icada_solver::terms::compile_pattern;
use icada_solver::terms::nodal_dampers::NodalDamper;
use icada_solver::terms::{check_tangent, Context, TERMS};

/// A deterministic non-trivial state near the initial one: every unknown moved by up to
/// `dq` (and its dependents refilled), rates of up to `dv`.
fn moved_state(system: &MultibodySystem, dq: f64, dv: f64) -> (Vec<f64>, Vec<f64>) {
    let pat = compile_pattern(system);
    let (mut q, mut v) = system.initial_state();
    for (j, &c) in pat.coordinate_of.iter().enumerate() {
        q[c] += dq * (1.3 * j as f64 + 0.4).sin();
        v[c] += dv * (0.7 * j as f64 + 1.1).cos();
    }
    system.structural.reduction.fill_dependents(&mut q);
    system.structural.reduction.fill_dependent_rates(&mut v);
    (q, v)
}

/// Checks every registered term with a force on `system`; returns the terms checked.
fn check_all(system: &MultibodySystem, loading: Loading) -> Vec<&'static str> {
    let pat = compile_pattern(system);
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let (q, v) = moved_state(system, 1e-3, 0.2);
    let mut checked = Vec::new();
    for term in TERMS {
        let mut f = vec![0.0; pat.n_q];
        term.add_residual(
            &cx,
            &icada_solver::terms::State {
                q: &q,
                v: &v,
                loading,
            },
            &mut f,
            None,
        );
        if f.iter().all(|x| *x == 0.0) {
            continue;
        }
        let deviation = check_tangent(&cx, *term, &q, &v, loading);
        // Central differences with h = 1e-6 (1 + |x|) against exact tangents or central
        // differences with h = 1e-7. Measured: ≤ 2.7e-9 of the largest entry (elastic
        // cable), 2.6e-10 pressure, 4.9e-10 springs, 9.6e-11 bodies, 2.0e-12 the damper.
        assert!(
            deviation < 1e-7,
            "{}: term `{}` deviates {deviation:.3e} from finite differences",
            system.structural.name,
            term.name()
        );
        eprintln!(
            "{}: {} deviation {deviation:.2e}",
            system.structural.name,
            term.name()
        );
        checked.push(term.name());
    }
    checked
}

#[test]
fn rigid_bodies_and_springs_tangents_match_finite_differences() {
    let b = common::build_sample("spring_mass.toml");
    let checked = check_all(&b.model.system, Loading::At(0.3));
    assert_eq!(checked, ["body-forces", "springs"]);
}

#[test]
fn ffr_bodies_and_springs_on_their_nodes_tangents_match_finite_differences() {
    let b = common::build_sample("fsae_frame_on_springs.toml");
    let checked = check_all(&b.model.system, Loading::Static(0.7));
    assert_eq!(checked, ["body-forces", "springs"]);
}

/// A drive torque between two rigid bodies (the wheel of `wheel_drive.toml` on a free
/// carrier) and on an ANCF reference node's frame (the pendulum of
/// `rigid_pendulum_reference_node.toml` driven about its pin): −τ ∂²φ/∂q² against central
/// differences.
#[test]
fn drive_tangents_match_finite_differences() {
    let text = std::fs::read_to_string(common::sample("wheel_drive.toml"))
        .unwrap()
        .replace("parent = \"ground\"", "parent = \"carrier\"")
        + "[[body]]\nname = \"carrier\"\nmass = 5.0\ninertia = [0.3, 0.2, 0.4, 0.0, 0.0, 0.0]\nposition = [0.1, 0.0, 0.4]\n";
    let b = common::build_text(&common::sample("wheel_drive.toml"), &text);
    let checked = check_all(&b.model.system, Loading::At(0.7));
    assert_eq!(checked, ["body-forces", "drives"]);
    let text = std::fs::read_to_string(common::sample("rigid_pendulum_reference_node.toml"))
        .unwrap()
        + "[[drive]]\nname = \"spin\"\njoint = \"pin\"\ntorque = 3.0\n";
    let b = common::build_text(&common::sample("rigid_pendulum_reference_node.toml"), &text);
    let checked = check_all(&b.model.system, Loading::At(0.7));
    assert!(checked.contains(&"drives"), "{checked:?}");
}

/// Radial damping of the tire–rim ring against its rim (the normal's turn with the tire
/// coordinates in K, c Gᵀ n nᵀ G in D), at a moving, deformed state.
#[test]
fn radial_damping_tangents_match_finite_differences() {
    let path = common::sample("tire_rim_ring.toml");
    let text = std::fs::read_to_string(&path).unwrap()
        + "[[radial_damping]]\ntire = \"ring\"\ndamping = 2.0e4\n";
    let b = common::build_text(&path, &text);
    let checked = check_all(&b.model.system, Loading::At(0.0));
    assert!(checked.contains(&"radial-dampers"), "{checked:?}");
}

#[test]
fn elastic_pressure_and_load_tangents_match_finite_differences() {
    let b = common::build_sample_with(
        "pneumatic_tire_table4.toml",
        &icada_preprocessor::overrides::Overrides {
            mesh: Some([6, 4]),
            ..Default::default()
        },
    );
    let checked = check_all(&b.model.system, Loading::Static(1.0));
    assert_eq!(checked, ["pressure", "elastic"]);
}

/// The cable cantilever of `cable_cantilever.toml` falling under gravity with a viscous
/// damper c on its tip node, integrated by the trapezoidal rule (α = 0, every step
/// recorded). The rule's discrete energy balance is E_n − E_{n+1} = c |Δr|²/h per step for
/// the damper (its mean rate (ṙ_n + ṙ_{n+1})/2 is Δr/h), plus the rule's own O(h²) error on
/// the nonlinear elastic energy, E = T + U − W (W the work of gravity). Measured over
/// 0.2 s with c = 2 N s/m: gravity does 2.227e-2 J, the system loses 7.525010e-3 J and the
/// damper's discrete dissipation is 7.525010e-3 J (equal to the 7 digits printed).
#[test]
fn nodal_damper_dissipates_its_discrete_energy_and_has_an_exact_tangent() {
    let mut b = common::build_sample("cable_cantilever.toml");
    let tip = b.model.system.structural.nodes.len() - 1;
    let damping = 2.0;
    b.model.system.nodal_dampers.push(NodalDamper {
        name: "tip".into(),
        node: tip,
        damping,
    });
    assert_eq!(
        check_all(&b.model.system, Loading::At(0.0)),
        ["ancf-loads", "elastic", "nodal-dampers"]
    );
    let mut settings = b.model.dynamics.clone().unwrap();
    settings.alpha = 0.0;
    settings.t_end = 0.2;
    settings.output_interval = None;
    settings.record_coordinates = true;
    let sol =
        icada_solver::multibody::integrator::solve_system(&b.model.system, &settings).unwrap();
    let first = b.model.system.structural.nodes[tip].first_coordinate;
    let energy = |s: &icada_solver::dynamics::Sample| {
        s.kinetic_energy + s.strain_energy.unwrap() - s.external_work
    };
    let mut dissipated = 0.0;
    for w in sol.samples.windows(2) {
        let h = w[1].t - w[0].t;
        let dr2: f64 = (0..2)
            .map(|k| (w[1].coordinates[first + k] - w[0].coordinates[first + k]).powi(2))
            .sum();
        dissipated += damping * dr2 / h;
    }
    let lost = energy(&sol.samples[0]) - energy(sol.samples.last().unwrap());
    let gained = sol.samples.last().unwrap().external_work;
    eprintln!(
        "work of gravity {gained:.6e} J, energy lost {lost:.6e} J, damper {dissipated:.6e} J"
    );
    assert!(dissipated > 0.05 * gained, "{dissipated} of {gained}");
    assert!(
        (lost - dissipated).abs() < 1e-5 * dissipated,
        "energy lost {lost:.6e} J, damper dissipation {dissipated:.6e} J"
    );
}

/// The pneumatic tire of Table 4 with structural damping σ = D(ε + α ε̇): the elastic
/// term's K = ∂Q/∂q and D = ∂Q_d/∂q̇ against central differences at a moving, deformed state;
/// and at the reference configuration, where the stress and its geometric terms vanish, the
/// damping force is exactly α K₀ ė with K₀ the elastic tangent (to round-off).
#[test]
fn structural_damping_tangents_match_finite_differences() {
    let path = common::sample("pneumatic_tire_table4.toml");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "[[tire]]\n",
        "[[tire]]\nstructural_damping = 0.01\n",
        1,
    );
    let b = common::build_text_with(&path, &text, &common::mesh(6, 4));
    // The damping is part of the elastic term's element pass (its ∂Q_d/∂q̇ through the
    // element blocks at the rate weight c_D/c_K), so the elastic term's D is checked here.
    let checked = check_all(&b.model.system, Loading::At(1.0));
    assert_eq!(checked, ["pressure", "elastic"]);

    let element = &b.model.system.structural.elements[5].element;
    assert_eq!(element.structural_damping(), 0.01);
    let e0 = element.reference().to_vec();
    let n = e0.len();
    let rates: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
    let (mut q0, mut k0) = (vec![0.0; n], vec![0.0; n * n]);
    element.add_elastic(&e0, &mut q0, Some(&mut k0));
    let mut qd = vec![0.0; n];
    element.add_damping(&e0, &rates, &mut qd, None);
    let scale = qd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        let expected: f64 = 0.01 * (0..n).map(|j| k0[i * n + j] * rates[j]).sum::<f64>();
        assert!(
            (qd[i] - expected).abs() < 1e-12 * scale,
            "{i}: {} vs {expected}",
            qd[i]
        );
    }

    // The one-pass kernel (σ = D(ε + α ε̇), one product per point) against the elastic and
    // viscous kernels evaluated apart, at a deformed, moving state.
    let e: Vec<f64> = e0
        .iter()
        .enumerate()
        .map(|(i, x)| x + 2e-3 * (0.91 * i as f64).cos())
        .collect();
    let w = 3.0e3;
    let (mut q_apart, mut k_apart) = (vec![0.0; n], vec![0.0; n * n]);
    element.add_elastic(&e, &mut q_apart, Some(&mut k_apart));
    element.add_damping(&e, &rates, &mut q_apart, Some((1.0, w, &mut k_apart)));
    let (mut q_one, mut k_one) = (vec![0.0; n], vec![0.0; n * n]);
    element.add_elastic_damped(&e, &rates, &mut q_one, Some((w, &mut k_one)));
    let mut q_force_only = vec![0.0; n];
    element.add_elastic_damped(&e, &rates, &mut q_force_only, None);
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (q_scale, k_scale) = (max(&q_apart), max(&k_apart));
    for i in 0..n {
        assert!((q_one[i] - q_apart[i]).abs() < 1e-12 * q_scale, "Q {i}");
        assert_eq!(q_force_only[i], q_one[i], "Q {i} without the tangent");
    }
    for (i, (a, b)) in k_one.iter().zip(&k_apart).enumerate() {
        assert!((a - b).abs() < 1e-12 * k_scale, "K {i}: {a} vs {b}");
    }
}

/// Structural damping needs a linear law with an energy formulation: SSM is refused with
/// the tire's entry named.
#[test]
fn structural_damping_on_a_strain_split_tire_is_refused() {
    let path = common::sample("pneumatic_tire_table4.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replacen("[[tire]]\n", "[[tire]]\nstructural_damping = 0.01\n", 1)
        .replacen("formulation = \"GCM\"", "formulation = \"SSM\"", 1);
    let loaded = icada_formats::model_file::parse_model(&path, text).unwrap();
    let Err(err) = icada_preprocessor::package::Package::compile(&loaded) else {
        panic!("accepted");
    };
    let err = err.to_string();
    assert!(
        err.contains("structural_damping") && err.contains("SSM"),
        "{err}"
    );
}
