//! Polynomial normal form: expansion into canonical trigonometric polynomials and
//! the compact rebuilding of expressions from them.
//!
//! Every expression of the graph is a polynomial in the *atoms* — symbols
//! ([`Var`]: signals and parameters) and the trigonometric atoms sin q_i, cos q_i —
//! with `f64` coefficients. [`Graph::to_polynomial`] expands an expression into its
//! **normal form** ([`Polynomial`]): a sum of terms `c · m` over distinct monomials
//! `m`, each a product of atoms with positive exponents sorted by atom, where
//!
//! * sin² q_i is rewritten as 1 − cos² q_i, so every sin exponent is 0 or 1 (this
//!   makes the form canonical: two expressions that are equal as polynomials in
//!   q-signals, parameters and sin/cos modulo sin² + cos² = 1 get the same form);
//! * like terms are merged and exact zeros dropped;
//! * **round-off is removed** after every node of the expansion: with `cmax` the
//!   largest coefficient magnitude of that node's polynomial, every coefficient with
//!   magnitude below 10⁻¹³ · `cmax` is dropped, and every coefficient within 10⁻¹³
//!   relative of a non-zero integer is rounded to that integer. Each change is below
//!   10⁻¹³ of the node's largest coefficient (or of the coefficient itself), the
//!   level of double round-off already present in such an expanded sum, and far
//!   inside the 10⁻⁹ tolerances the derived dynamics are tested to. Its purpose is
//!   that cancellations like `0.1·x + 0.2·x − 0.3·x` leave no residue terms, and
//!   that integer coefficients computed inexactly become exact again.
//!
//! Expansion is memoized over the DAG (one bottom-up pass in id order, each
//! reachable node expanded once, memory of a node released after its last user) and
//! guarded: a node whose expansion exceeds [`MAX_TERMS`] terms makes it fail with
//! [`PolyError::TooManyTerms`], so a caller can keep the original expression.
//!
//! [`Graph::from_polynomial`] rebuilds a compact expression by greedy multivariate
//! Horner factoring: repeatedly take the factor shared by the most terms — an atom,
//! or a coefficient magnitude (`0.425·x + 0.425·y = 0.425·(x + y)`) — split
//! `p = f·p₁ + p₀` and recurse into `p₁`, whose sign is normalized (rebuilt as
//! −(−p₁) when its smallest monomial has a negative coefficient). Hash-consing makes
//! sub-polynomials that are equal up to sign shared nodes. [`Graph::simplify`] and
//! [`Graph::simplify_many`] do both and keep the original whenever the result would
//! need more operations.

use std::fmt;

use rustc_hash::FxHashMap;

use super::eval::{Bindings, EvalError};
use super::graph::{Expr, Graph, Node};
use super::var::Var;

/// The largest number of terms the expansion of one node may have.
pub const MAX_TERMS: usize = 20_000;

/// Relative size below which a coefficient is round-off (see the module docs).
const ROUND_OFF: f64 = 1e-13;

/// A factor of a monomial: a symbol, or sin/cos of a joint angle.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Atom {
    /// A signal or parameter.
    Var(Var),
    /// cos q_i.
    Cos(u16),
    /// sin q_i (exponent at most 1 in a normal form).
    Sin(u16),
}

impl Atom {
    /// The value of the atom at `bindings`.
    fn value(self, bindings: &Bindings) -> Result<f64, EvalError> {
        let get = |v: Var| bindings.get(v).ok_or(EvalError::Unbound(v));
        Ok(match self {
            Atom::Var(v) => get(v)?,
            Atom::Cos(i) => get(Var::q(i))?.cos(),
            Atom::Sin(i) => get(Var::q(i))?.sin(),
        })
    }
}

impl fmt::Display for Atom {
    /// `q0`, `p3`, `cos(q1)`, `sin(q2)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Atom::Var(v) => write!(f, "{v}"),
            Atom::Cos(i) => write!(f, "cos(q{i})"),
            Atom::Sin(i) => write!(f, "sin(q{i})"),
        }
    }
}

/// A product of atoms with positive exponents, sorted by atom (the empty product is 1).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Monomial(Vec<(Atom, u8)>);

impl Monomial {
    /// The (atom, exponent) factors in ascending atom order.
    pub fn factors(&self) -> &[(Atom, u8)] {
        &self.0
    }

