//! [`JointState`]: link and rotor positions and velocities, the state of the
//! flexible-joint model and what a controller is given of it.

use nalgebra::{SMatrix, SVector};

/// x = (q_l, q̇_l, q_m, q̇_m) ∈ R^{4n} of eqs (1)–(2): the simulated plant's state, and
/// in a [`crate::Measurement`] what the rig measures of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointState<const N: usize> {
    /// Link positions q_l \[rad or m\].
    pub ql: SVector<f64, N>,
    /// Link velocities q̇_l.
    pub qld: SVector<f64, N>,
    /// Rotor positions q_m (at the link side of the gears).
    pub qm: SVector<f64, N>,
    /// Rotor velocities q̇_m.
    pub qmd: SVector<f64, N>,
}

impl<const N: usize> JointState<N> {
    /// At rest with links and rotors at `q` (springs relaxed).
    pub fn at_rest(q: SVector<f64, N>) -> Self {
        Self { ql: q, qld: SVector::zeros(), qm: q, qmd: SVector::zeros() }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.columns().iter().all(|x| x.is_finite())
    }

    /// As an N × 4 matrix of the columns q_l, q̇_l, q_m, q̇_m (an integrator's form).
    pub fn columns(&self) -> SMatrix<f64, N, 4> {
        SMatrix::from_columns(&[self.ql, self.qld, self.qm, self.qmd])
    }

    /// From the N × 4 matrix of [`Self::columns`].
    pub fn from_columns(x: &SMatrix<f64, N, 4>) -> Self {
        Self { ql: x.column(0).into_owned(), qld: x.column(1).into_owned(), qm: x.column(2).into_owned(), qmd: x.column(3).into_owned() }
    }
}
