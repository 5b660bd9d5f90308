//! The reduced (Spong) flexible-joint model, eqs (1)–(2) of the paper (docs/equations.md §1):
//!
//! ```text
//! M(ql) q̈l + C(ql, q̇l) q̇l + g(ql) + Fvl q̇l + Fcl·sgn(q̇l) + K (ql − qm) = τext   (1)
//! J q̈m + Fvm q̇m + Fcm·sgn(q̇m) + K (qm − ql) = τm                                (2)
//! ```
//!
//! for any generated robot `R: RigidDynamics<N, P>` (M, C, g and Fvl q̇l from its base
//! parameters β). The Coulomb terms are optional (zero unless set with
//! [`FlexibleJointModel::with_coulomb`]); τext is an external link torque, the hard
//! stops of [`crate::stops`] when they are enabled, zero otherwise.
//!
//! The plant's true parameters ([`RobotParameters`]: β, K, J, Fvm) are held apart
//! from any controller's, so a parameter error is set by perturbing the plant's copy
//! ([`Perturbation::apply`]).

use core::marker::PhantomData;

use fjr_core::spd::Ldlt;
use fjr_core::{JointState, RobotParameters};
use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::error::{nonnegative, positive, PlantError};

/// A parameter error: how the plant's true parameters differ from the nominal ones
/// a controller is given.
///
/// Every one of the P + 3n parameters (β, then k, J, Fvm, in that order) is
/// multiplied by its own factor 1 + δ. Structural zeros stay zero.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Perturbation {
    /// δ drawn independently, uniform in [−fraction, +fraction], from a ChaCha8
    /// stream seeded with `seed` (β first, then k, J, Fvm): reproducible everywhere.
    Uniform {
        /// Largest relative error, in [0, 1).
        fraction: f64,
        /// Seed of the draw.
        seed: u64,
    },
    /// δ = `fraction` exactly for every parameter (e.g. 0.10: all 10 % high).
    Scale {
        /// The relative error, > −1.
        fraction: f64,
    },
}

impl Perturbation {
    /// `parameters` with this parameter error applied.
    pub fn apply<const N: usize, const P: usize>(&self, parameters: &RobotParameters<N, P>) -> Result<RobotParameters<N, P>, PlantError> {
        let mut draw: Box<dyn FnMut() -> f64> = match *self {
            Perturbation::Uniform { fraction, seed } => {
                if !(fraction.is_finite() && (0.0..1.0).contains(&fraction)) {
                    return Err(PlantError::Invalid { what: "perturbation fraction", reason: "must be in [0, 1)" });
                }
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                Box::new(move || if fraction == 0.0 { 0.0 } else { rng.random_range(-fraction..=fraction) })
            }
            Perturbation::Scale { fraction } => {
                if !(fraction.is_finite() && fraction > -1.0) {
                    return Err(PlantError::Invalid { what: "perturbation fraction", reason: "must be finite and > -1" });
                }
                Box::new(move || fraction)
            }
        };
        let mut scale = |v: &mut [f64]| v.iter_mut().for_each(|x| *x *= 1.0 + draw());
        let mut p = *parameters;
        scale(p.beta.as_mut_slice());
        scale(p.flexible.k.as_mut_slice());
        scale(p.flexible.j.as_mut_slice());
        scale(p.flexible.fvm.as_mut_slice());
        p.validate()?;
        Ok(p)
    }
}

/// Coulomb friction on links (Fcl) and rotors (Fcm), added to eqs (1)–(2) as
/// Fc·sgn(q̇), with sgn smoothed to tanh(q̇ / v_s).
///
/// Why smoothed: a discontinuous sgn makes a fixed-step integrator chatter around
/// q̇ = 0 and the adaptive one stall there. The tanh is a viscous slope Fc / v_s
/// near rest; RK4 at step h stays stable while h·Fc/(v_s·m) ≲ 2.7 for the smallest
/// effective inertia m on the joint (on the rig, m ≈ λmin{M} = 0.0091 and
/// Fc = 0.05 N·m, v_s = 1e-3 rad/s, h = 0.1 ms give 0.55).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoulombFriction<const N: usize> {
    /// Link-side Coulomb torques Fcl (≥ 0).
    pub link: SVector<f64, N>,
    /// Rotor-side Coulomb torques Fcm (≥ 0).
    pub rotor: SVector<f64, N>,
    /// Velocity scale v_s of the tanh (> 0).
    pub velocity_scale: f64,
}