    /// The total degree (sum of exponents).
    pub fn degree(&self) -> u32 {
        self.0.iter().map(|&(_, k)| u32::from(k)).sum()
    }

    /// The exponent of `atom` (0 if absent).
    fn exponent(&self, atom: Atom) -> u8 {
        self.0.binary_search_by_key(&atom, |&(a, _)| a).map_or(0, |k| self.0[k].1)
    }

    /// This monomial divided once by an atom it contains.
    fn divided_by(mut self, atom: Atom) -> Monomial {
        if let Ok(k) = self.0.binary_search_by_key(&atom, |&(a, _)| a) {
            if self.0[k].1 > 1 {
                self.0[k].1 -= 1;
            } else {
                self.0.remove(k);
            }
        }
        self
    }
}

impl std::borrow::Borrow<[(Atom, u8)]> for Monomial {
    fn borrow(&self) -> &[(Atom, u8)] {
        &self.0
    }
}

impl fmt::Display for Monomial {
    /// `1`, or the factors joined by `·`, e.g. `qd0^2·cos(q1)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, "1");
        }
        for (k, &(atom, e)) in self.0.iter().enumerate() {
            if k > 0 {
                write!(f, "·")?;
            }
            if e == 1 {
                write!(f, "{atom}")?;
            } else {
                write!(f, "{atom}^{e}")?;
            }
        }
        Ok(())
    }
}

/// A polynomial in normal form (see the module docs): distinct monomials in ascending
/// order, each with a non-zero finite coefficient. Equal normal forms compare equal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Polynomial {
    terms: Vec<(Monomial, f64)>,
}

impl Polynomial {
    /// The number of terms (0 for the zero polynomial).
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether this is the zero polynomial.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms (monomial, coefficient) in ascending monomial order.
    pub fn iter(&self) -> impl Iterator<Item = (&Monomial, f64)> + '_ {
        self.terms.iter().map(|(m, c)| (m, *c))
    }

    /// The value at `bindings` (sin q_i and cos q_i from the value of q_i: a polynomial
    /// does not know a graph's coupled joint angles).
    pub fn eval(&self, bindings: &Bindings) -> Result<f64, EvalError> {
        let mut sum = 0.0;
        for (m, c) in &self.terms {
            let mut x = *c;
            for &(atom, e) in &m.0 {
                x *= atom.value(bindings)?.powi(i32::from(e));
            }
            sum += x;
        }
        Ok(sum)
    }

    /// The polynomial of one term `c · m` (zero if c = 0).
    fn term(m: Monomial, c: f64) -> Polynomial {
        let terms = if c == 0.0 { Vec::new() } else { vec![(m, c)] };
        Polynomial { terms }
    }

    /// The sum of two polynomials (merge of the sorted term lists).
    fn plus(self, other: Polynomial) -> Polynomial {
        let mut terms = Vec::with_capacity(self.terms.len() + other.terms.len());
        let mut a = self.terms.into_iter().peekable();
        let mut b = other.terms.into_iter().peekable();
        loop {
            let take_a = match (a.peek(), b.peek()) {
                (Some((ma, _)), Some((mb, _))) => match ma.cmp(mb) {
                    std::cmp::Ordering::Less => true,
                    std::cmp::Ordering::Greater => false,
                    std::cmp::Ordering::Equal => {
                        let (Some((m, ca)), Some((_, cb))) = (a.next(), b.next()) else { break };
                        let c = ca + cb;
                        if c != 0.0 {
                            terms.push((m, c));
                        }
                        continue;
                    }
                },
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            terms.extend(if take_a { a.next() } else { b.next() });
        }
        Polynomial { terms }
    }

    /// −p.
    fn negated(mut self) -> Polynomial {
        for (_, c) in &mut self.terms {
            *c = -*c;
        }
        self
    }

    /// The product of two polynomials; fails past [`MAX_TERMS`] accumulated
    /// monomials or an exponent above 255.
    fn times(&self, other: &Polynomial) -> Result<Polynomial, Failure> {
        let mut acc: FxHashMap<Monomial, f64> = FxHashMap::default();
        let mut product = Product::default();
        for (ma, ca) in &self.terms {
            for (mb, cb) in &other.terms {
                product.expand(ma, mb, ca * cb)?;
                for (m, c) in product.out.drain(..) {
                    if let Some(x) = acc.get_mut(m.as_slice()) {
                        *x += c;
                    } else {
                        acc.insert(Monomial(m), c);
                    }
                }
                if acc.len() > MAX_TERMS {
                    return Err(Failure::TooManyTerms(acc.len()));
                }
            }
        }
        let mut terms: Vec<(Monomial, f64)> = acc.into_iter().filter(|&(_, c)| c != 0.0).collect();
        terms.sort_unstable_by(|x, y| x.0.cmp(&y.0));
        Ok(Polynomial { terms })
    }

    /// Removes round-off (see the module docs) and checks the size and finiteness.
    fn cleaned(mut self) -> Result<Polynomial, Failure> {
        if self.terms.iter().any(|(_, c)| !c.is_finite()) {
            return Err(Failure::NonFinite);
        }
        let floor = ROUND_OFF * self.terms.iter().fold(0.0f64, |m, (_, c)| m.max(c.abs()));
        self.terms.retain_mut(|(_, c)| {
            let r = c.round();
            if r != 0.0 && (*c - r).abs() <= ROUND_OFF * r.abs() {
                *c = r;
            }
            c.abs() >= floor && *c != 0.0
        });
        if self.terms.len() > MAX_TERMS {
            return Err(Failure::TooManyTerms(self.terms.len()));
        }
        Ok(self)
    }
}

