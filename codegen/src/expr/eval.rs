//! The numeric interpreter: evaluates any set of expressions at given symbol values.
//!
//! An [`Evaluator`] compiles the nodes reachable from its outputs once, in id order,
//! into a flat list of slot operations; each evaluation is then one forward pass that
//! computes every shared node exactly once. Used by tests and to cross-check emitted
//! code.

use std::fmt;

use rustc_hash::FxHashMap;

use super::graph::{Expr, Graph, JointAngle, Node};
use super::var::{Family, Var};

/// Values of symbols. The atoms sin θ_i and cos θ_i are computed from the value of the
/// coordinate joint angle i follows (q_i itself unless the graph couples it).
#[derive(Debug, Default, Clone)]
pub struct Bindings {
    values: FxHashMap<Var, f64>,
}

impl Bindings {
    /// No values.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the value of one symbol.
    pub fn set(&mut self, v: Var, value: f64) -> &mut Self {
        self.values.insert(v, value);
        self
    }

    /// Sets components `0..values.len()` of signal `family` differentiated `order` times.
    pub fn set_signal(&mut self, family: Family, order: u8, values: &[f64]) -> &mut Self {
        for (index, &x) in (0u16..).zip(values) {
            self.set(Var::signal(family, order, index), x);
        }
        self
    }

    /// Sets parameters p_0, …, p_{n−1}.
    pub fn set_params(&mut self, values: &[f64]) -> &mut Self {
        for (k, &x) in (0u32..).zip(values) {
            self.set(Var::Param(k), x);
        }
        self
    }

    /// The value of a symbol, if bound.
    pub fn get(&self, v: Var) -> Option<f64> {
        self.values.get(&v).copied()
    }

    fn require(&self, v: Var) -> Result<f64, EvalError> {
        self.get(v).ok_or(EvalError::Unbound(v))
    }
}

/// Why an evaluation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalError {
    /// A symbol the expressions need has no value (for sin/cos q_i: q_i).
    Unbound(Var),
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Unbound(v) => write!(f, "no value bound for symbol {v}"),
        }
    }
}

impl std::error::Error for EvalError {}

/// One compiled node; operands are slot indices.
#[derive(Debug, Clone, Copy)]
enum Op {
    Const(f64),
    Var(Var),
    Sin(JointAngle),
    Cos(JointAngle),
    Add(u32, u32),
    Mul(u32, u32),
    Neg(u32),
}

/// A compiled evaluator of fixed output expressions, reusable for many bindings.
#[derive(Debug, Clone)]
pub struct Evaluator {
    ops: Vec<Op>,
    outputs: Vec<u32>,
}

impl Evaluator {
    /// Compiles the nodes reachable from `outputs`.
    pub fn new(graph: &Graph, outputs: &[Expr]) -> Self {
        let topo = graph.topo(outputs);
        let slot = |e: Expr| topo.slot(e) as u32;
        let ops = topo
            .order
            .iter()
            .map(|&e| match graph.node(e) {
                Node::Const(x) => Op::Const(x),
                Node::Var(v) => Op::Var(v),
                Node::Sin(i) => Op::Sin(graph.angle(i)),
                Node::Cos(i) => Op::Cos(graph.angle(i)),
                Node::Add(a, b) => Op::Add(slot(a), slot(b)),
                Node::Mul(a, b) => Op::Mul(slot(a), slot(b)),
                Node::Neg(a) => Op::Neg(slot(a)),
            })
            .collect();
        let outputs = outputs.iter().map(|&o| slot(o)).collect();
        Evaluator { ops, outputs }
    }

    /// The values of the outputs at `bindings`.
    pub fn eval(&self, bindings: &Bindings) -> Result<Vec<f64>, EvalError> {
        let mut slots: Vec<f64> = Vec::with_capacity(self.ops.len());
        for &op in &self.ops {
            let x = match op {
                Op::Const(x) => x,
                Op::Var(v) => bindings.require(v)?,
                Op::Sin(angle) => angle_value(angle, bindings)?.sin(),
                Op::Cos(angle) => angle_value(angle, bindings)?.cos(),
                Op::Add(a, b) => slots[a as usize] + slots[b as usize],
                Op::Mul(a, b) => slots[a as usize] * slots[b as usize],
                Op::Neg(a) => -slots[a as usize],
            };
            slots.push(x);
        }
        Ok(self.outputs.iter().map(|&o| slots[o as usize]).collect())
    }
}

/// θ = k q_c + o at `bindings`.
fn angle_value(angle: JointAngle, bindings: &Bindings) -> Result<f64, EvalError> {
    let q = Var::q(angle.coordinate);
    bindings.get(q).map(|x| angle.at(x)).ok_or(EvalError::Unbound(q))
}

impl Graph {
    /// The values of `outputs` at `bindings` (compiles an [`Evaluator`] once).
    pub fn eval(&self, outputs: &[Expr], bindings: &Bindings) -> Result<Vec<f64>, EvalError> {
        Evaluator::new(self, outputs).eval(bindings)
    }
}
