//! The arena of hash-consed nodes and the locally simplifying constructors.
//!
//! Every constructor returns the id of an existing structurally equal node when
//! there is one. Simplification is cheap and local (constant folding, neutral and
//! absorbing elements, sign and constant-coefficient normalization, combining
//! `c1·x + c2·x`, factoring `c·x ± c·y = c·(x ± y)`); it never searches the graph. Normal form maintained:
//! no `Neg(Const)`, no `Neg(Neg(_))`, no `Neg(c·x)` (it becomes `(−c)·x`), no `Neg`
//! operand of a product (signs are pulled out), and a constant factor of a product
//! is outermost (`c·(x·y)`, never `x·(c·y)`).

use std::hash::{Hash, Hasher};

use rustc_hash::{FxHashMap, FxHashSet};

use super::var::{Family, Var};

/// A handle to a node of a [`Graph`]: a `Copy` 32-bit id. Children always have
/// smaller ids than their parents.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Expr(u32);

impl Expr {
    /// The raw id (the node's position in its graph).
    pub fn id(self) -> u32 {
        self.0
    }
}

/// One node of the DAG. Operands of `Add` and `Mul` are in ascending id order.
#[derive(Copy, Clone, Debug)]
pub enum Node {
    /// A numeric constant (`-0.0` is stored as `0.0`, every NaN as one NaN).
    Const(f64),
    /// A symbol.
    Var(Var),
    /// sin θ_i of joint angle i (an atom: the derivation never needs sin of anything
    /// else). θ_i is the coordinate q_i unless the graph couples it ([`JointAngle`]).
    Sin(u16),
    /// cos θ_i (an atom).
    Cos(u16),
    /// a + b.
    Add(Expr, Expr),
    /// a · b.
    Mul(Expr, Expr),
    /// −a.
    Neg(Expr),
}

impl Node {
    /// The operands of this node (none for leaves; `Mul(x, x)` yields `x` twice).
    pub fn children(self) -> impl Iterator<Item = Expr> {
        let (items, n) = match self {
            Node::Add(a, b) | Node::Mul(a, b) => ([a, b], 2),
            Node::Neg(a) => ([a, a], 1),
            Node::Const(_) | Node::Var(_) | Node::Sin(_) | Node::Cos(_) => ([Expr(0); 2], 0),
        };
        items.into_iter().take(n)
    }

    /// Whether this node has no operands.
    pub fn is_leaf(self) -> bool {
        matches!(self, Node::Const(_) | Node::Var(_) | Node::Sin(_) | Node::Cos(_))
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        match (*self, *other) {
            (Node::Const(a), Node::Const(b)) => a.to_bits() == b.to_bits(),
            (Node::Var(a), Node::Var(b)) => a == b,
            (Node::Sin(a), Node::Sin(b)) | (Node::Cos(a), Node::Cos(b)) => a == b,
            (Node::Add(a, b), Node::Add(c, d)) | (Node::Mul(a, b), Node::Mul(c, d)) => (a, b) == (c, d),
            (Node::Neg(a), Node::Neg(b)) => a == b,
            _ => false,
        }
    }
}

impl Eq for Node {}

impl Hash for Node {
    fn hash<H: Hasher>(&self, state: &mut H) {
        std::mem::discriminant(self).hash(state);
        match *self {
            Node::Const(x) => x.to_bits().hash(state),
            Node::Var(v) => v.hash(state),
            Node::Sin(i) | Node::Cos(i) => i.hash(state),
            Node::Add(a, b) | Node::Mul(a, b) => (a, b).hash(state),
            Node::Neg(a) => a.hash(state),
        }
    }
}

/// Counts of arithmetic operations (subtractions count as additions).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub adds: usize,
    /// Multiplications.
    pub muls: usize,
    /// Negations.
    pub negs: usize,
}

impl OpCount {
    /// All operations together.
    pub fn total(self) -> usize {
        self.adds + self.muls + self.negs
    }
}

/// How joint angle i, the argument of the atoms `Sin(i)` and `Cos(i)`, follows the
/// coordinates: θ_i = multiplier · q_coordinate + offset (a joint that mimics another).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointAngle {
    /// The coordinate it follows.
    pub coordinate: u16,
    /// Factor on the coordinate.
    pub multiplier: f64,
    /// Added to it (rad).
    pub offset: f64,
}

impl JointAngle {
    /// θ_i = q_i.
    pub fn coordinate(i: u16) -> Self {
        JointAngle { coordinate: i, multiplier: 1.0, offset: 0.0 }
    }

    /// θ when the coordinate it follows is `q`.
    pub fn at(self, q: f64) -> f64 {
        self.multiplier * q + self.offset
    }
}

/// The arena owning all nodes; structurally equal nodes get the same [`Expr`].
#[derive(Debug, Default, Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    index: FxHashMap<Node, Expr>,
    /// Joint angles that are not their own coordinate.
    coupled: FxHashMap<u16, JointAngle>,
}

