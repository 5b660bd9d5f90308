//! Total time derivatives d/dt by the chain rule.
//!
//! A signal's derivative raises its order (q → q̇ → q̈ → q⃛, v → v̇, …), parameters
//! are constant, and the atoms follow d/dt sin θ_i = cos θ_i · θ̇_i and
//! d/dt cos θ_i = −sin θ_i · θ̇_i, θ̇_i = q̇_i or, for a coupled angle, k · q̇_c. Applying [`Graph::dt`] twice gives the second
//! derivative.

use super::graph::{Expr, Graph, Node};

impl Graph {
    /// The total time derivative of `e`.
    ///
    /// # Panics
    /// If a signal's derivative order would exceed 255.
    pub fn dt(&mut self, e: Expr) -> Expr {
        self.dt_many(&[e])[0]
    }

    /// The total time derivative of each of `exprs`, sharing work between them.
    ///
    /// # Panics
    /// If a signal's derivative order would exceed 255.
    pub fn dt_many(&mut self, exprs: &[Expr]) -> Vec<Expr> {
        self.derive(exprs, |g, leaf| match leaf {
            Node::Var(v) => match v.time_derivative() {
                Some(dv) => g.var(dv),
                None => g.constant(0.0),
            },
            atom @ (Node::Sin(i) | Node::Cos(i)) => {
                let (slope, rate) = (g.atom_slope(atom), g.angle_rate(i));
                g.mul(slope, rate)
            }
            _ => g.constant(0.0),
        })
    }
}
