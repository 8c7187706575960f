//! FFR beam frames (thesis §5.1.1, App. C.1): modes of straight steel beams against
//! Euler–Bernoulli, torsion and bar theory (`ffr-beam-modes`), and frame input errors.

mod common;

use icada_preprocessor::ffr_frame::{mesh_frame, FrameError, FrameMode, Member};
use icada_solver::ffr_beam::{BeamMaterial, Section};
use nalgebra::Vector3;
use std::f64::consts::PI;

const STEEL: BeamMaterial = BeamMaterial {
    youngs_modulus: 2.1e11,
    shear_modulus: 8.0e10,
    density: 7850.0,
};
/// A slender steel tube, 4 m long, 40 × 4 mm: rotary inertia (in the C.1 mass, absent from
/// Euler–Bernoulli theory) shifts the sixth free–free bending frequency by ≈ ½(βr)² = 0.2 %.
const LENGTH: f64 = 4.0;

fn beam(elements: usize) -> icada_preprocessor::ffr_frame::Frame {
    let member = Member {
        name: "tube".into(),
        points: vec![Vector3::zeros(), Vector3::new(LENGTH, 0.0, 0.0)],
        section: Section::tube(0.02, 0.016).unwrap(),
        elements_per_segment: elements,
        up: None,
    };
    mesh_frame(vec![member], STEEL, 1e-9).unwrap()
}

/// Which motion dominates a mode: 0 axial, 1 torsion, 2 bending (v or w).
fn kind(mode: &FrameMode) -> usize {
    let mut e = [0.0; 3];
    for (d, v) in mode.shape.iter().enumerate() {
        match d % 6 {
            0 => e[0] += v * v,
            3 => e[1] += v * v * 0.01,
            1 | 2 => e[2] += v * v,
            _ => {}
        }
    }
    (0..3).max_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap()
}

fn check(modes: &[FrameMode], skip: usize, bending: &[f64], torsion: &[f64], axial: &[f64]) {
    let s = Section::tube(0.02, 0.016).unwrap();
    let ei = STEEL.youngs_modulus * s.iy;
    let rho_a = STEEL.density * s.area;
    let bend = |beta_l: f64| beta_l * beta_l / (2.0 * PI * LENGTH * LENGTH) * (ei / rho_a).sqrt();
    let shear_wave = (STEEL.shear_modulus / STEEL.density).sqrt();
    let bar_wave = (STEEL.youngs_modulus / STEEL.density).sqrt();
    let mut by_kind: [Vec<f64>; 3] = Default::default();
    for m in &modes[skip..] {
        by_kind[kind(m)].push(m.frequency);
    }
    let mut worst: f64 = 0.0;
    // Bending modes come in equal pairs (v and w) for the tube.
    for (n, &bl) in bending.iter().enumerate() {
        let exact = bend(bl);
        for f in &by_kind[2][2 * n..2 * n + 2] {
            let rel = (f - exact) / exact;
            eprintln!("bending {}: {f:.4} Hz vs {exact:.4} Hz ({rel:+.2e})", n + 1);
            worst = worst.max(rel.abs());
        }
    }
    for (n, &factor) in torsion.iter().enumerate() {
        let exact = factor / LENGTH * shear_wave;
        let f = by_kind[1][n];
        let rel = (f - exact) / exact;
        eprintln!("torsion {}: {f:.3} Hz vs {exact:.3} Hz ({rel:+.2e})", n + 1);
        worst = worst.max(rel.abs());
    }
    for (n, &factor) in axial.iter().enumerate() {
        let exact = factor / LENGTH * bar_wave;
        let f = by_kind[0][n];
        let rel = (f - exact) / exact;
        eprintln!("axial {}: {f:.3} Hz vs {exact:.3} Hz ({rel:+.2e})", n + 1);
        worst = worst.max(rel.abs());
    }
    assert!(worst <= 5e-3, "worst relative error {worst:.3e}");
}

