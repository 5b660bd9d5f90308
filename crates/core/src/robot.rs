//! The traits every generated robot implements (`fjr-robots` holds the generated
//! modules), and the description data they carry.
//!
//! All dynamics are linear in the base parameters β, so every function takes β
//! explicitly: a plant can use the true values while a controller uses estimates.

use nalgebra::{SMatrix, SVector};

use crate::jet::Jet;

/// A vector of joint quantities.
pub type JointVector<const N: usize> = SVector<f64, N>;
/// A vector of base parameters β.
pub type ParameterVector<const P: usize> = SVector<f64, P>;
/// An N × N joint-space matrix (M, C, …).
pub type JointMatrix<const N: usize> = SMatrix<f64, N, N>;

/// Position and velocity limits of a joint (URDF `<limit>`), as its description gives
/// them; absent for continuous joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit magnitude (rad/s or m/s), if given.
    pub velocity: Option<f64>,
    /// Effort limit magnitude (N·m or N), if given.
    pub effort: Option<f64>,
}

/// A joint's flexible-joint data of docs/equations.md §1 (eqs (1)–(2)) and its
/// sensing (docs/equations.md §4), as its description gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleJoint {
    /// Joint stiffness k (diagonal entry of K), N·m/rad; > 0.
    pub stiffness: f64,
    /// Rotor inertia reflected to the link side (diagonal entry of J), kg·m²; > 0.
    pub rotor_inertia: f64,
    /// Rotor viscous friction (diagonal entry of Fvm), N·m·s/rad; > 0.
    pub rotor_friction: f64,
    /// Motor gear ratio (motor turns per rotor-side output turn): the motor encoder's ratio; > 0.
    pub gear_ratio: f64,
    /// Link-encoder gear ratio (encoder turns per link turn); > 0.
    pub link_encoder_ratio: f64,
    /// Encoder counts per revolution, before quadrature; > 0.
    pub encoder_counts_per_rev: u32,
}

/// What a robot's description says about one coordinate beyond its rigid dynamics,
/// emitted with the dynamics so that a consumer needs no description file at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointData {
    /// Its limits; `None` for a continuous joint.
    pub limits: Option<JointLimits>,
    /// Its flexible-joint data; `None` when the description gives none.
    pub flexible: Option<FlexibleJoint>,
}

