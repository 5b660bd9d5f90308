//! Numeric rigid-body dynamics over a [`fjr_description::RobotModel`] — the oracle the
//! symbolic derivation is tested against — written for readability with spatial vectors (Featherstone, *Rigid Body Dynamics Algorithms*).
//!
//! The rigid link dynamics are `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`, with `C` the
//! Christoffel-symbol matrix (docs/equations.md §1) and link-side friction `Fvl q̇` kept separate:
//!
//! * [`inverse_dynamics`], [`gravity_torque`] — recursive Newton–Euler ([`rnea`]);
//! * [`mass_matrix`] — composite-rigid-body algorithm ([`crba`]);
//! * [`mass_matrix_partials`], [`christoffel_symbols`], [`coriolis_matrix`],
//!   [`mass_matrix_derivative`] — analytic `∂M/∂q` in world coordinates
//!   ([`christoffel`]);
//! * [`standard_regressor`] — `τ = Y π` from the classical body regressor ([`regressor`]);
//! * [`friction_torque`].
//!
//! Architecture invariant: this crate shares no code with the symbolic generator's
//! derivation, so it is an independent oracle for it. The algorithms are also
//! independent of each other where that is cheap (the regressor does not use spatial
//! inertias, the Christoffel symbols do not use the CRBA), so the tests cross-check them.

pub mod christoffel;
mod coupling;
pub mod crba;
mod kinematics;
pub mod regressor;
pub mod rnea;
pub mod spatial;
#[cfg(feature = "testing")]
pub mod testing;

use fjr_description::RobotModel;
use nalgebra::DVector;

pub use christoffel::{
    christoffel_symbols, coriolis_matrix, mass_matrix_derivative, mass_matrix_partials,
};
pub use crba::mass_matrix;
pub use regressor::standard_regressor;
pub use rnea::{gravity_torque, inverse_dynamics};

/// Link-side viscous friction `Fvl q̇` (`Fvl = diag(viscous_friction)`), the term of
/// eq. (1) (docs/equations.md §1) that [`inverse_dynamics`] leaves out.
///
/// Panics if `qd` does not have one entry per joint.
pub fn friction_torque(model: &RobotModel, qd: &[f64]) -> DVector<f64> {
    kinematics::check_len(model, "qd", qd);
    DVector::from_iterator(
        qd.len(),
        model.viscous_friction().iter().zip(qd).map(|(f, v)| f * v),
    )
}
