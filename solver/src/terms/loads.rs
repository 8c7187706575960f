//! Applied loads on the ANCF coordinates: nodal load sets F_i scaled by their time functions
//! and the system's gravity ∫ρSᵀg dV₀ ([`crate::model::StructuralModel::external_load`]); in statics
//! every load at its full magnitude times the load factor. They do not depend on q.

use super::{Context, ForceTerm, State};
use crate::multibody::system::Loading;

/// Nodal loads and gravity on the ANCF elements.
#[derive(Debug)]
pub struct AncfLoads;

impl ForceTerm for AncfLoads {
    fn name(&self) -> &'static str {
        "ancf-loads"
    }

    fn does_work(&self) -> bool {
        true
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        let structural = &cx.system.structural;
        let asm = &cx.pattern.asm;
        let gravity = &cx.system.gravity.as_slice()[..structural.dimension];
        let f = match s.loading {
            Loading::At(t) => asm.reduce(&structural.external_load(gravity, |f| f.value(t))),
            Loading::Static(factor) => asm
                .reduce(&structural.external_load(gravity, |_| 1.0))
                .into_iter()
                .map(|x| factor * x)
                .collect(),
        };
        super::add_scaled(out, &f, 1.0);
    }
}
