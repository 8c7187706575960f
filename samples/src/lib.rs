//! Bundled samples and the validation cases run by `icada validate`: which sample, which
//! sweep (element kind, formulation, plane, element count), which probe quantity, and the
//! published reference value with its source (`None` where the thesis copy holds it out).

use std::path::PathBuf;

/// Directory of the bundled sample inputs.
pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases")
}

/// One solve of a validation case.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Element kind override (input-file spelling), beams only.
    pub element: Option<&'static str>,
    /// Formulation abbreviation (Table 14).
    pub formulation: &'static str,
    pub plane: Option<&'static str>,
    /// Beam element count override.
    pub elements: Option<usize>,
    /// Plate mesh override n × m.
    pub mesh: Option<[usize; 2]>,
    /// Sample file replacing the case's (same directory).
    pub sample: Option<&'static str>,
    /// What the run measures.
    pub measure: Measure,
    /// Published or analytic value, if our copy has it.
    pub reference: Option<f64>,
    pub source: &'static str,
    /// Relative tolerance a test holds the value to, with `reference`.
    pub tolerance: Option<f64>,
    /// Quantity label when a case reports several.
    pub quantity: Option<&'static str>,
    /// Time of the reported value (s), for histories.
    pub time: Option<f64>,
}

/// The number a run reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measure {
    /// Static solve; a component of the case probe's displacement.
    Displacement(usize),
    /// Relative mass error of the meshed model: m / (ρ V_exact) − 1, with V_exact given.
    MassError { exact_volume: f64, density: f64 },
    /// max |Q| of every element after a large rigid motion of the reference, divided by
    /// a unit-strain force E·t·l with E and l given.
    RigidMotionForce { unit_force: f64 },
    /// Static solve; max |J − 1| over every integration point.
    VolumeRatioDeviation,
    /// Implicit dynamics to the sample's end time; a component of the case probe's final
    /// position, with an optional time-step override (s).
    FinalPosition { component: usize, step: Option<f64> },
    /// Dynamics to time `t`; rotation angle 2 atan2(θ_k, θ₀) of body 0 about axis k (rad).
    BodyRotation { t: f64, axis: usize },
    /// Dynamics to time `t`; rotation angle of body `body` about axis k (rad).
    BodyAngle { t: f64, body: usize, axis: usize },
    /// Dynamics to time `t`; a centre-of-mass component of body `body` (m).
    BodyPosition {
        t: f64,
        body: usize,
        component: usize,
    },
    /// Dynamics to `t_end` at `step`, sampled every step; a statistic of the relative
    /// deviation of T + U + V − W from its initial value.
    Energy {
        t_end: f64,
        step: f64,
        statistic: EnergyStatistic,
    },
    /// Dynamics; max |H(t) − H(0)| / |H(0)| of body 0's angular momentum.
    AngularMomentumDrift,
    /// Dynamics to `t`; |ω'(t) − ω_ref| / |ω_ref| of body 0, ω_ref given.
    AngularVelocityError { t: f64, reference: [f64; 3] },
    /// Dynamics to `t`; a component of the case probe's displacement (`displacement`) or
    /// position at that time.
    ProbeAt {
        t: f64,
        component: usize,
        displacement: bool,
    },
    /// Dynamics; max constraint violation over the run, position (false) or velocity (true).
    ConstraintViolation { velocity: bool },
    /// Dynamics of the case sample and of `rigid` (same output times); max over time of
    /// |r_probe − (r_body + A(θ) s̄)| (m) with s̄ = `body_point` from body 0's centre of
    /// mass, body frame.
    RigidDeviation {
        rigid: &'static str,
        body_point: [f64; 3],
    },
    /// Dynamics; max over time of |a·b − c·d| for nodal vectors named (node, vector); with
    /// `c` = `d` = None, max |a·b|.
    NodalDots {
        a: (&'static str, &'static str),
        b: (&'static str, &'static str),
        c: Option<(&'static str, &'static str)>,
        d: Option<(&'static str, &'static str)>,
    },
    /// Modal analysis about the reference; frequency of mode `index` (1-based, Hz).
    ModeFrequency { index: usize },
    /// FFR beam frame read from node/element/section tables in the sample directory,
    /// `per_member` beam elements per tube, free–free; frequency of elastic mode `index`
    /// (1-based, after the six rigid-body modes, Hz).
    FrameFrequency { index: usize, per_member: usize },
    /// The assembly's first FFR body as reduced by the preprocessor; frequency of kept mode
    /// `index` (1-based, Hz).
    FfrFrequency { index: usize },
    /// Dynamics; max over time and over the nodes whose name starts with `prefix` of
    /// |ρ(t) − ρ(0)| / ρ(0), ρ the distance of the node position from the Z axis.
    RadialDeviation { prefix: &'static str },
    /// Dynamics; the deepest penetration (m) among the points of contact set `set` at the
    /// end.
    ContactPenetration { set: usize },
    /// Statics (`icada static`); the deepest penetration (m) among the points of contact set
    /// `set` at equilibrium.
    StaticPenetration { set: usize },
    /// Dynamics; body `body`'s acceleration along the unit `direction` from its centre's
    /// positions x at sample times t₀, t₀ + Δ, t₀ + 2Δ: (x₀ − 2x₁ + x₂)/Δ² (m/s²).
    SlopeAcceleration {
        body: usize,
        direction: [f64; 3],
        times: [f64; 3],
    },
    /// Dynamics; body `body`'s mean speed along the unit `direction` between two sample
    /// times (m/s).
    SlopeSpeed {
        body: usize,
        direction: [f64; 3],
        times: [f64; 2],
    },
}