impl<const N: usize> CoulombFriction<N> {
    /// Checked: torques finite and ≥ 0, velocity scale finite and > 0.
    pub fn new(link: SVector<f64, N>, rotor: SVector<f64, N>, velocity_scale: f64) -> Result<Self, PlantError> {
        for i in 0..N {
            nonnegative("Coulomb link torque", link[i])?;
            nonnegative("Coulomb rotor torque", rotor[i])?;
        }
        positive("Coulomb velocity scale", velocity_scale)?;
        Ok(Self { link, rotor, velocity_scale })
    }

    /// Fc ∘ tanh(q̇ / v_s) for the torques `fc`.
    fn torque(&self, fc: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        fc.zip_map(qd, |f, v| f * (v / self.velocity_scale).tanh())
    }
}

/// M(q_l) was not positive definite (its Cholesky factorization failed) at `ql`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IndefiniteMass<const N: usize> {
    /// Where.
    pub ql: SVector<f64, N>,
}

/// Link and rotor accelerations (q̈_l, q̈_m) of eqs (1)–(2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerations<const N: usize> {
    /// q̈_l.
    pub qldd: SVector<f64, N>,
    /// q̈_m.
    pub qmdd: SVector<f64, N>,
}

/// The flexible-joint robot of eqs (1)–(2) for the generated robot `R` with its true
/// parameters.
#[derive(Clone, Copy, Debug)]
pub struct FlexibleJointModel<R, const N: usize, const P: usize> {
    params: RobotParameters<N, P>,
    /// 1/J, so that q̈m takes no division per evaluation.
    inverse_rotor_inertia: SVector<f64, N>,
    coulomb: Option<CoulombFriction<N>>,
    robot: PhantomData<fn() -> R>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> FlexibleJointModel<R, N, P> {
    /// The model with true parameters `params` and no Coulomb friction.
    pub fn new(params: RobotParameters<N, P>) -> Self {
        let inverse_rotor_inertia = params.flexible.j.map(|j| 1.0 / j);
        Self { params, inverse_rotor_inertia, coulomb: None, robot: PhantomData }
    }

    /// The same model with Coulomb friction (replacing any set before).
    pub fn with_coulomb(mut self, coulomb: CoulombFriction<N>) -> Self {
        self.coulomb = Some(coulomb);
        self
    }

    /// The true parameters.
    pub fn parameters(&self) -> &RobotParameters<N, P> {
        &self.params
    }

    /// The Coulomb friction, if any.
    pub fn coulomb(&self) -> Option<&CoulombFriction<N>> {
        self.coulomb.as_ref()
    }

    /// Solves (1)–(2) for the accelerations at state `x`, motor torque `tau_m` and
    /// external link torque `tau_link`:
    /// q̈l = M⁻¹(τext − C q̇l − g − Fvl q̇l − Fcl sgn q̇l − K(ql − qm)) by M's
    /// square-root-free Cholesky factorization LDLᵀ ([`fjr_core::spd::Ldlt`]),
    /// q̈m = J⁻¹(τm − Fvm q̇m − Fcm sgn q̇m − K(qm − ql)). Errors when M is not
    /// positive definite.
    pub fn accelerations(
        &self,
        x: &JointState<N>,
        tau_m: &SVector<f64, N>,
        tau_link: &SVector<f64, N>,
    ) -> Result<Accelerations<N>, IndefiniteMass<N>> {
        let (beta, f) = (&self.params.beta, &self.params.flexible);
        let spring = f.k.component_mul(&(x.ql - x.qm));
        let (mass, bias) = R::mass_matrix_and_bias(beta, &x.ql, &x.qld);
        let mut link = tau_link - bias - spring;
        let mut rotor = tau_m - f.fvm.component_mul(&x.qmd) + spring;
        if let Some(c) = &self.coulomb {
            link -= c.torque(&c.link, &x.qld);
            rotor -= c.torque(&c.rotor, &x.qmd);
        }
        let factor = Ldlt::new(&mass).ok_or(IndefiniteMass { ql: x.ql })?;
        Ok(Accelerations { qldd: factor.solve(&link), qmdd: rotor.component_mul(&self.inverse_rotor_inertia) })
    }

    /// An estimate of the fastest rate (1/s) of the linearized (1)–(2) at `x`, the
    /// step-size scale of an explicit integrator: the largest of the spring modes,
    /// √(max K/J + max K · λ̄), and the damping rates max (Fvm + Fcm/v_s)/J and
    /// (max Fvl + Fcl/v_s + `contact_damping`) · λ̄, with `contact_stiffness` added to
    /// the link springs; λ̄ = trace(M⁻¹) ≥ λmax(M⁻¹) (the tanh of Coulomb friction is
    /// the viscous slope Fc/v_s near rest; λ̄ from [`Self::inverse_mass_bound`]). The
    /// configuration-dependent terms of M⁻¹(C q̇ + g) are not included: they are slow
    /// next to the joint springs on every robot this simulates.
    pub fn fastest_rate(&self, inverse_mass_bound: f64, contact_stiffness: f64, contact_damping: f64) -> f64 {
        let (beta, f) = (&self.params.beta, &self.params.flexible);
        let max = |v: SVector<f64, N>| v.iter().copied().fold(0.0, f64::max);
        let (slope_link, slope_rotor) = match &self.coulomb {
            Some(c) => (c.link / c.velocity_scale, c.rotor / c.velocity_scale),
            None => (SVector::zeros(), SVector::zeros()),
        };
        let viscous_link = R::friction(beta, &SVector::repeat(1.0));
        let spring = (max(f.k.component_mul(&self.inverse_rotor_inertia))
            + (max(f.k) + contact_stiffness) * inverse_mass_bound)
            .sqrt();
        let rotor_damping = max((f.fvm + slope_rotor).component_mul(&self.inverse_rotor_inertia));
        let link_damping = (max(viscous_link + slope_link) + contact_damping) * inverse_mass_bound;
        spring.max(rotor_damping).max(link_damping)
    }

    /// λ̄ = trace(M(ql)⁻¹) ≥ λmax(M⁻¹) at the links' positions `ql`; `None` when M is
    /// not positive definite there.
    pub fn inverse_mass_bound(&self, ql: &SVector<f64, N>) -> Option<f64> {
        let factor = Ldlt::new(&R::mass_matrix(&self.params.beta, ql))?;
        Some(factor.solve(&SMatrix::<f64, N, N>::identity()).trace())
    }

    /// ½q̇lᵀM q̇l + ½q̇mᵀJ q̇m + ½(ql − qm)ᵀK(ql − qm): the total energy of (1)–(2)
    /// when g ≡ 0 (the rig). The gravitational potential is not included (the
    /// robot traits give g(q), not its potential).
    ///
    /// Along solutions, dE/dt = q̇mᵀτm + q̇lᵀτext − q̇lᵀFvl q̇l − q̇mᵀFvm q̇m − Coulomb
    /// terms (Property 3, Ṁ − 2C skew): conserved without friction and input.
    pub fn energy(&self, x: &JointState<N>) -> f64 {
        let (beta, f) = (&self.params.beta, &self.params.flexible);
        let m = R::mass_matrix(beta, &x.ql);
        let dq = x.ql - x.qm;
        0.5 * (x.qld.dot(&(m * x.qld)) + x.qmd.dot(&f.j.component_mul(&x.qmd)) + dq.dot(&f.k.component_mul(&dq)))
    }
}
