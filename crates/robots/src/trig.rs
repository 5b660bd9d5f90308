//! sin and cos of all of a function's joint angles at once.
//!
//! Every generated function starts with the sine and cosine of each joint angle it
//! needs; one `libm::sincos` per joint is a large part of the smaller functions' time.
//! [`sincos`] computes them together, in pairs of lanes that the compiler keeps in
//! 128-bit SIMD registers where the target has them (SSE2 on x86_64), with the same
//! IEEE operations per lane as a single angle gets (so the same bits): the argument reduced by fdlibm's three-part π/2 (exact for |x| < 2²⁰ π/2),
//! the fdlibm / musl kernels `__sin` and `__cos` on [−π/4, π/4], then the quadrant's
//! swap and signs, all without a branch on the data. Results are within 1 ulp of
//! `libm::sincos` (tested). Arguments beyond [`REDUCED_RANGE`], infinities and NaN go to
//! `libm::sincos`.
//!
//! The reduction's constants and the kernels' polynomials are fdlibm's (Sun
//! Microsystems; its notice is in the repository's `NOTICE`, notice E).

// fdlibm's constants as it prints them (21 significant digits), so that each can be
// checked against its source; the compiler rounds them to the same doubles.
#![allow(clippy::excessive_precision)]

use core::ops::{Add, Mul, Sub};

/// |x| up to which the three-part reduction is exact; beyond it [`sincos`] defers to
/// `libm` (no joint angle comes near it: 2²⁰ · π/2 ≈ 1.6 · 10⁶ rad).
pub const REDUCED_RANGE: f64 = 1.647e6;

/// 2/π (fdlibm's `invpio2`, 6.36619772367581382433e-01, is this same double).
const INV_PIO2: f64 = core::f64::consts::FRAC_2_PI;
/// π/2 in three parts of 33 significant bits each and the rest (fdlibm's `pio2_1`,
/// `pio2_2`, `pio2_3`, `pio2_3t`): k times a part is exact for |k| < 2²⁰.
const PIO2: [f64; 4] = [1.57079632673412561417e+00, 6.07710050630396597660e-11, 2.02226624871116645580e-21, 8.47842766036889956997e-32];
/// 1.5 · 2⁵²: adding it rounds to the nearest integer, which its low bits then hold.
const TO_INTEGER: f64 = 6_755_399_441_055_744.0;
/// fdlibm's `__sin` coefficients S1…S6 on [−π/4, π/4].
const S: [f64; 6] = [
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
];
/// fdlibm's `__cos` coefficients C1…C6 on [−π/4, π/4].
const C: [f64; 6] = [
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
];

/// (sin xᵢ, cos xᵢ) for every lane i, within 1 ulp of `libm::sincos`.
#[inline]
pub fn sincos<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    let mut sin = [0.0; K];
    let mut cos = [0.0; K];
    // NaN and the arguments beyond the reduced range go to libm.
    if x.iter().any(|v| v.is_nan() || libm::fabs(*v) > REDUCED_RANGE) {
        for i in 0..K {
            (sin[i], cos[i]) = libm::sincos(x[i]);
        }
        return (sin, cos);
    }
    let mut i = 0;
    while i + 2 <= K {
        let (Pair(s), Pair(c)) = kernel(Pair([x[i], x[i + 1]]));
        (sin[i], sin[i + 1], cos[i], cos[i + 1]) = (s[0], s[1], c[0], c[1]);
        i += 2;
    }
    while i < K {
        (sin[i], cos[i]) = kernel(x[i]);
        i += 1;
    }
    (sin, cos)
}

/// The lanes [`kernel`] runs on: IEEE arithmetic lane by lane and the quadrant's
/// bit operations.
trait Lanes: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// (sin x, cos x) from (sin r, cos r) for x = r + k π/2, with k mod 4 in the low
    /// bits of `shifted` (x · 2/π + 1.5 · 2⁵²): odd k swaps the two; sin changes sign
    /// for k = 2, 3 and cos for k = 1, 2.
    fn quadrant(shifted: Self, sin_r: Self, cos_r: Self) -> (Self, Self);
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }

    #[inline(always)]
    fn quadrant(shifted: Self, sin_r: Self, cos_r: Self) -> (Self, Self) {
        let k = shifted.to_bits();
        let swap = (k & 1).wrapping_neg();
        let (s, c) = (sin_r.to_bits(), cos_r.to_bits());
        let sin = (c & swap) | (s & !swap);
        let cos = (s & swap) | (c & !swap);
        let (sin_sign, cos_sign) = ((k & 2) << 62, (k.wrapping_add(1) & 2) << 62);
        (f64::from_bits(sin ^ sin_sign), f64::from_bits(cos ^ cos_sign))
    }
}

