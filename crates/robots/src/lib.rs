//! Robot traits and the generated dynamics of every shipped robot.
//!
//! `no_std` and allocation-free: sizes are const generics (`N` joints, `P` base
//! parameters, `S` columns of the K⁻¹-scaled regressor Φ). The modules under
//! `generated/` are written by `cargo xtask codegen` and implement these traits;
//! nothing downstream names a concrete robot except configuration and the CLI's
//! registry.
#![no_std]

pub mod traits;
pub mod trig;

pub use traits::*;
pub mod generated;

/// Runs `visitor` for every enabled robot in turn ([`generated::ENABLED`]), yielding
/// each robot's name with its output.
pub fn visit_every_robot<V: RobotVisitor>(visitor: &mut V) -> impl Iterator<Item = (&'static str, V::Output)> + '_ {
    generated::ENABLED
        .iter()
        .map(move |&name| (name, generated::visit_robot(name, visitor).expect("ENABLED lists only enabled robots")))
}
