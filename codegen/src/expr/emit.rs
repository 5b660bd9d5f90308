//! Emission of a [`Program`] as `no_std` Rust: `let` statements over `f64`.
//!
//! The caller decides how symbols and the sin/cos atoms are spelled through
//! [`Naming`] (e.g. `q[0]`, `qd[1]`, `p[3]`, and `s0`/`c0` which it computes once,
//! for robots with the robots crate's `trig::sincos`), and where each output goes. The emitted code uses
//! arithmetic only. Constants are literals that round-trip exactly.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::schedule::{Operand, Program, Sign, Term};
use super::var::Var;

/// How symbols, atoms and temporaries are spelled in emitted code. Each method must
/// return a primary expression (a path, an indexing or a parenthesized expression).
pub trait Naming {
    /// The spelling of a symbol.
    fn var(&self, v: Var) -> TokenStream;
    /// The spelling of sin q_i (default `s{i}`, which the caller computes once).
    fn sin(&self, joint: u16) -> TokenStream {
        let name = format_ident!("s{}", joint);
        quote!(#name)
    }
    /// The spelling of cos q_i (default `c{i}`).
    fn cos(&self, joint: u16) -> TokenStream {
        let name = format_ident!("c{}", joint);
        quote!(#name)
    }
    /// The name of temporary `k` (default `t{k}`).
    fn temp(&self, k: u32) -> TokenStream {
        let name = format_ident!("t{}", k);
        quote!(#name)
    }
}

/// Arrays per signal and order (`q[i]`, `qd[i]`, `qdd[i]`, `v[i]`, `vd[i]`, `a[i]`, …),
/// parameters `p[k]`, atoms `s{i}` and `c{i}`, temporaries `t{k}`.
#[derive(Copy, Clone, Debug, Default)]
pub struct DefaultNaming;

impl Naming for DefaultNaming {
    fn var(&self, v: Var) -> TokenStream {
        let array = format_ident!("{}", v.base_name());
        let index = Literal::usize_unsuffixed(v.index());
        quote!(#array[#index])
    }
}

/// An `f64` constant as a primary expression: a literal that parses back to the same
/// value, parenthesized when negative; non-finite values as `f64` constants.
pub fn constant(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(f64::NAN)
    } else if x.is_infinite() {
        if x > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        }
    } else if x.is_sign_negative() {
        let lit = Literal::f64_unsuffixed(-x);
        quote!((-#lit))
    } else {
        let lit = Literal::f64_unsuffixed(x);
        quote!(#lit)
    }
}

/// An operand as a primary expression.
pub fn operand<N: Naming + ?Sized>(op: Operand, naming: &N) -> TokenStream {
    match op {
        Operand::Const(x) => constant(x),
        Operand::Var(v) => naming.var(v),
        Operand::Sin(i) => naming.sin(i),
        Operand::Cos(i) => naming.cos(i),
        Operand::Temp(k) => naming.temp(k),
    }
}

/// Binding strength of a term's top operator (higher binds tighter).
fn level(t: &Term) -> u8 {
    match t {
        Term::Sum(_) => 1,
        Term::Product(_) => 2,
        Term::Neg(_) => 3,
        Term::Operand(_) => 4,
    }
}

/// A term as an expression, parenthesized unless it binds at least as tight as `min`.
fn term_at<N: Naming + ?Sized>(t: &Term, min: u8, naming: &N) -> TokenStream {
    let body = match t {
        Term::Operand(op) => operand(*op, naming),
        Term::Sum(terms) => {
            let mut out = TokenStream::new();
            for (k, (sign, t)) in terms.iter().enumerate() {
                match (k, sign) {
                    (0, Sign::Plus) => out.extend(term_at(t, 1, naming)),
                    (0, Sign::Minus) => out.extend({
                        let x = term_at(t, 3, naming);
                        quote!(-#x)
                    }),
                    (_, Sign::Plus) => {
                        let x = term_at(t, 2, naming);
                        out.extend(quote!(+ #x));
                    }
                    (_, Sign::Minus) => {
                        let x = term_at(t, 2, naming);
                        out.extend(quote!(- #x));
                    }
                }
            }
            out
        }
        Term::Product(factors) => {
            let mut out = TokenStream::new();
            for (k, f) in factors.iter().enumerate() {
                if k > 0 {
                    out.extend(quote!(*));
                }
                out.extend(term_at(f, 3, naming));
            }
            out
        }
        Term::Neg(t) => {
            let x = term_at(t, 4, naming);
            quote!(-#x)
        }
    };
    if level(t) >= min {
        body
    } else {
        quote!((#body))
    }
}

/// A term as an expression.
pub fn term<N: Naming + ?Sized>(t: &Term, naming: &N) -> TokenStream {
    term_at(t, 0, naming)
}

/// The `let` statements defining every temporary of `program`, in order.
pub fn statements<N: Naming + ?Sized>(program: &Program, naming: &N) -> TokenStream {
    let lets = (0u32..).zip(&program.instructions).map(|(k, t)| {
        let name = naming.temp(k);
        let value = term(t, naming);
        quote!(let #name = #value;)
    });
    quote!(#(#lets)*)
}

/// A block computing `program` and assigning output `i` to `place(i)`
/// (e.g. `|i| quote!(out[#i])`).
pub fn block<N: Naming + ?Sized>(program: &Program, naming: &N, mut place: impl FnMut(usize) -> TokenStream) -> TokenStream {
    let lets = statements(program, naming);
    let stores = program.outputs.iter().enumerate().map(|(i, &op)| {
        let target = place(i);
        let value = operand(op, naming);
        quote!(#target = #value;)
    });
    quote!({ #lets #(#stores)* })
}

/// The temporaries of a program packed into the slots of one array `t`: a slot is
/// reused once the value in it is dead. Long programs then compile as assignments
/// instead of one `let` per temporary — rustc opens a nested scope per `let`, and a
/// function with tens of thousands of them overflows its stack. With constant indices,
/// LLVM's scalar replacement turns the slots back into registers.
struct Slots<'a, N: Naming + ?Sized> {
    inner: &'a N,
    slot: Vec<u32>,
}

impl<N: Naming + ?Sized> Naming for Slots<'_, N> {
    fn var(&self, v: Var) -> TokenStream {
        self.inner.var(v)
    }

    fn sin(&self, joint: u16) -> TokenStream {
        self.inner.sin(joint)
    }

    fn cos(&self, joint: u16) -> TokenStream {
        self.inner.cos(joint)
    }

    fn temp(&self, k: u32) -> TokenStream {
        let s = Literal::u32_unsuffixed(self.slot[k as usize]);
        quote!(t[#s])
    }
}

/// Calls `f` with every temporary a term reads.
fn for_each_temp(t: &Term, f: &mut impl FnMut(u32)) {
    match t {
        Term::Operand(Operand::Temp(k)) => f(*k),
        Term::Operand(_) => {}
        Term::Sum(terms) => terms.iter().for_each(|(_, t)| for_each_temp(t, f)),
        Term::Product(factors) => factors.iter().for_each(|t| for_each_temp(t, f)),
        Term::Neg(t) => for_each_temp(t, f),
    }
}

/// When a temporary's value is last needed.
#[derive(Copy, Clone, PartialEq, Eq)]
enum LastUse {
    /// Never read (its slot is free right after it is written).
    Never,
    /// Last read by this instruction.
    By(usize),
    /// An output: live to the end.
    Output,
}

/// Slot of each temporary (linear-scan allocation over last uses) and the slot count.
fn allocate_slots(program: &Program) -> (Vec<u32>, u32) {
    let count = program.instructions.len();
    let mut last_use = vec![LastUse::Never; count];
    for (k, t) in program.instructions.iter().enumerate() {
        for_each_temp(t, &mut |j| last_use[j as usize] = LastUse::By(k));
    }
    for op in &program.outputs {
        if let Operand::Temp(j) = *op {
            last_use[j as usize] = LastUse::Output;
        }
    }
    let mut dying: Vec<Vec<usize>> = vec![Vec::new(); count];
    for (j, &u) in last_use.iter().enumerate() {
        if let LastUse::By(k) = u {
            dying[k].push(j);
        }
    }
    let (mut slot, mut free, mut slots) = (vec![0u32; count], Vec::<u32>::new(), 0u32);
    for k in 0..count {
        // Values last read by instruction k are dead once it has read them, so k may
        // overwrite one of them.
        free.extend(dying[k].iter().map(|&j| slot[j]));
        slot[k] = free.pop().unwrap_or_else(|| {
            slots += 1;
            slots - 1
        });
        if last_use[k] == LastUse::Never {
            free.push(slot[k]);
        }
    }
    (slot, slots)
}

/// The statements computing `program` with temporaries in reused array slots, the
/// value of each output as an expression valid after them, and the number of slots
/// (the length of the temporary array, i.e. the function's stack cost in `f64`s).
pub fn slotted<N: Naming + ?Sized>(program: &Program, naming: &N) -> (TokenStream, Vec<TokenStream>, u32) {
    let (slot, count) = allocate_slots(program);
    let slots = Slots { inner: naming, slot };
    let declaration = if count == 0 {
        TokenStream::new()
    } else {
        let count = Literal::u32_unsuffixed(count);
        quote!(let mut t = [0.0f64; #count];)
    };
    let assignments = (0u32..).zip(&program.instructions).map(|(k, t)| {
        let target = slots.temp(k);
        let value = term(t, &slots);
        quote!(#target = #value;)
    });
    let outputs = program.outputs.iter().map(|&op| operand(op, &slots)).collect();
    (quote!(#declaration #(#assignments)*), outputs, count)
}
