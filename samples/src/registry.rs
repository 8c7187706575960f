//! The registry of validation cases: each case's sample, quantity, runs and published or
//! analytic reference with its source.

use crate::*;

/// Down the 30° slope of the contact cases: (cos 30°, 0, −sin 30°).
const SLOPE_DOWN: [f64; 3] = [0.866_025_403_784_438_6, 0.0, -0.5];

/// A contact case's run: its measure, analytic reference and relative tolerance.
fn contact_run(
    sample: &'static str,
    measure: Measure,
    reference: f64,
    tolerance: f64,
    source: &'static str,
    quantity: &'static str,
) -> Run {
    Run {
        tolerance: Some(tolerance),
        ..rigid_run(sample, measure, Some(reference), source, Some(quantity))
    }
}

/// The names of [`cases`], in its order, without building them: their reference solutions
/// (RK4 at h = 1e-5 s) take tens of milliseconds, and the CLI lists the names at every start.
/// A test keeps the two lists equal.
pub const CASE_NAMES: &[&str] = &[
    "rigid-pendulum",
    "free-body-precession",
    "double-pendulum-spherical",
    "contact-rest",
    "contact-slide",
    "contact-stick",
    "wheel-drive",
    "ancf-pendulum",
    "ancf-cantilever-3d",
    "cable-cantilever",
    "spring-dampers",
    "slender-cantilever",
    "thick-cantilever",
    "curved-cantilever",
    "beam3d-cantilever",
    "beam3d-axial",
    "plate-mass",
    "plate-rigid-motion",
    "plate-bending",
    "composite-layers",
    "plate-cantilever",
    "mooney-rivlin-block",
    "beam3d-gravity",
    "l-pendulum",
    "y-pendulum",
    "t-pendulum",
    "tire-rim-ring",
    "cantilever-modes",
    "ffr-beam-modes",
    "fsae-frame",
];

