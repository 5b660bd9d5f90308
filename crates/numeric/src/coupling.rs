//! Joints that follow others (URDF `<mimic>`): every algorithm of the crate runs on
//! the joints, at positions x = J q + o, rates ẋ = J q̇, ẍ = J q̈, and its results are
//! carried back to the coordinates by the principle of virtual work: τ_q = Jᵀ τ_x,
//! M_q = Jᵀ M_x J (J constant, so C_q = Jᵀ C_x J is again the Christoffel matrix).

use fjr_description::RobotModel;
use nalgebra::{DMatrix, DVector};

/// The constant map from coordinates to joint positions.
pub(crate) struct Coupling {
    /// J: joints × coordinates.
    pub jacobian: DMatrix<f64>,
    /// o: one offset per joint.
    pub offset: DVector<f64>,
}

impl Coupling {
    pub(crate) fn of(model: &RobotModel) -> Self {
        let joints = model.joint_coordinates();
        let mut jacobian = DMatrix::zeros(joints.len(), model.dof());
        for (i, c) in joints.iter().enumerate() {
            jacobian[(i, c.coordinate)] = c.multiplier;
        }
        let offset = DVector::from_iterator(joints.len(), joints.iter().map(|c| c.offset));
        Coupling { jacobian, offset }
    }

    /// Joint positions x = J q + o.
    pub(crate) fn positions(&self, q: &[f64]) -> Vec<f64> {
        (&self.jacobian * DVector::from_column_slice(q) + &self.offset)
            .as_slice()
            .to_vec()
    }

    /// Joint rates (or accelerations) J q̇.
    pub(crate) fn rates(&self, qd: &[f64]) -> Vec<f64> {
        (&self.jacobian * DVector::from_column_slice(qd))
            .as_slice()
            .to_vec()
    }

    /// Jᵀ τ: joint forces as coordinate forces.
    pub(crate) fn forces(&self, tau: &DVector<f64>) -> DVector<f64> {
        self.jacobian.transpose() * tau
    }

    /// Jᵀ A J for a symmetric joint-space matrix A (M, ∂M/∂x), exactly symmetric:
    /// the upper triangle mirrored (the two triangles' products round differently).
    pub(crate) fn matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        let product = self.jacobian.transpose() * a * &self.jacobian;
        DMatrix::from_fn(product.nrows(), product.ncols(), |i, j| product[(i.min(j), i.max(j))])
    }

    /// Jᵀ Y for a matrix with one row per joint (the regressor).
    pub(crate) fn rows(&self, y: &DMatrix<f64>) -> DMatrix<f64> {
        self.jacobian.transpose() * y
    }
}