/// Free–free: six rigid modes, then bending β_nL = 4.730041, 7.853205, 10.995608,
/// 14.137165, 17.278760, 20.420352; torsion f = n/(2L)·√(G/ρ) (J = I_p for a tube); axial
/// f = n/(2L)·√(E/ρ).
#[test]
fn ffr_beam_modes_free_free() {
    let frame = beam(40);
    let modes = frame.modes(&[], 40).unwrap();
    let rigid_max = modes[..6].iter().map(|m| m.frequency).fold(0.0, f64::max);
    // Rigid modes come out at round-off: λ ≈ 1e-13 of the largest eigenvalue.
    assert!(
        rigid_max < 1e-2 * modes[6].frequency,
        "rigid modes {rigid_max}"
    );
    check(
        &modes,
        6,
        &[
            4.730041, 7.853205, 10.995608, 14.137165, 17.278760, 20.420352,
        ],
        &[0.5, 1.0],
        &[0.5],
    );
}

/// Cantilever (node 0 clamped): bending β_nL = 1.875104, 4.694091, 7.854757, 10.995541,
/// 14.137168, 17.278760; torsion and axial f = (2n − 1)/(4L)·c.
#[test]
fn ffr_beam_modes_cantilever() {
    let frame = beam(40);
    let modes = frame.modes(&[0], 40).unwrap();
    check(
        &modes,
        0,
        &[
            1.875104, 4.694091, 7.854757, 10.995541, 14.137168, 17.278760,
        ],
        &[0.25, 0.75],
        &[0.25],
    );
}

/// An L-shaped frame meshed with the ICS/ECS transformation has six rigid modes and the
/// same mass as its members; bad input is one error naming the entity.
#[test]
fn frame_input_errors_name_the_entity() {
    let tube = Section::tube(0.02, 0.016).unwrap();
    let member = |name: &str, a: Vector3<f64>, b: Vector3<f64>| Member {
        name: name.into(),
        points: vec![a, b],
        section: tube,
        elements_per_segment: 4,
        up: None,
    };
    let l = mesh_frame(
        vec![
            member("leg", Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)),
            member(
                "arm",
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(1.0, 1.0, 0.0),
            ),
        ],
        STEEL,
        1e-9,
    )
    .unwrap();
    assert_eq!(l.nodes.len(), 9);
    let modes = l.modes(&[], 7).unwrap();
    assert!(modes[5].frequency < 1e-2 * modes[6].frequency);
    let err = mesh_frame(
        vec![
            member("leg", Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)),
            member(
                "loose",
                Vector3::new(2.0, 0.0, 0.0),
                Vector3::new(3.0, 0.0, 0.0),
            ),
        ],
        STEEL,
        1e-9,
    )
    .unwrap_err();
    assert!(
        matches!(err, FrameError::Disconnected { parts: 2, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("`leg`") && err.to_string().contains("`loose`"));
    let err = l.modes(&[], 1000).unwrap_err();
    assert_eq!(
        err.to_string(),
        "1000 modes asked but the frame has 54 free coordinates"
    );
    assert!(Section::rectangle(0.0, 0.1)
        .unwrap_err()
        .to_string()
        .contains("width"));
    let err = mesh_frame(
        vec![member("dot", Vector3::zeros(), Vector3::zeros())],
        STEEL,
        1e-9,
    )
    .unwrap_err();
    assert!(err
        .to_string()
        .starts_with("member `dot`: segment 0 has zero length"));
}

/// `fsae-frame`: the 40-node, 89-tube FSAE space frame of `../shared/data/
/// fe_chassis_frame_xangoer/` (Tubo A, round 25.4 × 2.0 mm, steel), free–free. Six rigid
/// modes, then the 15 lowest elastic frequencies, converged in the member mesh: cubic beam
/// frequencies converge at O(h⁴), so the error of the 4-per-tube values is about
/// (f₂ − f₄)/15 (Richardson), held below 1e-3.
#[test]
fn fsae_frame_free_free_frequencies_converge() {
    let coarse = fsae_frame(2);
    let fine = fsae_frame(4);
    assert_eq!(fine.members.len(), 89);
    let total_length: f64 = fine.elements.iter().map(|e| e.length).sum();
    assert!((total_length - 38.58).abs() < 0.01, "{total_length}");
    let fa = coarse.modes(&[], 21).unwrap();
    let fb = fine.modes(&[], 21).unwrap();
    assert!(
        fb[5].frequency < 1e-2 * fb[6].frequency,
        "rigid {:?}",
        &fb[..7]
    );
    let mut worst: f64 = 0.0;
    for (n, (a, b)) in fa[6..].iter().zip(&fb[6..]).enumerate() {
        let rel = (a.frequency - b.frequency) / b.frequency;
        eprintln!(
            "fsae-frame mode {:>2}: {:9.3} Hz (2 per tube {:9.3} Hz, {rel:+.1e})",
            n + 1,
            b.frequency,
            a.frequency
        );
        worst = worst.max(rel.abs());
    }
    assert!(worst / 15.0 < 1e-3 && worst < 1e-2, "{worst:.2e}");
    assert!(fb[6].frequency > 1.0);
}

/// Frame tables with a missing node or an unknown section are refused at their line.
#[test]
fn frame_table_errors_name_file_and_line() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    std::fs::write(dir.join("nodes.csv"), "node_id,x,y,z\n0,0,0,0\n1,1,0,0\n").unwrap();
    std::fs::write(
        dir.join("sections.csv"),
        "Tube,E,G,D,t,rho,nu,Shape,Side\nA,2e11,8e10,0.0254,0.002,7850,0.3,Circular,\n",
    )
    .unwrap();
    let read = |elements: &str| {
        std::fs::write(dir.join("elements.csv"), elements).unwrap();
        icada_preprocessor::ffr_tables::read_frame_tables(
            &dir.join("nodes.csv"),
            &dir.join("elements.csv"),
            &dir.join("sections.csv"),
            2,
        )
    };
    let ok = read("id,i,j,section\n0,0,1,A\n").unwrap();
    assert_eq!(ok.elements.len(), 2);
    let err = read("id,i,j,section\n0,0,7,A\n").unwrap_err().to_string();
    assert!(
        err.ends_with("elements.csv:2: node 7 does not exist (2 nodes)"),
        "{err}"
    );
    let err = read("id,i,j,section\n0,0,1,B\n").unwrap_err().to_string();
    assert!(err.ends_with("elements.csv:2: no section `B`"), "{err}");
}