/// A validation case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: &'static str,
    /// File name inside [`cases_dir`].
    pub sample: &'static str,
    pub quantity: &'static str,
    pub unit: &'static str,
    pub probe: &'static str,
    pub runs: Vec<Run>,
}

const OM_SH: &str = "beam2d-omar-shabana";
const HOEL: &str = "beam2d-hoel";
const BEAM3D: &str = "beam3d-yakoub-shabana";
const COUNTS: [usize; 5] = [5, 10, 20, 50, 100];

/// Printed digits carry up to half a unit in the last place: 7–9 significant digits.
const TABLE_TOL: f64 = 1e-6;

fn run(
    element: &'static str,
    formulation: &'static str,
    plane: &'static str,
    elements: usize,
) -> Run {
    Run {
        element: Some(element),
        formulation,
        plane: Some(plane),
        elements: Some(elements),
        mesh: None,
        sample: None,
        measure: Measure::Displacement(1),
        reference: None,
        source: "",
        tolerance: None,
        quantity: None,
        time: None,
    }
}

fn table13() -> Vec<Run> {
    // Thesis Table 13 (GCM; Om-Sh and higher-order element; plane strain and plane stress).
    let rows: [(usize, [f64; 4]); 4] = [
        (5, [-0.014690096, -0.017941054, -0.017979431, -0.019726994]),
        (10, [-0.014817360, -0.018138433, -0.018148212, -0.019936221]),
        (20, [-0.014845969, -0.018181342, -0.018183872, -0.019979401]),
        (50, [-0.014853811, -0.018193062, -0.018193509, -0.019991023]),
    ];
    let columns = [
        (OM_SH, "strain"),
        (HOEL, "strain"),
        (OM_SH, "stress"),
        (HOEL, "stress"),
    ];
    let mut runs = Vec::new();
    for (n, values) in rows {
        for ((element, plane), value) in columns.iter().zip(values) {
            runs.push(Run {
                reference: Some(value),
                source: "thesis Table 13",
                tolerance: Some(TABLE_TOL),
                ..run(element, "GCM", plane, n)
            });
        }
    }
    runs
}

