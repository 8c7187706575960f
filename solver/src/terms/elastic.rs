//! Elastic forces of the ANCF elements, Q_e = ∫ (∂ε/∂e)ᵀ σ dV₀, and their tangent
//! K_e = ∂Q_e/∂e, from the element kernels ([`crate::elements`]) in one pass, assembled over
//! the velocity transformation by [`crate::assembly::Assembler::internal_with_rates`]; with
//! the structural damping of damped elements (σ = D(ε + α ε̇),
//! [`crate::elements::Element::add_elastic_damped`], one kernel pass per element): its
//! ∂Q_d/∂ė enters the element blocks weighted by c_D/c_K ([`Context::rate_weight`]), as
//! those blocks are scaled by c_K.

use super::{Context, ForceTerm, State};

/// The elastic elements.
#[derive(Debug)]
pub struct Elastic;

impl ForceTerm for Elastic {
    fn name(&self) -> &'static str {
        "elastic"
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        stiffness: Option<&mut [f64]>,
    ) {
        let structural = &cx.system.structural;
        if structural.elements.is_empty() {
            return;
        }
        let ns = cx.system.structural_count();
        let rates = Some((&s.v[..ns], cx.rate_weight));
        let q = cx
            .pattern
            .asm
            .internal_with_rates(structural, &s.q[..ns], rates, stiffness);
        super::add_scaled(out, &q, -1.0);
    }
}
