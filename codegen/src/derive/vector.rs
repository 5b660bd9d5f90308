//! Symbolic 3-vectors and 3×3 matrices over the expression graph.

use crate::expr::{Expr, Graph};

/// A symbolic 3-vector.
pub type Vec3 = [Expr; 3];
/// A symbolic 3×3 matrix, row-major.
pub type Mat3 = [[Expr; 3]; 3];

/// Numeric geometry closer than this to an integer is taken as that integer, so that
/// rotations built from rpy angles such as π/2 keep their exact zeros and ones.
const SNAP: f64 = 1e-12;

/// `x`, with round-off around integers removed (e.g. cos(π/2) = 6e-17 → 0).
pub fn snap(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() < SNAP {
        r
    } else {
        x
    }
}

/// A numeric vector as constants.
pub fn constant_vector(g: &mut Graph, v: [f64; 3]) -> Vec3 {
    v.map(|x| g.constant(x))
}

/// a + b.
pub fn add(g: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| g.add(a[i], b[i]))
}

/// a × b.
pub fn cross(g: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    let mut component = |i: usize, j: usize| {
        let x = g.mul(a[i], b[j]);
        let y = g.mul(a[j], b[i]);
        g.sub(x, y)
    };
    [component(1, 2), component(2, 0), component(0, 1)]
}

/// [a]×, the matrix with [a]× b = a × b.
pub fn skew(g: &mut Graph, a: &Vec3) -> Mat3 {
    let zero = g.constant(0.0);
    let minus = a.map(|x| g.neg(x));
    [[zero, minus[2], a[1]], [a[2], zero, minus[0]], [minus[1], a[0], zero]]
}

/// a · b.
pub fn dot(g: &mut Graph, a: &Vec3, b: &Vec3) -> Expr {
    g.dot(a.iter().copied(), b.iter().copied())
}

/// s · a for a scalar expression s.
pub fn scale(g: &mut Graph, s: Expr, a: &Vec3) -> Vec3 {
    a.map(|x| g.mul(s, x))
}

/// m · v.
pub fn mat_vec(g: &mut Graph, m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| g.dot(m[i].iter().copied(), v.iter().copied()))
}

/// mᵀ · v.
pub fn mat_t_vec(g: &mut Graph, m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| g.dot((0..3).map(|r| m[r][i]), v.iter().copied()))
}