impl fmt::Display for Polynomial {
    /// E.g. `2·qd0·cos(q1) − 0.5·p3 + 1`; `0` for the zero polynomial.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        for (k, (m, c)) in self.terms.iter().enumerate() {
            let (sign, magnitude) = if *c < 0.0 { ("−", -c) } else { ("+", *c) };
            match (k, sign) {
                (0, "+") => {}
                (0, _) => write!(f, "{sign}")?,
                _ => write!(f, " {sign} ")?,
            }
            match (magnitude == 1.0, m.0.is_empty()) {
                (true, false) => write!(f, "{m}")?,
                (_, true) => write!(f, "{magnitude}")?,
                (false, false) => write!(f, "{magnitude}·{m}")?,
            }
        }
        Ok(())
    }
}

/// The expansion of one product of monomials into normal-form monomials.
#[derive(Default)]
struct Product {
    /// The resulting (factors, coefficient) terms.
    out: Vec<(Vec<(Atom, u8)>, f64)>,
    /// Joints whose sin appeared squared.
    squared: Vec<u16>,
}

impl Product {
    /// Sets `out` to the normal form of `c · a · b` (one term per subset of the sin
    /// factors that meet squared, through sin² = 1 − cos²).
    fn expand(&mut self, a: &Monomial, b: &Monomial, c: f64) -> Result<(), Failure> {
        self.squared.clear();
        let mut base: Vec<(Atom, u8)> = Vec::with_capacity(a.0.len() + b.0.len());
        let (mut i, mut j) = (0, 0);
        while i < a.0.len() && j < b.0.len() {
            let ((x, ex), (y, ey)) = (a.0[i], b.0[j]);
            match x.cmp(&y) {
                std::cmp::Ordering::Less => {
                    base.push((x, ex));
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    base.push((y, ey));
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    let e = ex.checked_add(ey).ok_or(Failure::Degree)?;
                    match x {
                        Atom::Sin(q) if e >= 2 => {
                            self.squared.push(q);
                            if e > 2 {
                                base.push((x, e - 2));
                            }
                        }
                        _ => base.push((x, e)),
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        base.extend_from_slice(&a.0[i..]);
        base.extend_from_slice(&b.0[j..]);
        self.out.clear();
        self.out.push((base, c));
        for &q in &self.squared {
            for k in 0..self.out.len() {
                let (mut m, c) = self.out[k].clone();
                let cos = Atom::Cos(q);
                match m.binary_search_by_key(&cos, |&(a, _)| a) {
                    Ok(p) => m[p].1 = m[p].1.checked_add(2).ok_or(Failure::Degree)?,
                    Err(p) => m.insert(p, (cos, 2)),
                }
                self.out.push((m, -c));
            }
        }
        Ok(())
    }
}

/// Why an expression has no polynomial normal form here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolyError {
    /// The expansion of `node` has more than [`MAX_TERMS`] terms (`terms` is the
    /// count at which expansion stopped).
    TooManyTerms {
        /// The node whose expansion is too large.
        node: Expr,
        /// Its number of terms when expansion stopped.
        terms: usize,
    },
    /// An exponent of the expansion of `node` exceeds 255.
    Degree {
        /// The node.
        node: Expr,
    },
    /// A coefficient of the expansion of `node` is infinite or NaN.
    NonFinite {
        /// The node.
        node: Expr,
    },
}

impl fmt::Display for PolyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolyError::TooManyTerms { node, terms } => write!(
                f,
                "the polynomial expansion of node {} exceeds {MAX_TERMS} terms ({terms})",
                node.id()
            ),
            PolyError::Degree { node } => {
                write!(f, "the polynomial expansion of node {} has an exponent above 255", node.id())
            }
            PolyError::NonFinite { node } => {
                write!(f, "the polynomial expansion of node {} has a non-finite coefficient", node.id())
            }
        }
    }
}

