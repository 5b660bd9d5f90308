//! Reference trajectories and their analytic time derivatives ("jets").
//!
//! The paper's experiment (Sec. 5.1, eqs (76)–(77)) tracks
//! `q_ldi(t) = b_i (1 − e^{−2t³}) + c_i (1 − e^{−2t³}) sin(w_i t)`.
//! The controllers need this reference with derivatives up to the fourth, a
//! [`Jet`]`<_, 5>`.

use nalgebra::SVector;

use crate::jet::Jet;

/// A reference trajectory for N joints, evaluated with its derivatives up to the 4th.
pub trait ReferenceTrajectory<const N: usize> {
    /// The jet (position and derivatives 1..=4) at time `t` \[s\].
    fn jet(&self, t: f64) -> Jet<SVector<f64, N>, 5>;
}

/// The paper's reference (76)–(77), generalized to N joints with per-joint b, c, w:
/// `q_ldi(t) = (1 − e^{−2t³}) (b_i + c_i sin(w_i t))` for t ≥ 0.
///
/// For t < 0 (and non-finite t) the reference is at rest at 0, its value at t = 0.
/// Position, velocity and acceleration are continuous at t = 0; q⃛_ld jumps there
/// from 0 to 12 b_i (the envelope's third derivative is 12 at t = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperTrajectory<const N: usize> {
    /// Offsets b_i \[rad\].
    pub b: SVector<f64, N>,
    /// Sine amplitudes c_i \[rad\].
    pub c: SVector<f64, N>,
    /// Sine frequencies w_i \[rad/s\].
    pub w: SVector<f64, N>,
}

impl<const N: usize> PaperTrajectory<N> {
    /// The trajectory with per-joint offsets `b`, amplitudes `c`, frequencies `w`.
    pub fn new(b: SVector<f64, N>, c: SVector<f64, N>, w: SVector<f64, N>) -> Self {
        Self { b, c, w }
    }

    /// Derivatives 0..=4 of the envelope s(t) = 1 − e^{−2t³}.
    ///
    /// With E = e^{u}, u = −2t³ (u' = −6t², u'' = −12t, u''' = −12, u⁽⁴⁾ = 0), Faà di
    /// Bruno gives E' = u'E, E'' = (u'' + u'²)E, E''' = (u''' + 3u'u'' + u'³)E,
    /// E⁽⁴⁾ = (4u'u''' + 3u''² + 6u'²u'' + u'⁴)E, and s⁽ᵏ⁾ = −E⁽ᵏ⁾ for k ≥ 1.
    fn envelope(t: f64) -> [f64; 5] {
        let e = libm::exp(-2.0 * t * t * t);
        let u1 = -6.0 * t * t;
        let u2 = -12.0 * t;
        let u3 = -12.0;
        [
            1.0 - e,
            -u1 * e,
            -(u2 + u1 * u1) * e,
            -(u3 + 3.0 * u1 * u2 + u1 * u1 * u1) * e,
            -(4.0 * u1 * u3 + 3.0 * u2 * u2 + 6.0 * u1 * u1 * u2 + u1 * u1 * u1 * u1) * e,
        ]
    }
}

/// The rig's reference of Sec. 5.1: b = π/5, c = π/9 \[rad\], w = (1.5, 2) \[rad/s\].
pub fn paper_rig() -> PaperTrajectory<2> {
    use core::f64::consts::PI;
    PaperTrajectory::new(
        SVector::from([PI / 5.0, PI / 5.0]),
        SVector::from([PI / 9.0, PI / 9.0]),
        SVector::from([1.5, 2.0]),
    )
}

impl<const N: usize> ReferenceTrajectory<N> for PaperTrajectory<N> {
    /// Leibniz rule on q = s·g with g(t) = b + c sin(wt):
    /// q⁽ⁿ⁾ = Σ_k C(n,k) s⁽ᵏ⁾ g⁽ⁿ⁻ᵏ⁾, where g' = cw cos, g'' = −cw² sin,
    /// g''' = −cw³ cos, g⁽⁴⁾ = cw⁴ sin.
    fn jet(&self, t: f64) -> Jet<SVector<f64, N>, 5> {
        if t.is_nan() || t <= 0.0 || t.is_infinite() {
            return Jet::at_rest(SVector::zeros());
        }
        let s = Self::envelope(t);
        // Binomial coefficients C(n, k) for n = 0..=4.
        const BINOM: [[f64; 5]; 5] = [
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 2.0, 1.0, 0.0, 0.0],
            [1.0, 3.0, 3.0, 1.0, 0.0],
            [1.0, 4.0, 6.0, 4.0, 1.0],
        ];
        let mut d = [SVector::<f64, N>::zeros(); 5];
        for i in 0..N {
            let (b, c, w) = (self.b[i], self.c[i], self.w[i]);
            let (sn, cs) = (libm::sin(w * t), libm::cos(w * t));
            let g = [
                b + c * sn,
                c * w * cs,
                -c * w * w * sn,
                -c * w * w * w * cs,
                c * w * w * w * w * sn,
            ];
            for (n, dn) in d.iter_mut().enumerate() {
                dn[i] = (0..=n).map(|k| BINOM[n][k] * s[k] * g[n - k]).sum();
            }
        }
        Jet(d)
    }
}