/// The FSAE frame reduced to 15 modes with nodal displacement reference conditions
/// (§5.4.2.2): node 0 (1.92, 0, 0) fixed in x, y, z, node 1 (0.64 m along y from it) in x
/// and z (rotations about z and x), node 2 (0.48 m along z) in x (rotation about y) — six
/// conditions, rank 6. Conditions along the offsets (node 1 in y, node 2 in z) restrain
/// nothing new and are refused, as are too few or repeated ones.
#[test]
fn fsae_frame_reduces_with_reference_conditions() {
    use icada_preprocessor::ffr_frame::{ReferenceCondition as Rc, ReferenceError};
    let frame = fsae_frame(2);
    let rc = |node, component| Rc { node, component };
    let ndrc = [rc(0, 0), rc(0, 1), rc(0, 2), rc(1, 0), rc(1, 2), rc(2, 0)];
    let along_offsets = [rc(0, 0), rc(0, 1), rc(0, 2), rc(1, 1), rc(1, 2), rc(2, 2)];
    let err = frame.reduce(&along_offsets, 15).unwrap_err();
    assert!(
        matches!(err, ReferenceError::RigidMotionLeft { free: 2, rank: 4 }),
        "{err}"
    );
    assert_eq!(frame.reference_rank(&ndrc).unwrap(), 6);
    let reduced = frame.reduce(&ndrc, 15).unwrap();
    let free_free = frame.modes(&[], 21).unwrap();
    for (i, m) in reduced.modes.iter().enumerate() {
        eprintln!(
            "fsae-frame reduced mode {:>2}: {:9.3} Hz (free-free {:9.3} Hz), damping {}",
            i + 1,
            m.frequency,
            free_free[6 + i].frequency,
            reduced.damping[i]
        );
    }
    // The conditions support the frame statically determinately: its modes differ from the
    // free–free ones (in the FFR body the reference motion restores them through M_rf), and
    // by the interlacing theorem for six constraints, λ_k ≤ λᶜ_k ≤ λ_{k+6}.
    for (k, m) in reduced.modes.iter().enumerate() {
        assert!(m.frequency > 0.0);
        assert!(m.frequency <= free_free[k + 6].frequency * (1.0 + 1e-9));
        assert!(m.frequency >= free_free[k].frequency * (1.0 - 1e-9));
    }
    assert_eq!(reduced.damping[4], 0.01);
    assert_eq!(reduced.damping[5], 0.05);
    let err = frame.reduce(&ndrc[..5], 15).unwrap_err();
    assert!(
        matches!(err, ReferenceError::RigidMotionLeft { free: 1, rank: 5 }),
        "{err}"
    );
    let err = frame.reduce(&[rc(0, 0), rc(0, 0)], 15).unwrap_err();
    assert!(err.to_string().contains("given twice"), "{err}");
}