impl std::error::Error for PolyError {}

/// A [`PolyError`] before the node is known.
#[derive(Debug, Clone, Copy)]
enum Failure {
    TooManyTerms(usize),
    Degree,
    NonFinite,
}

impl Failure {
    fn at(self, node: Expr) -> PolyError {
        match self {
            Failure::TooManyTerms(terms) => PolyError::TooManyTerms { node, terms },
            Failure::Degree => PolyError::Degree { node },
            Failure::NonFinite => PolyError::NonFinite { node },
        }
    }
}

/// Which factors the greedy Horner rebuilding prefers.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Preference {
    /// The factor shared by the most terms.
    Frequency,
    /// Parameters before other factors (a sum over parameters of polynomials in q).
    ParamsFirst,
    /// Parameters only when no other factor is shared (polynomials in q whose
    /// innermost coefficients are linear combinations of parameters).
    ParamsLast,
}

/// All preferences, tried by [`Graph::simplify`] and [`Graph::simplify_many`].
const PREFERENCES: [Preference; 3] = [Preference::ParamsLast, Preference::Frequency, Preference::ParamsFirst];

/// The preference [`Graph::from_polynomial`] uses.
const DEFAULT_PREFERENCE: Preference = Preference::ParamsLast;

/// A factor to split a polynomial by.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Factor {
    Atom(Atom),
    /// A coefficient magnitude other than 1.
    Coefficient(f64),
}

/// The factor to split `terms` by: the one shared by the most terms (at least two)
/// under `preference`, ties going to atoms, then to the smaller atom or coefficient.
fn best_factor(terms: &[(Monomial, f64)], preference: Preference) -> Option<Factor> {
    let mut atoms: FxHashMap<Atom, usize> = FxHashMap::default();
    let mut coefficients: FxHashMap<u64, usize> = FxHashMap::default();
    for (m, c) in terms {
        for &(a, _) in &m.0 {
            *atoms.entry(a).or_insert(0) += 1;
        }
        if c.abs() != 1.0 {
            *coefficients.entry(c.abs().to_bits()).or_insert(0) += 1;
        }
    }
    // Rank: (preference class, count, atoms before coefficients); ties by key order.
    let class = |f: Factor| -> u8 {
        let is_param = matches!(f, Factor::Atom(Atom::Var(Var::Param(_))));
        match preference {
            Preference::Frequency => 0,
            Preference::ParamsFirst => u8::from(is_param),
            Preference::ParamsLast => u8::from(!is_param),
        }
    };
    let mut best: Option<((u8, usize, u8), Factor)> = None;
    let candidates = atoms
        .into_iter()
        .map(|(a, n)| (Factor::Atom(a), n, 1u8))
        .chain(coefficients.into_iter().map(|(bits, n)| (Factor::Coefficient(f64::from_bits(bits)), n, 0u8)));
    for (f, n, is_atom) in candidates {
        if n < 2 {
            continue;
        }
        let rank = (class(f), n, is_atom);
        let better = match &best {
            None => true,
            Some((r, g)) => rank > *r || (rank == *r && precedes(f, *g)),
        };
        if better {
            best = Some((rank, f));
        }
    }
    best.map(|(_, f)| f)
}

/// A total order on factors of equal rank, for determinism.
fn precedes(a: Factor, b: Factor) -> bool {
    match (a, b) {
        (Factor::Atom(x), Factor::Atom(y)) => x < y,
        (Factor::Coefficient(x), Factor::Coefficient(y)) => x < y,
        (Factor::Atom(_), Factor::Coefficient(_)) => true,
        (Factor::Coefficient(_), Factor::Atom(_)) => false,
    }
}