/// sin and cos of |x| ≤ [`REDUCED_RANGE`], lane by lane, without a branch.
#[inline(always)]
fn kernel<L: Lanes>(x: L) -> (L, L) {
    let c = L::splat;
    let shifted = x * c(INV_PIO2) + c(TO_INTEGER);
    let k = shifted - c(TO_INTEGER);
    let r = PIO2.iter().fold(x, |r, &part| r - k * c(part));
    let z = r * r;
    let w = z * z;
    let sin_r = {
        let p = c(S[1]) + z * (c(S[2]) + z * c(S[3])) + z * w * (c(S[4]) + z * c(S[5]));
        r + z * r * (c(S[0]) + z * p)
    };
    let cos_r = {
        let p = z * (c(C[0]) + z * (c(C[1]) + z * c(C[2]))) + w * w * (c(C[3]) + z * (c(C[4]) + z * c(C[5])));
        let half = c(0.5) * z;
        let one_minus = c(1.0) - half;
        one_minus + (((c(1.0) - one_minus) - half) + z * p)
    };
    L::quadrant(shifted, sin_r, cos_r)
}

/// Two lanes side by side: the same steps on both, which the compiler's SLP
/// vectorizer turns into SSE2 instructions on x86_64.
#[derive(Copy, Clone)]
struct Pair([f64; 2]);

impl Add for Pair {
    type Output = Pair;
    #[inline(always)]
    fn add(self, o: Pair) -> Pair {
        Pair([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl Sub for Pair {
    type Output = Pair;
    #[inline(always)]
    fn sub(self, o: Pair) -> Pair {
        Pair([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl Mul for Pair {
    type Output = Pair;
    #[inline(always)]
    fn mul(self, o: Pair) -> Pair {
        Pair([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

impl Lanes for Pair {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Pair([x, x])
    }

    #[inline(always)]
    fn quadrant(shifted: Self, sin_r: Self, cos_r: Self) -> (Self, Self) {
        let [(s0, c0), (s1, c1)] = [0, 1].map(|i| f64::quadrant(shifted.0[i], sin_r.0[i], cos_r.0[i]));
        (Pair([s0, s1]), Pair([c0, c1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (same sign, finite).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        let (a, b) = (a.to_bits() as i64, b.to_bits() as i64);
        (a - b).unsigned_abs()
    }

    /// Arguments over several turns both ways, near every multiple of π/4 up to
    /// 40 rad (where the quadrant changes and where cancellation is worst), and a
    /// few large ones still inside the reduced range.
    fn arguments() -> impl Iterator<Item = f64> {
        let spread = (0..20_000).map(|i| 40.0 * libm::sin(0.7390851332151607 * i as f64));
        let quadrant_edges = (-51..=51).flat_map(|k| {
            let edge = k as f64 * core::f64::consts::FRAC_PI_4;
            [edge, edge + 1e-9, edge - 1e-9, f64::from_bits(edge.to_bits() + 1)]
        });
        let large = [1e3, -7.5e4, 1.2e6, REDUCED_RANGE];
        spread.chain(quadrant_edges).chain(large)
    }

    #[test]
    fn within_one_ulp_of_libm() {
        let mut worst = 0;
        for x in arguments() {
            let ([s], [c]) = sincos([x]);
            let (ls, lc) = libm::sincos(x);
            // Near a zero of sin or cos, compare absolutely (the reduction's error
            // is below 1e-31 there; libm's own result is 1 ulp from the true one).
            for (ours, theirs) in [(s, ls), (c, lc)] {
                if theirs.abs() > 1e-12 {
                    worst = worst.max(ulps(ours, theirs));
                } else {
                    assert!((ours - theirs).abs() < 1e-28, "{x}: {ours} vs {theirs}");
                }
            }
        }
        assert!(worst <= 1, "{worst} ulps from libm");
    }

    #[test]
    fn pairs_of_lanes_give_the_bits_of_single_lanes() {
        let xs: [f64; 7] = [0.3, -1.2, 2.5, 0.7, -2.9, 12.0, -0.0];
        let (s, c) = sincos(xs);
        for (i, &x) in xs.iter().enumerate() {
            let ([si], [ci]) = sincos([x]);
            assert_eq!((s[i].to_bits(), c[i].to_bits()), (si.to_bits(), ci.to_bits()), "lane {i}");
        }
    }

    #[test]
    fn beyond_the_range_and_non_finite_are_libms() {
        let xs = [0.5, 1e7, f64::INFINITY, f64::NAN];
        let (s, c) = sincos(xs);
        for (i, &x) in xs.iter().enumerate() {
            let (ls, lc) = libm::sincos(x);
            assert!(s[i].to_bits() == ls.to_bits() || (s[i].is_nan() && ls.is_nan()), "sin {x}");
            assert!(c[i].to_bits() == lc.to_bits() || (c[i].is_nan() && lc.is_nan()), "cos {x}");
        }
        // Lanes inside the range in a call that also has one beyond it: libm's too.
        assert_eq!(s[0], libm::sin(0.5));
    }
}
