//! Applied loads on the ANCF coordinates: nodal load sets F_i scaled by their time functions
//! ([`crate::model::StructuralModel::nodal_load`]) and the system's gravity ∫ρSᵀg dV₀, linear
//! in g, from the per-axis unit loads the assembler forms once
//! ([`crate::assembly::Assembler::add_gravity_load`]); in statics every load at its full
//! magnitude times the load factor. They do not depend on q.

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
        // Dynamics: each set at its time function's value; statics: all at the load factor.
        let (factor, time) = match s.loading {
            Loading::At(t) => (1.0, Some(t)),
            Loading::Static(factor) => (factor, None),
        };
        if !structural.load_sets.is_empty() {
            let nodal = asm.reduce(&structural.nodal_load(|f| time.map_or(1.0, |t| f.value(t))));
            super::add_scaled(out, &nodal, factor);
        }
        asm.add_gravity_load(structural, gravity, factor, out);
    }
}