impl Graph {
    /// The polynomial normal form of `e` (see the module docs), or why it has none
    /// within [`MAX_TERMS`] terms per node.
    pub fn to_polynomial(&self, e: Expr) -> Result<Polynomial, PolyError> {
        let mut v = self.to_polynomials(&[e]);
        v.pop().unwrap_or(Ok(Polynomial::default()))
    }

    /// The normal forms of `exprs`, expanding every shared node once.
    pub fn to_polynomials(&self, exprs: &[Expr]) -> Vec<Result<Polynomial, PolyError>> {
        let topo = self.topo(exprs);
        let n = topo.order.len();
        // Remaining uses of each node's polynomial (parents' operands and roots).
        let mut uses = vec![0u32; n];
        for &e in &topo.order {
            for c in self.node(e).children() {
                uses[topo.slot(c)] += 1;
            }
        }
        for &r in exprs {
            uses[topo.slot(r)] += 1;
        }
        let mut slots: Vec<Option<Result<Polynomial, PolyError>>> = Vec::with_capacity(n);
        for &e in &topo.order {
            let node = self.node(e);
            let value = match node {
                Node::Const(x) if !x.is_finite() => Err(Failure::NonFinite.at(e)),
                Node::Const(x) => Ok(Polynomial::term(Monomial::default(), x)),
                Node::Var(v) => Ok(atom_polynomial(Atom::Var(v))),
                Node::Sin(i) => Ok(atom_polynomial(Atom::Sin(i))),
                Node::Cos(i) => Ok(atom_polynomial(Atom::Cos(i))),
                Node::Add(a, b) => {
                    let (sa, sb) = (topo.slot(a), topo.slot(b));
                    match (operand(&mut slots, &uses, sa), operand(&mut slots, &uses, sb)) {
                        (Ok(x), Ok(y)) => x.plus(y).cleaned().map_err(|f| f.at(e)),
                        (Err(err), _) | (_, Err(err)) => Err(err),
                    }
                }
                Node::Mul(a, b) => {
                    let (sa, sb) = (topo.slot(a), topo.slot(b));
                    match (slots[sa].as_ref(), slots[sb].as_ref()) {
                        (Some(Ok(x)), Some(Ok(y))) => {
                            x.times(y).and_then(Polynomial::cleaned).map_err(|f| f.at(e))
                        }
                        (Some(Err(err)), _) | (_, Some(Err(err))) => Err(*err),
                        // Operands are computed before their users and kept until their last use.
                        (None, _) | (_, None) => unreachable!("operand released before its last use"),
                    }
                }
                Node::Neg(a) => operand(&mut slots, &uses, topo.slot(a)).map(Polynomial::negated),
            };
            for c in node.children() {
                let s = topo.slot(c);
                uses[s] -= 1;
                if uses[s] == 0 {
                    slots[s] = None;
                }
            }
            slots.push(Some(value));
        }
        exprs
            .iter()
            .map(|&r| {
                let s = topo.slot(r);
                uses[s] -= 1;
                let value = if uses[s] == 0 { slots[s].take() } else { slots[s].clone() };
                value.unwrap_or(Ok(Polynomial::default()))
            })
            .collect()
    }

    /// A compact expression equal to `p`: greedy multivariate Horner factoring by the
    /// atom or coefficient magnitude shared by the most terms, parameters factored
    /// only after every other shared factor. Sub-polynomials equal up to sign become
    /// shared nodes through hash-consing. (Which preference is best depends on the
    /// input — parameters last on mass-matrix-like test chains, pure frequency on
    /// the UR5 dynamics — so [`Graph::simplify`] tries each.)
    pub fn from_polynomial(&mut self, p: &Polynomial) -> Expr {
        self.rebuild(p.terms.clone(), DEFAULT_PREFERENCE)
    }

    /// `e` in a form with at most as many operations: its normal form rebuilt by
    /// [`Graph::from_polynomial`] (trying each factor preference), or `e` itself when
    /// that is not smaller or the expansion fails.
    pub fn simplify(&mut self, e: Expr) -> Expr {
        self.simplify_many(&[e])[0]
    }