fn table15() -> Vec<Run> {
    // Thesis Table 15 (plane stress), rows implemented here; HOEL is the higher-order
    // element with GCM.
    let rows: [(&str, &str, [f64; 5]); 6] = [
        (
            "GCM",
            OM_SH,
            [
                -0.01797943,
                -0.01814821,
                -0.01818387,
                -0.01819351,
                -0.018194876,
            ],
        ),
        (
            "ECM",
            OM_SH,
            [
                -0.01974402,
                -0.01994094,
                -0.01998069,
                -0.01999130,
                -0.019992806,
            ],
        ),
        (
            "EAS-1",
            OM_SH,
            [
                -0.01974404,
                -0.01994095,
                -0.01998069,
                -0.01999130,
                -0.019992806,
            ],
        ),
        (
            "EAS-2",
            OM_SH,
            [
                -0.01974414,
                -0.01994097,
                -0.01998069,
                -0.01999130,
                -0.019992806,
            ],
        ),
        (
            "SSM",
            OM_SH,
            [
                -0.01974403,
                -0.01994095,
                -0.01998069,
                -0.01999130,
                -0.019992806,
            ],
        ),
        (
            "HOEL",
            HOEL,
            [
                -0.01972699,
                -0.01993622,
                -0.01997940,
                -0.01999102,
                -0.019992674,
            ],
        ),
    ];
    let mut runs = Vec::new();
    for (name, element, values) in rows {
        let formulation = if name == "HOEL" { "GCM" } else { name };
        for (n, value) in COUNTS.into_iter().zip(values) {
            runs.push(Run {
                reference: Some(value),
                source: "thesis Table 15",
                tolerance: Some(TABLE_TOL),
                ..run(element, formulation, "stress", n)
            });
        }
    }
    runs
}

fn held_out(formulations: &[&'static str], source: &'static str, component: usize) -> Vec<Run> {
    let mut runs = Vec::new();
    for &f in formulations {
        let (element, formulation) = if f == "HOEL" {
            (HOEL, "GCM")
        } else {
            (OM_SH, f)
        };
        for n in COUNTS {
            runs.push(Run {
                source,
                measure: Measure::Displacement(component),
                ..run(element, formulation, "stress", n)
            });
        }
    }
    runs
}

/// Beam-theory tip displacements of the spatial cantilever samples.
pub mod beam_theory {
    /// Roots β_n L of the clamped–free Euler–Bernoulli beam, 1 + cos βL cosh βL = 0.
    pub const CANTILEVER_ROOTS: [f64; 5] = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
        10.995_540_734_875_467,
        14.137_168_391_046_47,
    ];

    /// Roots β_n L of the free–free Euler–Bernoulli beam, cos βL cosh βL = 1 (elastic modes).
    pub const FREE_FREE_ROOTS: [f64; 6] = [
        4.730_040_744_862_704,
        7.853_204_624_095_838,
        10.995_607_838_001_671,
        14.137_165_491_257_464,
        17.278_759_657_399_48,
        20.420_352_245_626_06,
    ];

    /// Bending frequency (Hz) (β L)² / (2π L²) √(EI/(ρA)) of a circular tube (radii in m).
    pub fn tube_bending_frequency(
        beta_l: f64,
        e: f64,
        rho: f64,
        length: f64,
        outer_radius: f64,
        inner_radius: f64,
    ) -> f64 {
        let (ro2, ri2) = (outer_radius * outer_radius, inner_radius * inner_radius);
        let area = std::f64::consts::PI * (ro2 - ri2);
        let i = std::f64::consts::PI / 4.0 * (ro2 * ro2 - ri2 * ri2);
        beta_l * beta_l / (2.0 * std::f64::consts::PI * length * length)
            * (e * i / (rho * area)).sqrt()
    }

    /// Natural frequency (Hz) of cantilever bending mode n (1-based) for a rectangular
    /// section height × width bending about the width axis.
    pub fn cantilever_frequency(
        n: usize,
        e: f64,
        rho: f64,
        length: f64,
        height: f64,
        width: f64,
    ) -> f64 {
        let i = width * height.powi(3) / 12.0;
        let a = width * height;
        let bl = CANTILEVER_ROOTS[n - 1];
        bl * bl / (2.0 * std::f64::consts::PI * length * length) * (e * i / (rho * a)).sqrt()
    }

    pub const E: f64 = 2.0e11;
    pub const NU: f64 = 0.3;
    pub const L: f64 = 1.0;
    pub const H: f64 = 0.02;
    pub const W: f64 = 0.01;
    pub const RHO: f64 = 7850.0;
    pub const G_ACC: f64 = 9.81;
    /// Transverse tip force of `beam3d_cantilever.toml` (N).
    pub const TIP: [f64; 3] = [0.0, -2.0, 1.0];
    /// Axial tip force of `beam3d_axial.toml` (N).
    pub const AXIAL: f64 = 1000.0;

    fn shear_compliance() -> f64 {
        let g = E / (2.0 * (1.0 + NU));
        let k = 10.0 * (1.0 + NU) / (12.0 + 11.0 * NU);
        1.0 / (k * g * H * W)
    }

    /// Timoshenko tip displacement [u_y, u_z] under the transverse tip force `TIP`.
    pub fn tip_load() -> [f64; 2] {
        let iz = W * H.powi(3) / 12.0;
        let iy = H * W.powi(3) / 12.0;
        [
            TIP[1] * (L.powi(3) / (3.0 * E * iz) + L * shear_compliance()),
            TIP[2] * (L.powi(3) / (3.0 * E * iy) + L * shear_compliance()),
        ]
    }

    /// Bar elongation F L / (E A) under `AXIAL`.
    pub fn axial() -> f64 {
        AXIAL * L / (E * H * W)
    }

    /// Timoshenko tip sag u_z under gravity −g ẑ, q = ρ g A.
    pub fn gravity() -> f64 {
        let q = RHO * G_ACC * H * W;
        let iy = H * W.powi(3) / 12.0;
        -(q * L.powi(4) / (8.0 * E * iy) + q * L * L / 2.0 * shear_compliance())
    }
}

