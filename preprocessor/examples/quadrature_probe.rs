use icada_preprocessor::beam_mesh::*;
use icada_solver::elements::*;
use icada_solver::material::*;
use icada_solver::statics::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = if args[1] == "ho" {
        ElementKind::Beam2dHigherOrder
    } else {
        ElementKind::Beam2dOmarShabana
    };
    let plane = if args[2] == "strain" {
        Plane::Strain
    } else {
        Plane::Stress
    };
    let f = Formulation::parse(&args[3]).unwrap();
    let nx: usize = args[4].parse().unwrap();
    let ny: usize = args[5].parse().unwrap();
    let mat = LinearElastic {
        youngs_modulus: 2e11,
        poisson_ratio: 0.3,
        density: 7800.0,
    };
    for n in [5, 10, 20, 50, 100] {
        let spec = BeamSpec {
            kind,
            formulation: f,
            plane,
            material: mat,
            shear_correction: kind.default_shear_correction(&mat),
            length: 1.0,
            height: 0.01,
            width: 0.01,
            quadrature: QuadratureOrder {
                length: nx,
                height: ny,
                width: 1,
            },
        };
        let mut m = empty_model("t", 2);
        let nodes = add_beam(
            &mut m,
            "b",
            &CentreLine::Line {
                start: vec![0.0, 0.0],
                end: vec![1.0, 0.0],
                height_direction: None,
            },
            n,
            &spec,
        )
        .unwrap();
        let first = m.nodes[nodes[0]].first_coordinate;
        for i in 0..6 {
            m.fixed[first + i] = true;
        }
        let last = m.nodes[*nodes.last().unwrap()].first_coordinate;
        m.nodal_loads[last + 1] = -10.0;
        let sol = solve_static(&m, &StaticSettings::default()).unwrap();
        println!("{n} {:.9} it={}", sol.p[last + 1], sol.iterations);
    }
}
