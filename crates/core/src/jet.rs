//! [`Jet`]: a signal and its time derivatives at one instant — the one type for a
//! reference (q_ld … q_ld⁽⁴⁾), a joint trajectory a generated jet is evaluated along
//! (q … q⃛), and what it returns ((M, Ṁ, M̈), (Y, Ẏ, Ÿ)).

use core::ops::{Index, IndexMut};

use nalgebra::SVector;

/// A signal and its first K − 1 total time derivatives: `jet[0]` the value, `jet[k]`
/// the k-th derivative. The order is in the type: a reference is a `Jet<_, 5>` (the
/// MB controller needs q⃛_ld, the ANN controller (84)–(88) and the NAC's q̈_md after
/// (44) q_ld⁽⁴⁾), a generated second-order jet a `Jet<_, 3>` along a `Jet<_, 4>` of q.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<T, const K: usize>(pub [T; K]);

impl<T, const K: usize> Jet<T, K> {
    /// The same jet with its k-th derivative replaced by `d`.
    pub fn with(mut self, k: usize, d: T) -> Self {
        self.0[k] = d;
        self
    }
}

impl<T, const K: usize> Index<usize> for Jet<T, K> {
    type Output = T;
    /// The k-th derivative (0: the value).
    fn index(&self, k: usize) -> &T {
        &self.0[k]
    }
}

impl<T, const K: usize> IndexMut<usize> for Jet<T, K> {
    fn index_mut(&mut self, k: usize) -> &mut T {
        &mut self.0[k]
    }
}

impl<const N: usize, const K: usize> Jet<SVector<f64, N>, K> {
    /// At rest at `q`: every derivative zero.
    pub fn at_rest(q: SVector<f64, N>) -> Self {
        let mut d = [SVector::zeros(); K];
        d[0] = q;
        Self(d)
    }

    /// Whether every entry of every derivative is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|d| d.iter().all(|x| x.is_finite()))
    }
}