fn beam3d_sweep(targets: &[(usize, Option<&'static str>, f64)], source: &'static str) -> Vec<Run> {
    let mut runs = Vec::new();
    for f in ["GCM", "ECM", "SSM"] {
        for n in [5, 10, 20, 50] {
            for &(component, quantity, reference) in targets {
                runs.push(Run {
                    plane: None,
                    measure: Measure::Displacement(component),
                    reference: Some(reference),
                    source,
                    quantity,
                    ..run(BEAM3D, f, "stress", n)
                });
            }
        }
    }
    runs
}

/// Closed-form references of the plate samples.
pub mod plate_theory {
    use std::f64::consts::PI;

    /// Plate-strip cantilever of `plate_strip.toml`: F L³(1−ν²)/(3EI) + F L/(G A), k_s = 1.
    pub fn strip_tip() -> f64 {
        let (e, nu, l, w, t, f): (f64, f64, f64, f64, f64, f64) =
            (2.0e11, 0.3, 1.0, 0.1, 0.01, -1.0);
        let i = w * t * t * t / 12.0;
        let g = e / (2.0 * (1.0 + nu));
        f * l.powi(3) * (1.0 - nu * nu) / (3.0 * e * i) + f * l / (g * w * t)
    }

    /// Cross-ply strip of `plate_strip_laminate.toml` by classical lamination theory in
    /// cylindrical bending: F L³/(3 w D11) + F L/(w Σ G_k t_k), k_s = 1.
    pub fn laminate_tip() -> f64 {
        let (e1, e2, nu12, g13, g23) = (1.4e11, 1.0e10, 0.3, 5.0e9, 3.5e9);
        let (l, w, f): (f64, f64, f64) = (1.0, 0.1, -1.0);
        let nu21 = nu12 * e2 / e1;
        let q11 = e1 / (1.0 - nu12 * nu21);
        let q22 = e2 / (1.0 - nu12 * nu21);
        // (z0, z1, Q̄11, G_xz) from the bottom: 0/90/90/0.
        let plies = [
            (-0.005, -0.0025, q11, g13),
            (-0.0025, 0.0, q22, g23),
            (0.0, 0.0025, q22, g23),
            (0.0025, 0.005, q11, g13),
        ];
        let d11: f64 = plies
            .iter()
            .map(|&(a, b, q, _)| q * (b * b * b - a * a * a) / 3.0)
            .sum();
        let shear: f64 = plies.iter().map(|&(a, b, _, g)| g * (b - a)).sum();
        f * l.powi(3) / (3.0 * w * d11) + f * l / (w * shear)
    }

    /// Homogeneous uniaxial compression to stretch 0.8 of the Mooney–Rivlin block
    /// (Table 11 coefficients): lateral stretch λ from S22 = 0 in principal form,
    /// S_i = 2μ10 I3^(−1/3)(1 − I1/(3c_i)) + 2μ01 I3^(−2/3)(I1 − c_i − 2I2/(3c_i)) + k(I3 − √I3)/c_i,
    /// solved by bisection; returns |J − 1| = 1 − 0.8 λ².
    pub fn mooney_rivlin_uniaxial_volume_change() -> f64 {
        let (mu10, mu01, k) = (2.5e6, 2.0e6, 1.33e8);
        let s22 = |lam: f64| {
            let c = [0.64, lam * lam, lam * lam];
            let i1 = c[0] + c[1] + c[2];
            let i2 = c[0] * c[1] + c[1] * c[2] + c[0] * c[2];
            let i3 = c[0] * c[1] * c[2];
            2.0 * mu10 * i3.powf(-1.0 / 3.0) * (1.0 - i1 / (3.0 * c[1]))
                + 2.0 * mu01 * i3.powf(-2.0 / 3.0) * (i1 - c[1] - 2.0 * i2 / (3.0 * c[1]))
                + k * (i3 - i3.sqrt()) / c[1]
        };
        let (mut lo, mut hi) = (1.0, 1.5);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if s22(lo) * s22(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let lam = 0.5 * (lo + hi);
        (1.0 - 0.8 * lam * lam).abs()
    }

    /// Exact shell volumes (m³) of the mass samples.
    pub const FLAT_VOLUME: f64 = 1.0 * 0.6 * 0.02;
    pub fn cylinder_volume() -> f64 {
        0.5 * PI * 0.4 * 0.5 * 0.01
    }
    pub fn ring_volume() -> f64 {
        4.0 * PI * PI * 0.5 * 0.15 * 0.01
    }
}

fn plate_run(
    sample: &'static str,
    formulation: &'static str,
    mesh: [usize; 2],
    measure: Measure,
) -> Run {
    Run {
        element: None,
        formulation,
        plane: None,
        elements: None,
        mesh: Some(mesh),
        sample: Some(sample),
        measure,
        reference: Some(0.0),
        source: "",
        tolerance: None,
        quantity: None,
        time: None,
    }
}

fn plate_mass_runs() -> Vec<Run> {
    let mut runs = vec![Run {
        quantity: Some("flat"),
        source: "exact volume: l w t",
        tolerance: Some(1e-10),
        ..plate_run(
            "plate_flat.toml",
            "GCM",
            [5, 3],
            Measure::MassError {
                exact_volume: plate_theory::FLAT_VOLUME,
                density: 7800.0,
            },
        )
    }];
    for n in [2, 4, 8, 16] {
        runs.push(Run {
            quantity: Some("cylinder 90°"),
            source: "exact volume: θ L R t",
            ..plate_run(
                "plate_cylinder.toml",
                "GCM",
                [n, 1],
                Measure::MassError {
                    exact_volume: plate_theory::cylinder_volume(),
                    density: 7800.0,
                },
            )
        });
    }
    for n in [8, 16, 32] {
        runs.push(Run {
            quantity: Some("torus ring"),
            source: "exact volume: 4π² R a t",
            ..plate_run(
                "plate_ring.toml",
                "GCM",
                [n, n / 2],
                Measure::MassError {
                    exact_volume: plate_theory::ring_volume(),
                    density: 1100.0,
                },
            )
        });
    }
    runs
}

fn plate_rigid_runs() -> Vec<Run> {
    let ring_l = 2.0 * std::f64::consts::PI * 0.5 / 12.0;
    let mut runs = Vec::new();
    let sets: [(&str, &str, f64, &[&str]); 3] = [
        (
            "plate_ring.toml",
            "isotropic",
            2.0e7,
            &["GCM", "ECM", "SSM"],
        ),
        (
            "plate_ring_laminate.toml",
            "laminate",
            1.2e10,
            &["GCM", "ECM", "SSM"],
        ),
        (
            "plate_ring_rubber.toml",
            "mooney-rivlin",
            6.0 * (2.5e6 + 2.0e6),
            &["GCM"],
        ),
    ];
    for (sample, quantity, modulus, formulations) in sets {
        for &f in formulations {
            runs.push(Run {
                quantity: Some(quantity),
                source: "rigid motion: zero strain, zero force",
                tolerance: Some(1e-10),
                ..plate_run(
                    sample,
                    f,
                    [12, 6],
                    Measure::RigidMotionForce {
                        unit_force: modulus * 0.01 * ring_l,
                    },
                )
            });
        }
    }
    runs
}

fn plate_bending_runs(sample: &'static str, reference: f64, source: &'static str) -> Vec<Run> {
    let mut runs = Vec::new();
    for f in ["GCM", "ECM", "SSM"] {
        for n in [4, 8, 16, 32] {
            runs.push(Run {
                reference: Some(reference),
                source,
                ..plate_run(sample, f, [n, 1], Measure::Displacement(2))
            });
        }
    }
    runs
}

fn plate_cantilever_runs() -> Vec<Run> {
    let held = |mesh: usize, step: f64, quantity: Option<&'static str>| Run {
        reference: None,
        quantity,
        source: "thesis Table 10, without local geometry [held out]",
        ..plate_run(
            "plate_cantilever.toml",
            "GCM",
            [mesh, mesh],
            Measure::FinalPosition {
                component: 2,
                step: Some(step),
            },
        )
    };
    let mut runs: Vec<Run> = [2, 3, 4, 5, 6, 8, 12, 16]
        .into_iter()
        .map(|n| held(n, 0.005, None))
        .collect();
    runs.push(held(8, 0.01, Some("step 0.01 s")));
    runs.push(held(8, 0.0025, Some("step 0.0025 s")));
    runs
}

/// High-accuracy ODE references for the rigid-body cases (classical RK4, small steps).
pub mod contact_theory;

pub mod rigid_theory {
    fn rk4<const N: usize>(
        f: impl Fn(&[f64; N]) -> [f64; N],
        y0: [f64; N],
        t: f64,
        steps: usize,
    ) -> [f64; N] {
        let h = t / steps as f64;
        let mut y = y0;
        let add = |a: &[f64; N], b: &[f64; N], s: f64| {
            let mut o = *a;
            for i in 0..N {
                o[i] += s * b[i];
            }
            o
        };
        for _ in 0..steps {
            let k1 = f(&y);
            let k2 = f(&add(&y, &k1, 0.5 * h));
            let k3 = f(&add(&y, &k2, 0.5 * h));
            let k4 = f(&add(&y, &k3, h));
            for i in 0..N {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    }

    /// Angle (rad) at time t ≥ ramp of a wheel of axle inertia `inertia` from rest under a
    /// torque ramped linearly over `ramp` to `torque` and then held:
    /// θ = (τ₀/J)(T²/6 + T(t − T)/2 + (t − T)²/2).
    pub fn ramped_drive_angle(torque: f64, inertia: f64, ramp: f64, t: f64) -> f64 {
        let (a, after) = (torque / inertia, t - ramp);
        a * (ramp * ramp / 6.0 + 0.5 * ramp * after + 0.5 * after * after)
    }

    /// Angle below the horizontal of a thin rod (L = 1 m) pinned at one end, released
    /// horizontal at rest: θ'' = (3g/2L) cos θ (rotation about the pin, I = mL²/3).
    pub fn pendulum_angle(t: f64) -> f64 {
        let (g, l) = (9.81, 1.0);
        rk4(
            |y: &[f64; 2]| [y[1], 1.5 * g / l * y[0].cos()],
            [0.0, 0.0],
            t,
            (t * 1e5) as usize,
        )[0]
    }

    /// Body angular velocity of the torque-free body of `free_body.toml` at time t by
    /// Euler's equations I ω̇ + ω × (I ω) = 0, I = diag(1, 2, 3), ω(0) = (0.3, 0.2, 2).
    pub fn free_body_angular_velocity(t: f64) -> [f64; 3] {
        let i = [1.0, 2.0, 3.0];
        rk4(
            |w: &[f64; 3]| {
                [
                    (i[1] - i[2]) * w[1] * w[2] / i[0],
                    (i[2] - i[0]) * w[2] * w[0] / i[1],
                    (i[0] - i[1]) * w[0] * w[1] / i[2],
                ]
            },
            [0.3, 0.2, 2.0],
            t,
            (t * 1e5) as usize,
        )
    }
}

/// ffr-beam-modes: the first of each bending pair (v, w equal for the tube), free–free
/// (mean-axis, modes 1, 3, …, 11) and cantilevered (modes 1, 3, …, 9).
fn ffr_beam_mode_runs() -> Vec<Run> {
    let bend =
        |beta_l: f64| beam_theory::tube_bending_frequency(beta_l, 2.1e11, 7850.0, 4.0, 0.02, 0.016);
    const FREE: [&str; 6] = [
        "free-free bending 1",
        "free-free bending 2",
        "free-free bending 3",
        "free-free bending 4",
        "free-free bending 5",
        "free-free bending 6",
    ];
    const CLAMPED: [&str; 5] = [
        "cantilever bending 1",
        "cantilever bending 2",
        "cantilever bending 3",
        "cantilever bending 4",
        "cantilever bending 5",
    ];
    // The first of each pair: modes 1, 3, 5, ….
    let runs = |sample: &'static str, roots: &[f64], labels: &[&'static str], source| {
        roots
            .iter()
            .zip(labels)
            .enumerate()
            .map(|(n, (&bl, &q))| Run {
                tolerance: Some(5e-3),
                ..rigid_run(
                    sample,
                    Measure::FfrFrequency { index: 2 * n + 1 },
                    Some(bend(bl)),
                    source,
                    Some(q),
                )
            })
            .collect::<Vec<Run>>()
    };
    let mut out = runs(
        "ffr_tube_free_free.toml",
        &beam_theory::FREE_FREE_ROOTS,
        &FREE,
        "Euler–Bernoulli free–free beam: f = (β L)² / (2π L²) √(EI/(ρA)); issue tolerance 0.5 %",
    );
    out.extend(runs(
        "ffr_tube_cantilever.toml",
        &beam_theory::CANTILEVER_ROOTS,
        &CLAMPED,
        "Euler–Bernoulli cantilever: f = (β L)² / (2π L²) √(EI/(ρA)); issue tolerance 0.5 %",
    ));
    out
}

fn rigid_run(
    sample: &'static str,
    measure: Measure,
    reference: Option<f64>,
    source: &'static str,
    quantity: Option<&'static str>,
) -> Run {
    Run {
        element: None,
        formulation: "GCM",
        plane: None,
        elements: None,
        mesh: None,
        sample: Some(sample),
        measure,
        reference,
        source,
        tolerance: None,
        quantity,
        time: None,
    }
}

fn ancf_history(
    sample: &'static str,
    sets: &[(&'static str, &'static str, Option<&'static str>)],
    times: &[f64],
    component: usize,
    displacement: bool,
    source: &'static str,
) -> Vec<Run> {
    let mut runs = Vec::new();
    for &(element, formulation, plane) in sets {
        for &t in times {
            runs.push(Run {
                element: Some(element),
                formulation,
                plane,
                elements: None,
                mesh: None,
                sample: Some(sample),
                measure: Measure::ProbeAt {
                    t,
                    component,
                    displacement,
                },
                reference: None,
                source,
                tolerance: None,
                quantity: None,
                time: Some(t),
            });
        }
    }
    runs
}

fn rigid_pendulum_runs() -> Vec<Run> {
    let mut runs: Vec<Run> = [0.5, 1.0, 1.5, 2.0]
        .into_iter()
        .map(|t| Run {
            time: Some(t),
            tolerance: Some(1e-4),
            ..rigid_run(
                "rigid_pendulum.toml",
                Measure::BodyRotation { t, axis: 2 },
                Some(rigid_theory::pendulum_angle(t)),
                "ODE θ'' = (3g/2L) cos θ by RK4, h = 1e-5 s",
                Some("angle below horizontal"),
            )
        })
        .collect();
    runs.push(rigid_run(
        "rigid_pendulum.toml",
        Measure::Energy {
            t_end: 10.0,
            step: 1e-3,
            statistic: EnergyStatistic::Drift,
        },
        Some(0.0),
        "energy conservation, HHT α = 0 (trapezoidal), 10 s",
        Some("energy drift h = 1e-3 s"),
    ));
    for step in [1e-3, 5e-4, 2.5e-4] {
        runs.push(rigid_run(
            "rigid_pendulum.toml",
            Measure::Energy {
                t_end: 10.0,
                step,
                statistic: EnergyStatistic::MaxDeviation,
            },
            Some(0.0),
            "bounded O(h²) energy oscillation of the trapezoidal rule, 10 s",
            Some(match step {
                s if s > 7e-4 => "energy error amplitude h = 1e-3 s",
                s if s > 3e-4 => "energy error amplitude h = 5e-4 s",
                _ => "energy error amplitude h = 2.5e-4 s",
            }),
        ));
    }
    runs
}

/// Which energy-conservation figure a [`Measure::Energy`] run reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnergyStatistic {
    /// Secular growth of the error envelope from the first to the second half of the run.
    Drift,
    /// Largest deviation over the run (bounded oscillation plus drift).
    MaxDeviation,
}

mod registry;
pub use registry::{cases, CASE_NAMES};
