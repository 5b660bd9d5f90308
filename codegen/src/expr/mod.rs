//! The symbolic engine: a hash-consed expression DAG and the operators over it.
//!
//! A [`Graph`] owns every node; an [`Expr`] is a `Copy` 32-bit id into it. Nodes are
//! simplified locally and hash-consed on construction, so structurally equal
//! expressions share one id, and every child has a smaller id than its parent: all
//! traversals are single forward passes over ids, never recursion over depth.
//!
//! ```
//! use fjr_codegen::expr::{emit, Bindings, Family, Graph};
//! let mut g = Graph::new();
//! let (s0, p0) = (g.sin_q(0), g.param(0));
//! let e = g.mul(p0, s0); // p0 · sin q0
//! let de = g.dt(e); // p0 · cos q0 · q̇0
//! let mut b = Bindings::new();
//! b.set_signal(Family::Q, 0, &[0.5]).set_signal(Family::Q, 1, &[2.0]).set_params(&[3.0]);
//! let v = g.eval(&[de], &b).unwrap();
//! assert!((v[0] - 3.0 * 0.5f64.cos() * 2.0).abs() < 1e-12);
//! let program = g.schedule(&[e, de]);
//! let code = emit::block(&program, &emit::DefaultNaming, |i| quote::quote!(out[#i]));
//! assert_eq!(
//!     code.to_string(),
//!     quote::quote!({ let t0 = s0 * p[0]; let t1 = p[0] * c0 * qd[0]; out[0usize] = t0; out[1usize] = t1; }).to_string()
//! );
//! ```

mod diff;
mod display;
pub mod emit;
mod eval;
mod graph;
mod poly;
mod schedule;
mod subst;
mod time;
mod var;

pub use display::DisplayExpr;
pub use eval::{Bindings, EvalError, Evaluator};
pub use graph::{Expr, Graph, JointAngle, Node, OpCount};
pub use poly::{Atom, Monomial, PolyError, Polynomial, MAX_TERMS};
pub use schedule::{Operand, Program, Sign, Term};
pub use var::{Family, Var};