/// The nodes reachable from some roots in ascending id order (a topological order),
/// with each node's position in that order.
pub(crate) struct Topo {
    pub(crate) order: Vec<Expr>,
    slots: FxHashMap<Expr, u32>,
}

impl Topo {
    /// The position of a reachable node in `order`.
    pub(crate) fn slot(&self, e: Expr) -> usize {
        self.slots[&e] as usize
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    ///
    /// # Panics
    /// If `e` belongs to another, larger graph.
    pub fn node(&self, e: Expr) -> Node {
        self.nodes[e.0 as usize]
    }

    /// The value of `e` if it is a constant.
    pub fn as_const(&self, e: Expr) -> Option<f64> {
        match self.node(e) {
            Node::Const(x) => Some(x),
            _ => None,
        }
    }

    /// Interns a node as is (no simplification).
    ///
    /// # Panics
    /// If the graph would exceed 2³² nodes.
    fn intern(&mut self, node: Node) -> Expr {
        if let Some(&e) = self.index.get(&node) {
            return e;
        }
        let e = Expr(u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.index.insert(node, e);
        e
    }

    /// The constant `x` (with `-0.0` normalized to `0.0`, NaNs to one NaN).
    pub fn constant(&mut self, x: f64) -> Expr {
        let x = if x == 0.0 {
            0.0
        } else if x.is_nan() {
            f64::NAN
        } else {
            x
        };
        self.intern(Node::Const(x))
    }

    /// The symbol `v`.
    pub fn var(&mut self, v: Var) -> Expr {
        self.intern(Node::Var(v))
    }

    /// The signal `family` differentiated `order` times, component `index`.
    pub fn signal(&mut self, family: Family, order: u8, index: u16) -> Expr {
        self.var(Var::signal(family, order, index))
    }

    /// The joint angle q_i.
    pub fn q(&mut self, i: u16) -> Expr {
        self.signal(Family::Q, 0, i)
    }

    /// The joint velocity q̇_i.
    pub fn qd(&mut self, i: u16) -> Expr {
        self.signal(Family::Q, 1, i)
    }

    /// The joint acceleration q̈_i.
    pub fn qdd(&mut self, i: u16) -> Expr {
        self.signal(Family::Q, 2, i)
    }

    /// The constant parameter symbol p_k.
    pub fn param(&mut self, k: u32) -> Expr {
        self.var(Var::Param(k))
    }

    /// Couples joint angle `i` to a coordinate: from now on the atoms of angle `i`
    /// mean sin and cos of `angle`, in derivatives, evaluation and emitted code.
    pub fn couple_angle(&mut self, i: u16, angle: JointAngle) {
        if angle == JointAngle::coordinate(i) {
            self.coupled.remove(&i);
        } else {
            self.coupled.insert(i, angle);
        }
    }

    /// How joint angle `i` follows the coordinates.
    pub fn angle(&self, i: u16) -> JointAngle {
        self.coupled.get(&i).copied().unwrap_or(JointAngle::coordinate(i))
    }

    /// dθ_i/dt = multiplier · q̇_coordinate.
    pub fn angle_rate(&mut self, i: u16) -> Expr {
        let angle = self.angle(i);
        let (k, qd) = (self.constant(angle.multiplier), self.qd(angle.coordinate));
        self.mul(k, qd)
    }

    /// d atom / dθ for an atom of joint angle i: cos θ_i for sin θ_i, −sin θ_i for
    /// cos θ_i (the chain rule's inner step shared by d/dt and ∂/∂q).
    pub(crate) fn atom_slope(&mut self, atom: Node) -> Expr {
        match atom {
            Node::Sin(i) => self.cos_q(i),
            Node::Cos(i) => {
                let s = self.sin_q(i);
                self.neg(s)
            }
            _ => unreachable!("only sin and cos atoms have a slope"),
        }
    }

    /// sin θ_i.
    pub fn sin_q(&mut self, i: u16) -> Expr {
        self.intern(Node::Sin(i))
    }

    /// cos θ_i.
    pub fn cos_q(&mut self, i: u16) -> Expr {
        self.intern(Node::Cos(i))
    }

    /// Splits `e` into a constant coefficient and a non-constant base: `c·x → (c, x)`,
    /// `−x → (−1, x)`, otherwise `(1, e)`.
    fn coefficient(&self, e: Expr) -> (f64, Expr) {
        match self.node(e) {
            Node::Mul(a, b) => match (self.node(a), self.node(b)) {
                (Node::Const(c), _) => (c, b),
                (_, Node::Const(c)) => (c, a),
                _ => (1.0, e),
            },
            Node::Neg(x) => (-1.0, x),
            _ => (1.0, e),
        }
    }

    /// a + b, simplified.
    pub fn add(&mut self, a: Expr, b: Expr) -> Expr {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => return self.constant(x + y),
            (Node::Const(0.0), _) => return b,
            (_, Node::Const(0.0)) => return a,
            (Node::Const(_), _) | (_, Node::Const(_)) => {}
            (Node::Neg(x), Node::Neg(y)) => {
                let s = self.add(x, y);
                return self.neg(s);
            }
            _ => {
                let ((c1, x), (c2, y)) = (self.coefficient(a), self.coefficient(b));
                if x == y {
                    return self.scale(c1 + c2, x);
                }
                // A common constant factor comes out: c·x ± c·y = c·(x ± y).
                if c1.abs() == c2.abs() && c1.abs() != 1.0 {
                    let y = if c1 == c2 { y } else { self.neg(y) };
                    let s = self.add(x, y);
                    return self.scale(c1, s);
                }
            }
        }
        self.intern(Node::Add(a.min(b), a.max(b)))
    }

    /// a − b, simplified.
    pub fn sub(&mut self, a: Expr, b: Expr) -> Expr {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// a · b, simplified.
    pub fn mul(&mut self, a: Expr, b: Expr) -> Expr {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => self.constant(x * y),
            (Node::Const(c), _) => self.scale(c, b),
            (_, Node::Const(c)) => self.scale(c, a),
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                self.neg(p)
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                self.neg(p)
            }
            _ => {
                let ((c1, x), (c2, y)) = (self.coefficient(a), self.coefficient(b));
                if c1 != 1.0 || c2 != 1.0 {
                    let p = self.intern(Node::Mul(x.min(y), x.max(y)));
                    self.scale(c1 * c2, p)
                } else {
                    self.intern(Node::Mul(a.min(b), a.max(b)))
                }
            }
        }
    }