/// FFR inertia invariants of the reduced FSAE frame: the mass and centre of mass of the
/// tubes, the inertia tensor against the thin-tube sum, and M_ff = S̄₁₁ + S̄₂₂ + S̄₃₃ equal
/// to Φᵀ M Φ = 1 for the mass-normalized modes.
#[test]
fn fsae_frame_inertia_invariants() {
    use icada_preprocessor::ffr_frame::ReferenceCondition as Rc;
    let frame = fsae_frame(2);
    let rc = |node, component| Rc { node, component };
    let ndrc = [rc(0, 0), rc(0, 1), rc(0, 2), rc(1, 0), rc(1, 2), rc(2, 0)];
    let reduced = frame.reduce(&ndrc, 15).unwrap();
    let inv = frame.invariants(&reduced);
    assert!((inv.mass - frame.mass()).abs() < 1e-9 * inv.mass);
    // Centre of mass and inertia of the tubes as lines (+ the section terms): direct sums.
    let (mut first, mut inertia) = (Vector3::zeros(), nalgebra::Matrix3::zeros());
    for m in &frame.members {
        let (a, b) = (m.points[0], m.points[1]);
        let len = (b - a).norm();
        let mass = STEEL_FSAE_DENSITY * m.section.area * len;
        first += (a + b) * 0.5 * mass;
        // ∫ (a + s(b − a))(…)ᵀ ds over [0, 1]: (a aᵀ + (a dᵀ + d aᵀ)/2 + d dᵀ/3), d = b − a.
        let d = b - a;
        let second = (a * a.transpose()
            + (a * d.transpose() + d * a.transpose()) * 0.5
            + d * d.transpose() / 3.0)
            * mass;
        inertia += nalgebra::Matrix3::identity() * second.trace() - second;
    }
    let centre = inv.first_moment / inv.mass;
    assert!((centre - first / inv.mass).norm() < 1e-12, "{centre}");
    // The section terms (ρ(I_y + I_z) per length about the tube axis) are tiny here.
    let rel = (inv.inertia() - inertia).norm() / inertia.norm();
    assert!(rel < 1e-3, "{rel:.2e}");
    let mff = inv.modal_mass();
    let err = (mff - nalgebra::DMatrix::<f64>::identity(15, 15))
        .abs()
        .max();
    assert!(err < 1e-9, "M_ff vs identity: {err:.2e}");
    eprintln!(
        "fsae-frame invariants: m = {:.4} kg, centre {:.4?} m, inertia diag {:.4?} kg m²",
        inv.mass,
        centre.as_slice(),
        [
            inv.inertia()[(0, 0)],
            inv.inertia()[(1, 1)],
            inv.inertia()[(2, 2)]
        ]
    );
}

const STEEL_FSAE_DENSITY: f64 = 7870.0;

/// The FSAE frame tables (`../shared/data/fe_chassis_frame_xangoer/`), `k` beams per tube.
fn fsae_frame(k: usize) -> icada_preprocessor::ffr_frame::Frame {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/fe_chassis_frame_xangoer");
    icada_preprocessor::ffr_tables::read_frame_tables(
        &dir.join("nodes.csv"),
        &dir.join("elements.csv"),
        &dir.join("sections_tubos_atualizado.csv"),
        k,
    )
    .unwrap()
}