    /// [`Graph::simplify`] of each of `exprs`, expanding shared nodes once. The
    /// results are chosen to minimize the operations of the CSE program of all of
    /// them together: the rebuilt form of an entry is used only where it is not
    /// larger alone, and the whole set only if its program is not larger than the
    /// original's.
    pub fn simplify_many(&mut self, exprs: &[Expr]) -> Vec<Expr> {
        let polys = self.to_polynomials(exprs);
        let cost = |g: &Graph, es: &[Expr]| g.schedule(es).operation_count().total();
        let alone: Vec<usize> = exprs.iter().map(|&e| cost(self, &[e])).collect();
        let mut best = exprs.to_vec();
        let mut best_cost = cost(self, exprs);
        for preference in PREFERENCES {
            let candidate: Vec<Expr> = exprs
                .iter()
                .zip(&polys)
                .zip(&alone)
                .map(|((&e, p), &n)| match p {
                    Ok(p) => {
                        let r = self.rebuild(p.terms.clone(), preference);
                        if cost(self, &[r]) <= n { r } else { e }
                    }
                    Err(_) => e,
                })
                .collect();
            let c = cost(self, &candidate);
            if c < best_cost {
                (best, best_cost) = (candidate, c);
            }
        }
        best
    }

    /// The greedy Horner form of the sum of `terms` (distinct monomials).
    fn rebuild(&mut self, mut terms: Vec<(Monomial, f64)>, preference: Preference) -> Expr {
        let mut summands: Vec<Expr> = Vec::new();
        loop {
            let Some(factor) = best_factor(&terms, preference) else {
                terms.sort_unstable_by(|x, y| x.0.cmp(&y.0));
                for (m, c) in &terms {
                    let t = self.monomial(m, *c);
                    summands.push(t);
                }
                break;
            };
            let (with, without): (Vec<_>, Vec<_>) = terms.into_iter().partition(|(m, c)| match factor {
                Factor::Atom(a) => m.exponent(a) > 0,
                Factor::Coefficient(x) => c.abs() == x,
            });
            let (quotient, f): (Vec<_>, Expr) = match factor {
                Factor::Atom(a) => (
                    with.into_iter().map(|(m, c)| (m.divided_by(a), c)).collect(),
                    self.atom(a),
                ),
                Factor::Coefficient(x) => (
                    with.into_iter().map(|(m, c)| (m, c.signum())).collect(),
                    self.constant(x),
                ),
            };
            let q = self.rebuild_normalized(quotient, preference);
            let t = self.mul(f, q);
            summands.push(t);
            terms = without;
        }
        self.sum(summands)
    }

    /// [`Graph::rebuild`] of `terms` or, when the smallest monomial has a negative
    /// coefficient, the negation of the rebuild of −terms (so that sub-polynomials
    /// equal up to sign share one node).
    fn rebuild_normalized(&mut self, mut terms: Vec<(Monomial, f64)>, preference: Preference) -> Expr {
        let negative = terms.iter().min_by(|x, y| x.0.cmp(&y.0)).is_some_and(|(_, c)| *c < 0.0);
        if !negative {
            return self.rebuild(terms, preference);
        }
        for (_, c) in &mut terms {
            *c = -*c;
        }
        let e = self.rebuild(terms, preference);
        self.neg(e)
    }

    /// The expression of an atom.
    fn atom(&mut self, a: Atom) -> Expr {
        match a {
            Atom::Var(v) => self.var(v),
            Atom::Cos(i) => self.cos_q(i),
            Atom::Sin(i) => self.sin_q(i),
        }
    }

    /// `c · m` as a product in atom order.
    fn monomial(&mut self, m: &Monomial, c: f64) -> Expr {
        let mut acc = self.constant(c);
        for &(a, e) in &m.0 {
            let x = self.atom(a);
            for _ in 0..e {
                acc = self.mul(acc, x);
            }
        }
        acc
    }
}

/// The polynomial of one atom.
fn atom_polynomial(a: Atom) -> Polynomial {
    Polynomial::term(Monomial(vec![(a, 1)]), 1.0)
}

/// The polynomial in `slots[s]`, moved out on its last use and cloned otherwise.
fn operand(
    slots: &mut [Option<Result<Polynomial, PolyError>>],
    uses: &[u32],
    s: usize,
) -> Result<Polynomial, PolyError> {
    let value = if uses[s] == 1 { slots[s].take() } else { slots[s].clone() };
    // Operands are computed before their users and kept until their last use.
    value.unwrap_or_else(|| unreachable!("operand released before its last use"))
}
