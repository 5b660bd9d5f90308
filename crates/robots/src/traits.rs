//! The traits every generated robot implements and the vocabulary they speak, defined
//! in `fjr-core` (so that the controllers and the plant share them without depending
//! on each other) and re-exported here for the generated modules; and the visitor that
//! runs code for a robot chosen by name.

pub use fjr_core::jet::Jet;
pub use fjr_core::robot::*;

/// Code to run for a generated robot chosen by name at run time: implement `visit`
/// once, generic over the robot, and [`crate::generated::visit_robot`] calls it with
/// the robot's type and sizes ([`crate::generated::ENABLED`] lists the names).
pub trait RobotVisitor {
    /// What one visit returns.
    type Output;
    /// Runs for robot `R`: N joints, P base parameters, S columns of Φ, and X = 6N + 1,
    /// the length of the NAC's network input x̄f (eq (43)), which a generic cannot
    /// compute from N on stable Rust.
    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self) -> Self::Output
    where
        R: ScaledRegressor<N, P, S>;
}