/// ffr-l-frame: an L-shaped frame (two 1 m steel tubes meeting at 90°, the arm along x, the
/// leg along y, clamped at the arm's root) meshed by the frame mesher with the constant
/// ECS → ICS transformations C̄, against the same frame assembled by hand in one straight
/// global coordinate system with each element's matrices explicitly rotated,
/// K = Σ Tᵀ K_e T, T = diag(Rᵀ, Rᵀ, Rᵀ, Rᵀ). The modes agree to round-off; the frame turned
/// by an arbitrary rotation keeps its frequencies.
#[test]
fn ffr_l_frame_ics_equals_explicit_rotation() {
    use icada_solver::ffr_beam::{mass_matrix, stiffness_matrix};
    use nalgebra::{Matrix3, Rotation3, SMatrix};
    let n = 6;
    let section = Section::tube(0.02, 0.016).unwrap();
    let member = |name: &str, a: Vector3<f64>, b: Vector3<f64>| Member {
        name: name.into(),
        points: vec![a, b],
        section,
        elements_per_segment: n,
        up: None,
    };
    let corner = Vector3::new(1.0, 0.0, 0.0);
    let l_frame = |rot: Matrix3<f64>| {
        mesh_frame(
            vec![
                member("arm", Vector3::zeros(), rot * corner),
                member("leg", rot * corner, rot * Vector3::new(1.0, 1.0, 0.0)),
            ],
            STEEL,
            1e-9,
        )
        .unwrap()
    };
    let frame = l_frame(Matrix3::identity());
    let root = frame.nodes.iter().position(|p| p.norm() < 1e-12).unwrap();
    let count = 12;
    let ics = frame.modes(&[root], count).unwrap();

    // By hand: nodes 0..=n along the arm, n..=2n along the leg (node n the corner).
    let nodes = 2 * n + 1;
    let mut k = faer::Mat::<f64>::zeros(6 * nodes, 6 * nodes);
    let mut m = faer::Mat::<f64>::zeros(6 * nodes, 6 * nodes);
    let le = 1.0 / n as f64;
    for e in 0..2 * n {
        let dir = if e < n { Vector3::x() } else { Vector3::y() };
        // Local axes: x along the element, z global z, y = z × x.
        let r = Matrix3::from_columns(&[dir, Vector3::z().cross(&dir), Vector3::z()]);
        let mut t = SMatrix::<f64, 12, 12>::zeros();
        for b in 0..4 {
            t.fixed_view_mut::<3, 3>(3 * b, 3 * b)
                .copy_from(&r.transpose());
        }
        let ke = t.transpose() * stiffness_matrix(le, &section, &STEEL) * t;
        let me = t.transpose() * mass_matrix(le, &section, STEEL.density) * t;
        let dof = |a: usize| 6 * (e + a / 6) + a % 6;
        for a in 0..12 {
            for b in 0..12 {
                k[(dof(a), dof(b))] += ke[(a, b)];
                m[(dof(a), dof(b))] += me[(a, b)];
            }
        }
    }
    let free: Vec<usize> = (6..6 * nodes).collect();
    let kf = faer::Mat::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let mf = faer::Mat::from_fn(free.len(), free.len(), |i, j| m[(free[i], free[j])]);
    let (values, _) = icada_solver::modes::symmetric_generalized(&kf, &mf).unwrap();
    let mut worst: f64 = 0.0;
    for (i, mode) in ics.iter().enumerate() {
        let explicit = values[i].sqrt() / (2.0 * PI);
        worst = worst.max((mode.frequency - explicit).abs() / explicit);
    }
    eprintln!(
        "ffr-l-frame: {count} clamped modes {:.4}…{:.4} Hz, ICS vs explicit rotation max rel. diff {worst:.2e}",
        ics[0].frequency,
        ics[count - 1].frequency
    );
    assert!(worst < 1e-9, "{worst}");
    // The same frame turned in space.
    let turned = l_frame(Rotation3::from_euler_angles(0.4, -1.1, 2.3).into_inner());
    let root = turned.nodes.iter().position(|p| p.norm() < 1e-12).unwrap();
    let moved = turned.modes(&[root], count).unwrap();
    for (a, b) in ics.iter().zip(&moved) {
        assert!(
            (a.frequency - b.frequency).abs() < 1e-9 * a.frequency,
            "{} vs {}",
            a.frequency,
            b.frequency
        );
    }
}

