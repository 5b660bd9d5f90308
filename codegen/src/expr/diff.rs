//! Partial derivatives, and the bottom-up derivation pass shared with d/dt.
//!
//! A derivation is linear and obeys the product rule, so it is fixed by its value on
//! the leaves. [`Graph::derive`] applies such a rule to every node reachable from the
//! roots once, in ascending id order (children first), memoizing by node.

use super::graph::{Expr, Graph, Node};
use super::var::Var;

impl Graph {
    /// Applies the derivation whose value on `Var`, `Sin` and `Cos` leaves is given by
    /// `leaf` (constants map to 0) to every root, sharing work across the roots.
    pub(crate) fn derive(&mut self, roots: &[Expr], mut leaf: impl FnMut(&mut Graph, Node) -> Expr) -> Vec<Expr> {
        let topo = self.topo(roots);
        let mut d: Vec<Expr> = Vec::with_capacity(topo.order.len());
        for &e in &topo.order {
            let de = match self.node(e) {
                Node::Const(_) => self.constant(0.0),
                Node::Add(a, b) => self.add(d[topo.slot(a)], d[topo.slot(b)]),
                Node::Mul(a, b) => {
                    let left = self.mul(d[topo.slot(a)], b);
                    let right = self.mul(a, d[topo.slot(b)]);
                    self.add(left, right)
                }
                Node::Neg(a) => self.neg(d[topo.slot(a)]),
                node @ (Node::Var(_) | Node::Sin(_) | Node::Cos(_)) => leaf(self, node),
            };
            d.push(de);
        }
        roots.iter().map(|&r| d[topo.slot(r)]).collect()
    }

    /// ∂e/∂wrt. Differentiating by a coordinate q_c (`Var::q(c)`) also differentiates
    /// the atoms of every joint angle that follows it (θ_i = k q_c + o: ∂ sin θ_i/∂q_c =
    /// k cos θ_i).
    pub fn diff(&mut self, e: Expr, wrt: Var) -> Expr {
        self.diff_many(&[e], wrt)[0]
    }

    /// ∂e/∂wrt for each of `exprs`, sharing work between them.
    pub fn diff_many(&mut self, exprs: &[Expr], wrt: Var) -> Vec<Expr> {
        self.derive(exprs, |g, leaf| match leaf {
            Node::Var(v) => g.constant(if v == wrt { 1.0 } else { 0.0 }),
            Node::Sin(i) | Node::Cos(i) if wrt == Var::q(g.angle(i).coordinate) => {
                let (k, slope) = (g.constant(g.angle(i).multiplier), g.atom_slope(leaf));
                g.mul(k, slope)
            }
            _ => g.constant(0.0),
        })
    }

    /// ∂e/∂q_i.
    pub fn diff_q(&mut self, e: Expr, i: u16) -> Expr {
        self.diff(e, Var::q(i))
    }
}