/// All validation cases, in the order `icada validate` runs them.
pub fn cases() -> Vec<Case> {
    let mut slender = table13();
    slender.extend(table15());
    let omega_ref = rigid_theory::free_body_angular_velocity(5.0);
    vec![
        Case {
            name: "rigid-pendulum",
            sample: "rigid_pendulum.toml",
            quantity: "rod angle below the horizontal; energy drift",
            unit: "rad; –",
            probe: "",
            runs: rigid_pendulum_runs(),
        },
        Case {
            name: "free-body-precession",
            sample: "free_body.toml",
            quantity: "angular momentum drift; body angular velocity error at t = 5 s",
            unit: "–",
            probe: "",
            runs: vec![
                rigid_run("free_body.toml", Measure::AngularMomentumDrift, Some(0.0), "conservation of angular momentum (torque-free)", Some("angular momentum drift")),
                Run {
                    time: Some(5.0),
                    ..rigid_run(
                        "free_body.toml",
                        Measure::AngularVelocityError { t: 5.0, reference: omega_ref },
                        Some(0.0),
                        "Euler's equations by RK4, h = 1e-5 s",
                        Some("|ω' − ω_ref| / |ω_ref|"),
                    )
                },
            ],
        },
        Case {
            name: "double-pendulum-spherical",
            sample: "double_pendulum.toml",
            quantity: "constraint residuals and energy drift over 2 s",
            unit: "m; m/s; –",
            probe: "",
            runs: vec![
                rigid_run("double_pendulum.toml", Measure::ConstraintViolation { velocity: false }, Some(0.0), "index-3: position constraints hold to the Newton tolerance", Some("max |Φ|")),
                rigid_run("double_pendulum.toml", Measure::ConstraintViolation { velocity: true }, Some(0.0), "velocity constraints (not enforced by index 3)", Some("max |Φ_q q̇|")),
                rigid_run("double_pendulum.toml", Measure::Energy { t_end: 2.0, step: 1e-3, statistic: EnergyStatistic::MaxDeviation }, Some(0.0), "energy conservation, HHT α = 0", Some("energy error amplitude")),
            ],
        },
        Case {
            name: "contact-rest",
            sample: "contact_rest.toml",
            quantity: "static penetration of each corner: icada static, and after settling (damped run, 1 s)",
            unit: "m",
            probe: "",
            runs: vec![
                contact_run(
                    "contact_rest.toml",
                    Measure::StaticPenetration { set: 0 },
                    contact_theory::rest_penetration(100.0, 9.81, 1e6, 4),
                    1e-9,
                    "m g / (4 k_p), penalty law eq. 3 (statics)",
                    "penetration",
                ),
                contact_run(
                    "contact_rest.toml",
                    Measure::ContactPenetration { set: 0 },
                    contact_theory::rest_penetration(100.0, 9.81, 1e6, 4),
                    1e-6,
                    "m g / (4 k_p), penalty law eq. 3",
                    "penetration",
                ),
            ],
        },
        Case {
            name: "contact-slide",
            sample: "contact_slide.toml",
            quantity: "acceleration along a 30° slope, μ = 0.3 (from t = 0.5, 0.75, 1 s)",
            unit: "m/s²",
            probe: "",
            runs: vec![contact_run(
                "contact_slide.toml",
                Measure::SlopeAcceleration {
                    body: 0,
                    direction: SLOPE_DOWN,
                    times: [0.5, 0.75, 1.0],
                },
                contact_theory::slide_acceleration(9.81, 30.0, 0.3),
                1e-3,
                "g (sin 30° − μ cos 30°), Coulomb sliding",
                "acceleration",
            )],
        },
        Case {
            name: "contact-stick",
            sample: "contact_stick.toml",
            quantity: "sliding speed along a 30° slope, μ = 0.7 > tan 30° (mean over 0.9–1 s)",
            unit: "m/s",
            probe: "",
            runs: vec![contact_run(
                "contact_stick.toml",
                Measure::SlopeSpeed {
                    body: 0,
                    direction: SLOPE_DOWN,
                    times: [0.9, 1.0],
                },
                contact_theory::creep_speed(30.0, 0.7, 1e-3),
                1e-3,
                "creep of the smoothed law: v_s (2/π) asin(tan 30° / μ) ≤ v_s",
                "slide_speed",
            )],
        },
        Case {
            name: "wheel-drive",
            sample: "wheel_drive.toml",
            quantity: "wheel angle at t = 1 s under a drive torque ramped over 0.5 s",
            unit: "rad",
            probe: "",
            runs: vec![contact_run(
                "wheel_drive.toml",
                Measure::BodyAngle {
                    t: 1.0,
                    body: 0,
                    axis: 2,
                },
                rigid_theory::ramped_drive_angle(0.1, 0.04, 0.5, 1.0),
                1e-6,
                "(τ₀/J)(T²/6 + T(t − T)/2 + (t − T)²/2), rigid rotation",
                "angle",
            )],
        },
        Case {
            name: "ancf-pendulum",
            sample: "ancf_pendulum.toml",
            quantity: "tip vertical displacement (HHT α = −0.1, h = 1e-3 s)",
            unit: "m",
            probe: "tip",
            runs: ancf_history(
                "ancf_pendulum.toml",
                &[
                    (OM_SH, "GCM", Some("stress")),
                    (OM_SH, "ECM", Some("stress")),
                    (OM_SH, "SSM", Some("stress")),
                    (HOEL, "GCM", Some("stress")),
                    (OM_SH, "GCM", Some("strain")),
                    (OM_SH, "SSM", Some("strain")),
                ],
                &[0.25, 0.5, 0.75, 1.0],
                1,
                true,
                "thesis Fig. 38 (plane stress) and Fig. 39 (plane strain); curves only",
            ),
        },
        Case {
            name: "ancf-cantilever-3d",
            sample: "ancf_cantilever_3d.toml",
            quantity: "tip horizontal position (HHT α = −0.1, h = 1e-3 s)",
            unit: "m",
            probe: "tip",
            runs: ancf_history(
                "ancf_cantilever_3d.toml",
                &[(BEAM3D, "GCM", None), (BEAM3D, "SSM", None)],
                &[0.1, 0.2, 0.3, 0.4],
                0,
                false,
                "thesis Fig. 42; curves only",
            ),
        },
        Case {
            name: "cable-cantilever",
            sample: "cable_cantilever.toml",
            quantity: "static tip deflection under −10 N; tip position under gravity (HHT α = −0.05, h = 1e-3 s)",
            unit: "m",
            probe: "tip",
            runs: {
                let mut runs = vec![Run {
                    reference: Some(-0.02),
                    source: "Euler–Bernoulli F L^3/(3 E I) (linear; the nonlinear value is slightly smaller)",
                    tolerance: Some(1e-3),
                    quantity: Some("static tip deflection"),
                    ..rigid_run("cable_tip_load.toml", Measure::Displacement(1), None, "", None)
                }];
                for t in [0.25, 0.5, 0.75, 1.0] {
                    runs.push(Run {
                        element: None,
                        quantity: Some("tip vertical position"),
                        ..ancf_history("cable_cantilever.toml", &[("cable2d", "GCM", None)], &[t], 1, false, "no published reference; compared with Exudyn in the benchmark").remove(0)
                    });
                }
                runs
            },
        },
        Case {
            name: "spring-dampers",
            sample: "spring_mass.toml",
            quantity: "block position on a linear spring; wheel angle on a torsional spring",
            unit: "m; rad",
            probe: "",
            runs: [0.25, 0.5, 0.75, 1.0]
                .into_iter()
                .flat_map(|t: f64| {
                    [
                        Run {
                            time: Some(t),
                            tolerance: Some(1e-5),
                            ..rigid_run(
                                "spring_mass.toml",
                                Measure::BodyPosition { t, body: 0, component: 0 },
                                Some(1.0 + 0.1 * (10.0 * t).cos()),
                                "harmonic oscillator x = 1 + 0.1 cos(√(k/m) t)",
                                Some("block x"),
                            )
                        },
                        Run {
                            time: Some(t),
                            tolerance: Some(1e-5),
                            ..rigid_run(
                                "spring_mass.toml",
                                Measure::BodyAngle { t, body: 1, axis: 3 },
                                Some(0.2 * (5.0 * t).cos()),
                                "torsional oscillator φ = 0.2 cos(√(k/I) t)",
                                Some("wheel angle"),
                            )
                        },
                    ]
                })
                .collect(),
        },
        Case {
            name: "slender-cantilever",
            sample: "slender_cantilever.toml",
            quantity: "tip vertical displacement",
            unit: "m",
            probe: "tip",
            runs: slender,
        },
        Case {
            name: "thick-cantilever",
            sample: "thick_cantilever.toml",
            quantity: "tip vertical displacement",
            unit: "m",
            probe: "tip",
            runs: held_out(
                &["GCM", "ECM", "EAS-1", "EAS-2", "SSM", "HOEL"],
                "thesis Table 16 [held out]",
                1,
            ),
        },
        Case {
            name: "curved-cantilever",
            sample: "curved_cantilever.toml",
            quantity: "tip X displacement",
            unit: "m",
            probe: "tip",
            runs: held_out(
                &[
                    "GCM", "ECM", "EAS-1", "EAS-2", "SSM", "HOEL", "ECM-L", "SSM-L",
                ],
                "thesis Table 17 [held out]",
                0,
            ),
        },
        Case {
            name: "beam3d-cantilever",
            sample: "beam3d_cantilever.toml",
            quantity: "tip displacement",
            unit: "m",
            probe: "tip",
            runs: beam3d_sweep(
                &[
                    (1, Some("tip u_y"), beam_theory::tip_load()[0]),
                    (2, Some("tip u_z"), beam_theory::tip_load()[1]),
                ],
                "Timoshenko beam theory: F L^3/(3 E I) + F L/(k_s G A)",
            ),
        },
        Case {
            name: "beam3d-axial",
            sample: "beam3d_axial.toml",
            quantity: "tip axial displacement",
            unit: "m",
            probe: "tip",
            runs: beam3d_sweep(&[(0, None, beam_theory::axial())], "bar theory: F L/(E A)"),
        },
        Case {
            name: "plate-mass",
            sample: "plate_flat.toml",
            quantity: "relative mass error m/(ρV) − 1",
            unit: "–",
            probe: "",
            runs: plate_mass_runs(),
        },
        Case {
            name: "plate-rigid-motion",
            sample: "plate_ring.toml",
            quantity: "max |Q| after a rigid motion / (E t l)",
            unit: "–",
            probe: "",
            runs: plate_rigid_runs(),
        },
        Case {
            name: "plate-bending",
            sample: "plate_strip.toml",
            quantity: "tip deflection of a plate-strip cantilever",
            unit: "m",
            probe: "tip",
            runs: plate_bending_runs("plate_strip.toml", plate_theory::strip_tip(), "plate-strip solution F L^3 (1-ν^2)/(3 E I) + F L/(G A)"),
        },
        Case {
            name: "composite-layers",
            sample: "plate_strip_laminate.toml",
            quantity: "tip deflection of a [0/90/90/0] strip",
            unit: "m",
            probe: "tip",
            runs: plate_bending_runs(
                "plate_strip_laminate.toml",
                plate_theory::laminate_tip(),
                "classical lamination theory F L^3/(3 w D11) + F L/(w Σ G t)",
            ),
        },
        Case {
            name: "plate-cantilever",
            sample: "plate_cantilever.toml",
            quantity: "vertical position of the loaded corner at t = 1 s (HHT α = −0.05, h = 0.005 s)",
            unit: "m",
            probe: "P",
            runs: plate_cantilever_runs(),
        },
        Case {
            name: "mooney-rivlin-block",
            sample: "mooney_rivlin_block.toml",
            quantity: "max |J − 1| over all integration points at 20 % compression",
            unit: "–",
            probe: "",
            runs: [[2, 2], [4, 4]]
                .into_iter()
                .map(|mesh| Run {
                    source: "homogeneous uniaxial Mooney–Rivlin solution (Table 11 coefficients), |J−1| = 1 − 0.8λ²",
                    reference: Some(plate_theory::mooney_rivlin_uniaxial_volume_change()),
                    tolerance: Some(1e-6),
                    ..plate_run("mooney_rivlin_block.toml", "GCM", mesh, Measure::VolumeRatioDeviation)
                })
                .collect(),
        },
        Case {
            name: "beam3d-gravity",
            sample: "beam3d_gravity.toml",
            quantity: "tip sag under gravity",
            unit: "m",
            probe: "tip",
            runs: beam3d_sweep(
                &[(2, None, beam_theory::gravity())],
                "Timoshenko beam theory: q L^4/(8 E I) + q L^2/(2 k_s G A)",
            ),
        },
        Case {
            name: "l-pendulum",
            sample: "l_pendulum.toml",
            quantity: "tip deviation from the rigid L (E = 2e12 Pa); invariants at the discontinuity (E = 2e7 Pa)",
            unit: "m; –",
            probe: "tip",
            runs: vec![
                rigid_run(
                    "l_pendulum.toml",
                    Measure::RigidDeviation {
                        rigid: "l_pendulum_rigid.toml",
                        body_point: [0.25, 0.0, 0.75],
                    },
                    Some(0.0),
                    "same geometry as one rigid body, 1 s (thesis Fig. 47: the curves overlap)",
                    Some("tip_deviation_vs_rigid_max"),
                ),
                rigid_run(
                    "l_pendulum_soft.toml",
                    Measure::NodalDots {
                        a: ("arm/1", "r_x"),
                        b: ("leg/0", "r_x"),
                        c: Some(("arm/1", "r_x")),
                        d: Some(("arm/1", "r_z")),
                    },
                    Some(0.0),
                    "r_x1ᵀr_x2 − r_x1ᵀr_z1 ≡ 0 at the discontinuity node (thesis Fig. 48)",
                    Some("invariant_difference_max"),
                ),
                rigid_run(
                    "l_pendulum_soft.toml",
                    Measure::NodalDots {
                        a: ("arm/1", "r_x"),
                        b: ("arm/1", "r_z"),
                        c: None,
                        d: None,
                    },
                    None,
                    "max |r_x1ᵀr_z1| (shear at the discontinuity, E = 2e7 Pa); thesis Fig. 48 plots it",
                    Some("shear_at_discontinuity_max"),
                ),
                rigid_run(
                    "l_pendulum_soft.toml",
                    Measure::RigidDeviation {
                        rigid: "l_pendulum_rigid.toml",
                        body_point: [0.25, 0.0, 0.75],
                    },
                    None,
                    "soft model vs rigid (thesis Fig. 47: \"some difference\")",
                    Some("soft_tip_deviation_vs_rigid_max"),
                ),
            ],
        },
        Case {
            name: "y-pendulum",
            sample: "y_pendulum.toml",
            quantity: "upper-branch tip deviation from the rigid Y (E = 2e12 Pa)",
            unit: "m",
            probe: "tip",
            runs: vec![rigid_run(
                "y_pendulum.toml",
                Measure::RigidDeviation {
                    rigid: "y_pendulum_rigid.toml",
                    body_point: [0.6380711874577, -0.5, std::f64::consts::FRAC_1_SQRT_2],
                },
                Some(0.0),
                "same geometry as one rigid body, 1 s (thesis Fig. 50: the curves overlap)",
                Some("tip_deviation_vs_rigid_max"),
            )],
        },
        Case {
            name: "t-pendulum",
            sample: "t_pendulum.toml",
            quantity: "tip deviation from the rigid T (E = 2e12 Pa; joint at an interior material point)",
            unit: "m",
            probe: "tip",
            runs: vec![rigid_run(
                "t_pendulum.toml",
                Measure::RigidDeviation {
                    rigid: "t_pendulum_rigid.toml",
                    body_point: [0.0, 0.0, 0.75],
                },
                Some(0.0),
                "same geometry as one rigid body, 1 s (eq. 53 at an arbitrary point)",
                Some("tip_deviation_vs_rigid_max"),
            )],
        },
        Case {
            name: "tire-rim-ring",
            sample: "tire_rim_ring.toml",
            quantity: "ring spinning at 50 rad/s on a reference-node rim (HHT α = 0, h = 1e-3 s, 0.5 s)",
            unit: "–",
            probe: "tread",
            runs: vec![
                rigid_run(
                    "tire_rim_ring.toml",
                    Measure::RadialDeviation { prefix: "ring/" },
                    Some(0.0),
                    "shape kept: max |ρ/ρ₀ − 1| over the ring nodes",
                    Some("radial_deviation_max"),
                ),
                rigid_run(
                    "tire_rim_ring.toml",
                    Measure::Energy {
                        t_end: 0.5,
                        step: 1e-3,
                        statistic: EnergyStatistic::MaxDeviation,
                    },
                    Some(0.0),
                    "energy conservation (T + U), trapezoidal rule",
                    Some("energy_error_max"),
                ),
                rigid_run(
                    "tire_rim_ring.toml",
                    Measure::ConstraintViolation { velocity: false },
                    Some(0.0),
                    "rim rigidity residuals r_a·r_b − δ_ab (§2.3.3)",
                    Some("rigidity_residual_max"),
                ),
            ],
        },
        Case {
            name: "cantilever-modes",
            sample: "cable_cantilever.toml",
            quantity: "natural frequencies of the clamped cable (30 elements)",
            unit: "Hz",
            probe: "tip",
            runs: (1..=3)
                .map(|k| Run {
                    tolerance: Some(1e-5),
                    time: None,
                    ..rigid_run(
                        "cable_cantilever.toml",
                        Measure::ModeFrequency { index: k },
                        Some(beam_theory::cantilever_frequency(k, 2.0e11, 7800.0, 1.0, 0.01, 0.01)),
                        "Euler–Bernoulli cantilever: f = (β L)² / (2π L²) √(EI/(ρA))",
                        Some(["mode 1", "mode 2", "mode 3"][k - 1]),
                    )
                })
                .collect(),
        },
        Case {
            name: "ffr-beam-modes",
            sample: "ffr_tube_free_free.toml",
            quantity: "bending frequencies of a steel tube (4 m, 40 × 4 mm) as a reduced FFR body (40 App. C.1 beams)",
            unit: "Hz",
            probe: "",
            runs: ffr_beam_mode_runs(),
        },
        Case {
            name: "fsae-frame",
            sample: "../../../shared/data/fe_chassis_frame_xangoer",
            quantity: "free-free elastic frequencies of the 40-node, 89-tube FSAE space frame (FFR beams, 4 per tube)",
            unit: "Hz",
            probe: "",
            runs: (1..=15)
                .map(|k| {
                    rigid_run(
                        "../../../shared/data/fe_chassis_frame_xangoer",
                        Measure::FrameFrequency {
                            index: k,
                            per_member: 4,
                        },
                        None,
                        "no published values; converged in the tube mesh (tests/ffr.rs)",
                        None,
                    )
                })
                .collect(),
        },
    ]
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_name_list_is_the_cases_names_in_order() {
        let built: Vec<&str> = super::cases().iter().map(|c| c.name).collect();
        assert_eq!(built, super::CASE_NAMES);
    }
}