/// The sparse shift-invert Lanczos path against the dense Cholesky-reduced solver (FSAE
/// frame, 2 elements per tube, free–free: six rigid modes at zero, then the elastic ones).
/// Measured: frequencies agree to 3e-9; the eigen-residuals ‖Kφ − ω²Mφ‖/‖Kφ‖ are 3.2e-8
/// (sparse) against 1.0e-2 (dense, whose explicit L⁻¹ of the badly scaled mass, with
/// translational and small rotary inertias, loses accuracy in the shapes).
#[test]
fn fsae_frame_sparse_modes_match_dense() {
    use icada_preprocessor::ffr_frame::EigenMethod;
    let frame = fsae_frame(2);
    let t0 = std::time::Instant::now();
    let dense = frame.modes_using(&[], 21, EigenMethod::Dense).unwrap();
    let t1 = std::time::Instant::now();
    let sparse = frame.modes_using(&[], 21, EigenMethod::Sparse).unwrap();
    let t2 = std::time::Instant::now();
    eprintln!(
        "FSAE 774 coordinates, 21 modes: dense {:.3} s, sparse {:.3} s",
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64()
    );
    // ‖Kφ − ω²Mφ‖ / ‖Kφ‖ of each solver's pair.
    let (k, m) = frame.matrices();
    let residual = |mode: &icada_preprocessor::ffr_frame::FrameMode| {
        let n = mode.shape.len();
        let phi = faer::Mat::from_fn(n, 1, |i, _| mode.shape[i]);
        let l = (2.0 * PI * mode.frequency).powi(2);
        let kp = &k * &phi;
        let r = &kp - (&m * &phi) * faer::Scale(l);
        r.norm_l2() / kp.norm_l2()
    };
    let (mut worst_dense, mut worst_sparse): (f64, f64) = (0.0, 0.0);
    for (a, b) in dense[6..].iter().zip(&sparse[6..]) {
        worst_dense = worst_dense.max(residual(a));
        worst_sparse = worst_sparse.max(residual(b));
    }
    eprintln!("relative residuals: dense {worst_dense:.2e}, sparse {worst_sparse:.2e}");
    for (i, (a, b)) in dense.iter().zip(&sparse).enumerate() {
        if i < 6 {
            assert!(b.frequency < 1e-3, "rigid {i}: {}", b.frequency);
            continue;
        }
        assert!(
            (a.frequency - b.frequency).abs() < 1e-8 * a.frequency,
            "mode {i}: {} vs {}",
            a.frequency,
            b.frequency
        );
    }
    assert!(worst_sparse < 1e-7, "{worst_sparse}");
}

/// Mean-axis (Tisserand) conditions: the kept modes are the free–free elastic ones, and the
/// modal first moment S̄ and the linear rotational coupling ∫ρ ū₀ × S vanish (the body frame
/// follows the mean motion).
#[test]
fn fsae_frame_mean_axis_conditions() {
    let frame = fsae_frame(2);
    let reduced = frame.reduce_mean_axis(15).unwrap();
    let free = frame.modes(&[], 21).unwrap();
    for (a, b) in reduced.modes.iter().zip(&free[6..]) {
        assert!((a.frequency - b.frequency).abs() < 1e-9 * b.frequency);
    }
    let inv = frame.invariants(&reduced);
    // Scale: m × the largest modal translation.
    let umax = reduced
        .modes
        .iter()
        .flat_map(|m| m.shape.iter())
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    let scale = inv.mass * umax;
    let s_bar = inv.s_bar.amax();
    let coupling = (0..15)
        .map(|j| {
            let c = |a: usize, b: usize| inv.i_kl[a][b][j] - inv.i_kl[b][a][j];
            c(1, 2).abs().max(c(2, 0).abs()).max(c(0, 1).abs())
        })
        .fold(0.0_f64, f64::max);
    eprintln!(
        "mean axes: |S̄| {:.2e}, |∫ρ ū₀ × S| {:.2e} of m·u_max",
        s_bar / scale,
        coupling / scale
    );
    assert!(s_bar < 1e-9 * scale && coupling < 1e-9 * scale);
    assert!(matches!(
        frame.reduce_mean_axis(6 * frame.nodes.len()),
        Err(icada_preprocessor::ffr_frame::ReferenceError::Frame(
            FrameError::TooManyModes { .. }
        ))
    ));
}

