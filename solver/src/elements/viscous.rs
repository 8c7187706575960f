//! Structural (Kelvin–Voigt) damping of the energy terms: the stress σ = D(ε + α ε̇) of a
//! linear law, with the retardation time α (s) of Chrono's "structural damping coefficient".
//!
//! With ε̇ = ½(ḞᵀF + FᵀḞ) (Voigt, engineering shear) the viscous stress is σ_d = α D ε̇ and
//! its force the virtual work Q_d = ∫ (∂ε/∂e)ᵀ σ_d dV₀. Its derivatives are
//! - ∂Q_d/∂ė = ∫ Bᵀ α D B dV₀ (B = ∂ε/∂e = ∂ε̇/∂ė), symmetric;
//! - ∂Q_d/∂e = ∫ Bᵀ α D B(Ḟ) dV₀ + ∫ δ_ac g_kᵀ S_d g_l dV₀, where B(Ḟ) is the
//!   strain–displacement matrix written with Ḟ in place of F (∂ε̇/∂e) and S_d the tensor of σ_d.
//!
//! The Newton matrix takes c_K ∂Q_d/∂e + c_D ∂Q_d/∂ė = ∫ Bᵀ α D (c_K B(Ḟ) + c_D B) + c_K G(S_d).
//! With the elastic force in the same pass (σ = D(ε + α ε̇), as the element pass of damped
//! elements evaluates it) the whole tangent is ∫ Bᵀ D B((c_K + c_D α) F + c_K α Ḟ) + c_K G(S),
//! B being linear in F: one batched product per point ([`super::tangent_batch`]), its F, Ḟ
//! and σ taken from the force pass over the point blocks ([`super::point_blocks`]).
//! The kernel is the project's own.

use super::continuum::{stress_tensor, Constitutive, Law, PointState, Term};
use super::tangent_batch::{PlainTangent, TANGENT_SCRATCH};

impl<const D: usize, const N: usize, const V: usize> Law<D, N, V> {
    /// Whether every term is an energy term with a linear law (the damping needs D constant).
    pub fn supports_structural_damping(&self) -> bool {
        self.terms.iter().all(|t| {
            matches!(
                t,
                Term::Plain {
                    law: Constitutive::Linear(_) | Constitutive::Isotropic { .. },
                    ..
                }
            )
        })
    }

    /// Adds the viscous force Q_d(e, ė) with retardation time `alpha` (s) at displacement
    /// `u = e − e₀` and rates `v` (with `elastic`, the elastic force Q_e(e) as well, in the
    /// same pass); with `tangent = (c_K, c_D, K)`, adds c_K ∂Q/∂e + c_D ∂Q/∂ė of that force
    /// to K (row-major (D·N)²).
    ///
    /// Together, σ = D(ε + α ε̇) and the tangent is one product per point,
    /// ∫ Bᵀ D ((c_K + c_D α) B + c_K α B(Ḟ)) dV₀ + c_K G(S).
    #[allow(clippy::too_many_arguments)]
    pub fn add_viscoelastic(
        &self,
        alpha: f64,
        e: &[f64],
        u: &[f64],
        v: &[f64],
        q: &mut [f64],
        tangent: Option<(f64, f64, &mut [f64])>,
        elastic: bool,
    ) {
        // The force is the block pass with or without the tangent; with it, the pass hands
        // each point's F, Ḟ and σ to the tangent.
        let Some((c_k, c_d, kmat)) = tangent else {
            for term in &self.terms {
                if let Term::Plain { points, law } = term {
                    points.add_force(law, u, Some((v, alpha)), elastic, q, None);
                }
            }
            return;
        };
        let own = c_d * alpha + if elastic { c_k } else { 0.0 };
        // Every term is linear here, so the pair tensor (when formed) covers them all.
        if let Some(pairs) = self.pair_tensor() {
            for term in &self.terms {
                if let Term::Plain { points, law } = term {
                    points.add_force(law, u, Some((v, alpha)), elastic, q, None);
                }
            }
            pairs.add_tangent::<D, N>(e, u, Some((v, alpha)), elastic, c_k, own, kmat);
            return;
        }
        TANGENT_SCRATCH.with_borrow_mut(|scratch| {
            let mut batch = PlainTangent::<D, N, V>::new(scratch, false);
            for term in &self.terms {
                let Term::Plain { points, law } = term else {
                    continue;
                };
                // Linear laws only (checked when the damping is set): D is constant.
                let d = law.linear_matrix().expect("a linear law");
                let mut visit = |s: &PointState<D, N, V>| {
                    batch.make_room();
                    let stress = c_k * stress_tensor::<D, V>(&s.sigma);
                    let rate = [(&s.fdot, c_k * alpha)];
                    let p = &s.point;
                    batch.push_combined(&s.f, own, &rate, &p.g, &d, &stress, p.w);
                };
                points.add_force(law, u, Some((v, alpha)), elastic, q, Some(&mut visit));
            }
            batch.finish(kmat);
        });
    }
}
