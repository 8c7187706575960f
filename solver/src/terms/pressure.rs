//! Follower pressure on plate surfaces (Nanson's formula, §2.2.1, [`crate::pressure`]): the
//! force and its load stiffness from the same kernel pass; the stiffness enters the element
//! blocks with the sign of K = −∂F/∂q.

use super::{Context, ForceTerm, State};

/// The pressure loads.
#[derive(Debug)]
pub struct Pressure;

impl ForceTerm for Pressure {
    fn name(&self) -> &'static str {
        "pressure"
    }

    fn does_work(&self) -> bool {
        true
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        stiffness: Option<&mut [f64]>,
    ) {
        let structural = &cx.system.structural;
        if structural.pressures.is_empty() {
            return;
        }
        let ns = cx.system.structural_count();
        let f = cx.pattern.asm.follower(
            structural,
            &s.q[..ns],
            |l| s.loading.factor(&l.function) * l.pressure,
            stiffness,
        );
        super::add_scaled(out, &f, 1.0);
    }
}
