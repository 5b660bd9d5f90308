//! Joints that mimic others (URDF `<mimic>`, q_joint = k·q_c + o): the recursions run
//! on the joints, with every joint's signals k·(the coordinate's) and its angle coupled
//! in the graph ([`JointAngle`]), and their results are carried back to the
//! coordinates by virtual work — τ_q = Jᵀ τ_x, M_q = Jᵀ M_x J with J the constant
//! joints × coordinates matrix. J constant keeps C_q = Jᵀ C_x J the Christoffel matrix
//! of M_q. Without mimic joints J is the identity and nothing changes.

use fjr_description::{JointCoordinate, RobotModel};

use crate::expr::{Expr, Graph, JointAngle};

/// The coupling of a robot's joints to its coordinates.
pub(super) struct Coupling {
    joints: Vec<JointCoordinate>,
    coordinates: usize,
}

impl Coupling {
    /// The coupling of `model`, with each joint's angle coupled in `g`.
    pub(super) fn of(model: &RobotModel, g: &mut Graph) -> Self {
        let joints = model.joint_coordinates();
        for (i, c) in joints.iter().enumerate() {
            let angle = JointAngle { coordinate: c.coordinate as u16, multiplier: c.multiplier, offset: c.offset };
            g.couple_angle(i as u16, angle);
        }
        Coupling { joints, coordinates: model.dof() }
    }

    /// Each joint's signal from the coordinates' (`per_coordinate[c]`): k · s_c.
    pub(super) fn signals(&self, g: &mut Graph, per_coordinate: &[Expr]) -> Vec<Expr> {
        self.joints
            .iter()
            .map(|c| {
                let k = g.constant(c.multiplier);
                g.mul(k, per_coordinate[c.coordinate])
            })
            .collect()
    }

    /// Jᵀ f: one force per coordinate from one per joint.
    pub(super) fn forces(&self, g: &mut Graph, per_joint: &[Expr]) -> Vec<Expr> {
        (0..self.coordinates)
            .map(|coordinate| {
                let terms: Vec<Expr> = self
                    .joints
                    .iter()
                    .zip(per_joint)
                    .filter(|(c, _)| c.coordinate == coordinate)
                    .map(|(c, &f)| {
                        let k = g.constant(c.multiplier);
                        g.mul(k, f)
                    })
                    .collect();
                g.sum(terms)
            })
            .collect()
    }

    /// Jᵀ A J of a symmetric joints × joints matrix (M), symmetric by construction:
    /// each entry above the diagonal is one expression, used for its mirror too.
    pub(super) fn matrix(&self, g: &mut Graph, a: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
        // Row i of A J, then column c of Jᵀ (A J).
        let a_j: Vec<Vec<Expr>> = a.iter().map(|row| self.forces(g, row)).collect();
        let columns: Vec<Vec<Expr>> = (0..self.coordinates)
            .map(|c| {
                let column: Vec<Expr> = a_j.iter().map(|row| row[c]).collect();
                self.forces(g, &column)
            })
            .collect();
        (0..self.coordinates)
            .map(|i| (0..self.coordinates).map(|c| columns[c.max(i)][c.min(i)]).collect())
            .collect()
    }
}