/// Craig–Bampton: fixed-interface modes plus static constraint modes at the tip of the
/// cantilevered tube reproduce the static tip deflection F L³/(3EI) (exact at the nodes for
/// cubic beam elements) that the same number of normal modes only approaches; the reduced
/// frequencies bound the full ones from above (Rayleigh–Ritz).
#[test]
fn craig_bampton_static_modes_capture_the_tip_deflection() {
    use icada_preprocessor::ffr_frame::ReferenceCondition as Rc;
    let frame = beam(20);
    let root = frame.nodes.iter().position(|p| p.norm() < 1e-12).unwrap();
    let tip = frame
        .nodes
        .iter()
        .position(|p| (p.x - LENGTH).abs() < 1e-12)
        .unwrap();
    let clamp: Vec<Rc> = (0..6)
        .map(|c| Rc {
            node: root,
            component: c,
        })
        .collect();
    let s = Section::tube(0.02, 0.016).unwrap();
    let force = 100.0;
    let exact = force * LENGTH.powi(3) / (3.0 * STEEL.youngs_modulus * s.iy);
    let tip_deflection = |reduced: &icada_preprocessor::ffr_frame::ReducedFrame| {
        let body = frame.modal_body(reduced);
        let dof = 6 * tip + 1;
        let q_gen = nalgebra::DVector::from_fn(reduced.modes.len(), |j, _| {
            reduced.modes[j].shape[dof] * force
        });
        let q = body.stiffness.clone().lu().solve(&q_gen).unwrap();
        let u: f64 = (0..reduced.modes.len())
            .map(|j| q[j] * reduced.modes[j].shape[dof])
            .sum();
        (u, body.frequencies)
    };
    let cb = frame.reduce_craig_bampton(&clamp, &[tip], 4).unwrap();
    assert_eq!(cb.modes.len(), 10);
    let normal = frame.reduce(&clamp, 10).unwrap();
    let (u_cb, f_cb) = tip_deflection(&cb);
    let (u_modal, f_modal) = tip_deflection(&normal);
    let (e_cb, e_modal) = ((u_cb - exact) / exact, (u_modal - exact) / exact);
    eprintln!(
        "Craig–Bampton tip deflection {u_cb:.6e} m ({e_cb:+.1e}), 10 normal modes {u_modal:.6e} m ({e_modal:+.1e}), F L³/3EI = {exact:.6e} m"
    );
    assert!(e_cb.abs() < 1e-9, "{e_cb}");
    assert!(e_modal.abs() > 1e-4, "{e_modal}");
    // The reduced body's frequencies are upper bounds of the full cantilever's.
    let full = frame.modes(&[root], 10).unwrap();
    for (k, f) in f_cb.iter().enumerate() {
        assert!(*f >= full[k].frequency * (1.0 - 1e-9), "mode {k}: {f}");
    }
    // More fixed-interface modes: the first frequency converges from above (measured
    // 5.8e-5 with 4 and smaller with 8).
    let (_, f_cb8) = tip_deflection(&frame.reduce_craig_bampton(&clamp, &[tip], 8).unwrap());
    let err = |f: f64| (f - full[0].frequency) / full[0].frequency;
    eprintln!(
        "first frequency error: Craig–Bampton 4 + 6 {:.2e}, 8 + 6 {:.2e}",
        err(f_cb[0]),
        err(f_cb8[0])
    );
    assert!(err(f_cb8[0]) < err(f_cb[0]) && err(f_cb[0]) < 1e-3);
    assert!((f_modal[0] - full[0].frequency).abs() < 1e-9 * full[0].frequency);
}