    /// c · x for a constant c, simplified.
    fn scale(&mut self, c: f64, x: Expr) -> Expr {
        if c == 0.0 {
            return self.constant(0.0);
        }
        if c == 1.0 {
            return x;
        }
        match self.node(x) {
            Node::Const(y) => self.constant(c * y),
            Node::Neg(y) => self.scale(-c, y),
            _ => {
                let (d, base) = self.coefficient(x);
                if d != 1.0 {
                    self.scale(c * d, base)
                } else if c == -1.0 {
                    self.intern(Node::Neg(x))
                } else {
                    let k = self.constant(c);
                    self.intern(Node::Mul(k.min(x), k.max(x)))
                }
            }
        }
    }

    /// −a, simplified.
    pub fn neg(&mut self, a: Expr) -> Expr {
        self.scale(-1.0, a)
    }

    /// The sum of `terms` (0 for none).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Expr>) -> Expr {
        let zero = self.constant(0.0);
        terms.into_iter().fold(zero, |acc, t| self.add(acc, t))
    }

    /// The product of `factors` (1 for none).
    pub fn product(&mut self, factors: impl IntoIterator<Item = Expr>) -> Expr {
        let one = self.constant(1.0);
        factors.into_iter().fold(one, |acc, f| self.mul(acc, f))
    }

    /// Σ aᵢ·bᵢ over the pairs (stops at the shorter sequence).
    pub fn dot(&mut self, a: impl IntoIterator<Item = Expr>, b: impl IntoIterator<Item = Expr>) -> Expr {
        let zero = self.constant(0.0);
        a.into_iter().zip(b).fold(zero, |acc, (x, y)| {
            let p = self.mul(x, y);
            self.add(acc, p)
        })
    }

    /// All nodes reachable from `roots`, in ascending id order (children first).
    pub fn reachable(&self, roots: &[Expr]) -> Vec<Expr> {
        let mut seen: FxHashSet<Expr> = FxHashSet::default();
        let mut stack: Vec<Expr> = Vec::new();
        for &r in roots {
            if seen.insert(r) {
                stack.push(r);
            }
        }
        let mut order = Vec::new();
        while let Some(e) = stack.pop() {
            order.push(e);
            for c in self.node(e).children() {
                if seen.insert(c) {
                    stack.push(c);
                }
            }
        }
        order.sort_unstable();
        order
    }

    /// [`Graph::reachable`] with each node's position.
    pub(crate) fn topo(&self, roots: &[Expr]) -> Topo {
        let order = self.reachable(roots);
        let slots = order.iter().zip(0u32..).map(|(&e, k)| (e, k)).collect();
        Topo { order, slots }
    }

    /// The number of operation nodes (Add, Mul, Neg) reachable from `exprs`.
    pub fn operation_count(&self, exprs: &[Expr]) -> OpCount {
        let mut count = OpCount::default();
        for e in self.reachable(exprs) {
            match self.node(e) {
                Node::Add(..) => count.adds += 1,
                Node::Mul(..) => count.muls += 1,
                Node::Neg(_) => count.negs += 1,
                Node::Const(_) | Node::Var(_) | Node::Sin(_) | Node::Cos(_) => {}
            }
        }
        count
    }
}