/// Rigid link-side dynamics of an N-joint robot in its P base parameters β
/// (docs/equations.md §1–§2; Property 3 and Assumption 1 of the paper).
///
/// `Y(q, q̇, v, a) β = M(q) a + C(q, q̇) v + Fvl v + g(q)`, with C the
/// Christoffel-symbol matrix so that Ṁ − 2C is skew-symmetric.
///
/// A robot is a unit type (`Copy`), so that a controller built for it can be copied
/// (`fjr_experiment::linearized` steps copies of one).
pub trait RigidDynamics<const N: usize, const P: usize>: Copy {
    /// Robot name, as in its description.
    const NAME: &'static str;
    /// Joint names in tree order.
    const JOINT_NAMES: [&'static str; N];
    /// Names of the base parameters β (the description's own names where it has them).
    const BASE_PARAMETER_NAMES: [&'static str; P];
    /// Each coordinate's limits and flexible-joint data, in the order of `JOINT_NAMES`.
    const JOINTS: [JointData; N];
    /// The configuration (TOML, `fjr simulate`'s format) the robot's runs default to,
    /// as the description names it (`configuration = …`): e.g. the paper's gains and
    /// reference on its rig; `None` when the description names none.
    const DEFAULT_CONFIGURATION: Option<&'static str>;

    /// β of the description's nominal values.
    fn nominal_base_parameters() -> ParameterVector<P>;
    /// Inertia matrix M(q).
    fn mass_matrix(beta: &ParameterVector<P>, q: &JointVector<N>) -> JointMatrix<N>;
    /// Coriolis matrix C(q, q̇) from Christoffel symbols.
    fn coriolis_matrix(
        beta: &ParameterVector<P>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
    ) -> JointMatrix<N>;
    /// Gravity torque g(q).
    fn gravity(beta: &ParameterVector<P>, q: &JointVector<N>) -> JointVector<N>;
    /// The rigid inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (eq (1) without
    /// friction and spring), as one expression: cheaper than assembling it.
    fn inverse_dynamics(
        beta: &ParameterVector<P>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
        qdd: &JointVector<N>,
    ) -> JointVector<N>;
    /// The Coriolis and centripetal torque C(q, q̇) q̇.
    fn coriolis_torque(
        beta: &ParameterVector<P>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
    ) -> JointVector<N>;
    /// Link-side viscous friction torque Fvl q̇.
    fn friction(beta: &ParameterVector<P>, qd: &JointVector<N>) -> JointVector<N>;
    /// What forward dynamics needs in one pass: M(q) and the bias torque
    /// C(q, q̇) q̇ + g(q) + Fvl q̇ of eq (1), sharing the trigonometric atoms and
    /// common subexpressions that separate calls would compute twice (a plant's
    /// right-hand side evaluates this millions of times per run).
    fn mass_matrix_and_bias(
        beta: &ParameterVector<P>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
    ) -> (JointMatrix<N>, JointVector<N>);
    /// The Slotine–Li regressor Y(q, q̇, v, a) (eq (12), Assumption 1).
    fn regressor(
        q: &JointVector<N>,
        qd: &JointVector<N>,
        v: &JointVector<N>,
        a: &JointVector<N>,
    ) -> SMatrix<f64, N, P>;
    /// (M, Ṁ, M̈) along a joint trajectory (Ṁ = C + Cᵀ by Property 3).
    fn mass_matrix_jet(beta: &ParameterVector<P>, q: &Jet<JointVector<N>, 4>) -> Jet<JointMatrix<N>, 3>;
    /// (Y, Ẏ, Ÿ) along a joint trajectory with the v and a signals' jets.
    fn regressor_jet(
        q: &Jet<JointVector<N>, 4>,
        v: &Jet<JointVector<N>, 3>,
        a: &Jet<JointVector<N>, 3>,
    ) -> Jet<SMatrix<f64, N, P>, 3>;
}

/// The paper's K⁻¹-scaled, row-split regressor Φ (eq (41), docs/equations.md §2):
/// Φ(q, q̇, a) θ = K⁻¹ Y(q, q̇, q̇, a) β, where column s of Φ carries base parameter
/// `THETA_LAYOUT[s].0` in row `THETA_LAYOUT[s].1` only, so θ_s = β_b / k_row.
pub trait ScaledRegressor<const N: usize, const P: usize, const S: usize>:
    RigidDynamics<N, P>
{
    /// For each column of Φ: (index into β, row of Φ / joint whose stiffness scales it).
    const THETA_LAYOUT: [(usize, usize); S];

    /// θ from β and the joint stiffnesses k (diagonal of K).
    fn scaled_parameters(beta: &ParameterVector<P>, k: &JointVector<N>) -> SVector<f64, S> {
        SVector::from_fn(|s, _| {
            let (b, row) = Self::THETA_LAYOUT[s];
            beta[b] / k[row]
        })
    }
    /// Φ(q, q̇, a): the rows of Y(q, q̇, q̇, a) split by [`ScaledRegressor::THETA_LAYOUT`].
    fn scaled_regressor(
        q: &JointVector<N>,
        qd: &JointVector<N>,
        a: &JointVector<N>,
    ) -> SMatrix<f64, N, S> {
        Self::split_rows(&Self::regressor(q, qd, qd, a))
    }
    /// Φ's layout applied to a regressor-shaped matrix: column s holds row
    /// `THETA_LAYOUT[s].1` of column `THETA_LAYOUT[s].0`, zeros elsewhere.
    fn split_rows(y: &SMatrix<f64, N, P>) -> SMatrix<f64, N, S> {
        let mut phi = SMatrix::zeros();
        for (s, &(b, row)) in Self::THETA_LAYOUT.iter().enumerate() {
            phi[(row, s)] = y[(row, b)];
        }
        phi
    }
    /// Φ θ for the Φ split from the regressor-shaped `y` (`split_rows(y) θ`), without
    /// forming Φ: each of its columns has one entry, so this is S products, not N·S.
    /// With `y` a term of the (Y, Ẏ, Ÿ) jet at v = q̇ this is a term of Φθ's jet,
    /// as q̇md and q̈md after eq (44) need.
    ///
    /// A row's consecutive columns (the generated layouts keep them together) are
    /// summed in four registers and the sum added to `out[row]` once: a sum carried
    /// in `out[row]` itself would wait for a store and a reload at every term.
    fn split_mul(y: &SMatrix<f64, N, P>, theta: &SVector<f64, S>) -> JointVector<N> {
        let at = const { storage_indices::<N, S>(&Self::THETA_LAYOUT) };
        let run_end = const { run_ends(&Self::THETA_LAYOUT) };
        let (y, theta) = (y.as_slice(), theta.as_slice());
        let mut out = JointVector::zeros();
        let mut start = 0;
        while start < S {
            let end = run_end[start];
            let (at, theta) = (&at[start..end], &theta[start..end]);
            let mut sums = [0.0; 4];
            let (whole, rest) = (at.chunks_exact(4), theta.chunks_exact(4));
            for (i, t) in whole.clone().zip(rest.clone()) {
                for k in 0..4 {
                    sums[k] += y[i[k]] * t[k];
                }
            }
            for (k, (&i, &t)) in whole.remainder().iter().zip(rest.remainder()).enumerate() {
                sums[k] += y[i] * t;
            }
            out[Self::THETA_LAYOUT[start].1] += (sums[0] + sums[1]) + (sums[2] + sums[3]);
            start = end;
        }
        out
    }
    /// Φᵀ x for the Φ split from `y` (`split_rows(y)ᵀ x`), without forming Φ: entry s
    /// is `y[(row, b)] x[row]` for (b, row) = `THETA_LAYOUT[s]` (as in the adaptation law (44)).
    fn split_tr_mul(y: &SMatrix<f64, N, P>, x: &JointVector<N>) -> SVector<f64, S> {
        let at = const { storage_indices::<N, S>(&Self::THETA_LAYOUT) };
        let run_end = const { run_ends(&Self::THETA_LAYOUT) };
        let y = y.as_slice();
        let mut out = SVector::<f64, S>::zeros();
        let mut start = 0;
        while start < S {
            let end = run_end[start];
            let x_row = x[Self::THETA_LAYOUT[start].1];
            for (o, &i) in out.as_mut_slice()[start..end].iter_mut().zip(&at[start..end]) {
                *o = y[i] * x_row;
            }
            start = end;
        }
        out
    }
}

/// For each position s of a layout, the end (exclusive) of the run of consecutive
/// entries in the same row that contains s.
const fn run_ends<const S: usize>(layout: &[(usize, usize); S]) -> [usize; S] {
    let mut end = [S; S];
    let mut s = S;
    while s > 1 {
        s -= 1;
        end[s - 1] = if layout[s - 1].1 == layout[s].1 { end[s] } else { s };
    }
    end
}

/// Where each (column b, row) of a layout sits in a column-major N-row matrix's
/// storage, `row + N · b`: one index per entry instead of two.
const fn storage_indices<const N: usize, const S: usize>(layout: &[(usize, usize); S]) -> [usize; S] {
    let mut at = [0; S];
    let mut s = 0;
    while s < S {
        at[s] = layout[s].1 + N * layout[s].0;
        s += 1;
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_storage_of_a_layout_whose_rows_come_back() {
        // (column, row): row 1, row 1, row 0, row 1.
        let layout = [(0, 1), (3, 1), (2, 0), (1, 1)];
        assert_eq!(run_ends(&layout), [2, 2, 3, 4]);
        assert_eq!(storage_indices::<2, 4>(&layout), [1, 7, 4, 3]);
    }
}
