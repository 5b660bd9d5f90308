//! How gains are written in a configuration (the `serde` feature): a diagonal matrix
//! gain as its diagonal, a vector as its entries, a full matrix row by row — each a
//! list, or one number for every entry. The gain types use these with
//! `#[serde(with = "…")]`, so that a configuration deserializes into them directly,
//! without allocation. Serialization writes lists.

use core::fmt;

use nalgebra::{SMatrix, SVector};
use serde::de::{DeserializeSeed, Deserializer, Error, Expected, IgnoredAny, SeqAccess, Visitor};
use serde::ser::{Serialize, Serializer};

/// Fills its slice from one number (every entry) or a list of exactly its length.
struct Fill<'a>(&'a mut [f64]);

impl<'de> DeserializeSeed<'de> for Fill<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<(), D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Fill<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "one number or a list of {}", self.0.len())
    }
    fn visit_f64<E: Error>(self, x: f64) -> Result<(), E> {
        self.0.fill(x);
        Ok(())
    }
    fn visit_i64<E: Error>(self, x: i64) -> Result<(), E> {
        self.visit_f64(x as f64)
    }
    fn visit_u64<E: Error>(self, x: u64) -> Result<(), E> {
        self.visit_f64(x as f64)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<(), A::Error> {
        let len = self.0.len();
        exactly(seq, len, &Expecting(len), |i, seq| Ok(seq.next_element()?.map(|x| self.0[i] = x)))
    }
}

/// Reads a list of exactly `len` items, item i by `item(i, …)` (`None`: the list
/// ended); a shorter or longer list is an error expecting `expected`.
fn exactly<'de, A: SeqAccess<'de>>(
    mut seq: A,
    len: usize,
    expected: &dyn Expected,
    mut item: impl FnMut(usize, &mut A) -> Result<Option<()>, A::Error>,
) -> Result<(), A::Error> {
    for i in 0..len {
        item(i, &mut seq)?.ok_or_else(|| Error::invalid_length(i, expected))?;
    }
    let mut given = len;
    while seq.next_element::<IgnoredAny>()?.is_some() {
        given += 1;
    }
    if given == len {
        Ok(())
    } else {
        Err(Error::invalid_length(given, expected))
    }
}

/// "one number or a list of N", for [`Error::invalid_length`].
struct Expecting(usize);

impl Expected for Expecting {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "one number or a list of {}", self.0)
    }
}

/// Fills its slices in turn from a list of exactly as many items, each a [`Fill`].
struct FillEach<'a, 'b>(&'a mut [&'b mut [f64]]);

impl<'de> Visitor<'de> for FillEach<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of {} items, each one number or a list", self.0.len())
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<(), A::Error> {
        let len = self.0.len();
        exactly(seq, len, &Items(len), |i, seq| seq.next_element_seed(Fill(&mut *self.0[i])))
    }
}

/// "a list of K items", for [`Error::invalid_length`].
struct Items(usize);

impl Expected for Items {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of {} items", self.0)
    }
}

/// A slice, serialized as a list.
struct List<'a>(&'a [f64]);

impl Serialize for List<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.0)
    }
}

/// A vector gain: its entries, or one number for all.
pub mod entries {
    use super::*;

    /// Writes the entries.
    pub fn serialize<S: Serializer, const D: usize>(v: &SVector<f64, D>, serializer: S) -> Result<S::Ok, S::Error> {
        List(v.as_slice()).serialize(serializer)
    }

    /// Reads one number or D of them.
    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(deserializer: De) -> Result<SVector<f64, D>, De::Error> {
        let mut v = SVector::<f64, D>::zeros();
        Fill(v.as_mut_slice()).deserialize(deserializer)?;
        Ok(v)
    }
}

/// A diagonal matrix gain: its diagonal, or one number for all of it.
pub mod diagonal {
    use super::*;

    /// Writes the diagonal.
    pub fn serialize<S: Serializer, const N: usize>(m: &SMatrix<f64, N, N>, serializer: S) -> Result<S::Ok, S::Error> {
        List(m.diagonal().as_slice()).serialize(serializer)
    }

    /// Reads the diagonal: one number or N of them.
    pub fn deserialize<'de, De: Deserializer<'de>, const N: usize>(deserializer: De) -> Result<SMatrix<f64, N, N>, De::Error> {
        Ok(SMatrix::from_diagonal(&super::entries::deserialize(deserializer)?))
    }
}

/// A full square matrix gain, row by row (N² numbers), or one number for every entry.
pub mod rows {
    use super::*;

    /// Writes the entries row by row.
    pub fn serialize<S: Serializer, const N: usize>(m: &SMatrix<f64, N, N>, serializer: S) -> Result<S::Ok, S::Error> {
        List(m.transpose().as_slice()).serialize(serializer)
    }

    /// Reads one number or N² of them, row by row.
    pub fn deserialize<'de, De: Deserializer<'de>, const N: usize>(deserializer: De) -> Result<SMatrix<f64, N, N>, De::Error> {
        let mut transposed = SMatrix::<f64, N, N>::zeros();
        Fill(transposed.as_mut_slice()).deserialize(deserializer)?;
        Ok(transposed.transpose())
    }
}

/// K vector gains (e.g. one per derivative order): a list of K items, each its
/// entries or one number.
pub mod entries_each {
    use super::*;

    /// Writes a list of lists.
    pub fn serialize<S: Serializer, const D: usize, const K: usize>(v: &[SVector<f64, D>; K], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(v.iter().map(|x| List(x.as_slice())))
    }

    /// Reads K items, each one number or D of them.
    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize, const K: usize>(
        deserializer: De,
    ) -> Result<[SVector<f64, D>; K], De::Error> {
        let mut out = [SVector::<f64, D>::zeros(); K];
        let mut slices = out.each_mut().map(|v| v.as_mut_slice());
        deserializer.deserialize_seq(FillEach(&mut slices))?;
        Ok(out)
    }
}

/// K diagonal matrix gains: a list of K items, each a diagonal or one number.
pub mod diagonals {
    use super::*;

    /// Writes a list of diagonals.
    pub fn serialize<S: Serializer, const N: usize, const K: usize>(m: &[SMatrix<f64, N, N>; K], serializer: S) -> Result<S::Ok, S::Error> {
        super::entries_each::serialize(&m.each_ref().map(|m| m.diagonal()), serializer)
    }

    /// Reads K diagonals.
    pub fn deserialize<'de, De: Deserializer<'de>, const N: usize, const K: usize>(
        deserializer: De,
    ) -> Result<[SMatrix<f64, N, N>; K], De::Error> {
        let diagonals: [SVector<f64, N>; K] = super::entries_each::deserialize(deserializer)?;
        Ok(diagonals.map(|d| SMatrix::from_diagonal(&d)))
    }
}
