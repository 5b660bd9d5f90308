//! A robot's parameters — β and the flexible-joint data K, J, Fvm — and the
//! gain-validation machinery every `…Gains::validate` shares.

use crate::robot::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::filters::FilterError;

/// A flexible-joint robot's parameters: the base parameters β of its rigid link
/// dynamics (M, C, g, Fvl; Assumption 1, eq (12)) and the flexible-joint diagonals K,
/// J, Fvm of eqs (1)–(2). The generated robot type is the structure and these the
/// numbers (as Pinocchio keeps a Model's structure apart from its values): a
/// controller is given nominal ones (`Setup`), a simulated plant true ones.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RobotParameters<const N: usize, const P: usize> {
    /// Base parameters β.
    pub beta: SVector<f64, P>,
    /// K (> 0), J (> 0) and Fvm (≥ 0).
    pub flexible: FlexibleParameters<N>,
}

impl<const N: usize, const P: usize> RobotParameters<N, P> {
    /// Checked parameters ([`Self::validate`]).
    pub fn new(beta: SVector<f64, P>, flexible: FlexibleParameters<N>) -> Result<Self, GainError> {
        let parameters = Self { beta, flexible };
        parameters.validate()?;
        Ok(parameters)
    }

    /// The nominal β of robot `R`'s description with `flexible`, checked.
    pub fn nominal<R: RigidDynamics<N, P>>(flexible: FlexibleParameters<N>) -> Result<Self, GainError> {
        Self::new(R::nominal_base_parameters(), flexible)
    }

    /// β, K, J, Fvm as robot `R`'s description gives them; `Err` names the first joint
    /// without flexible-joint data ([`FlexibleParameters::described`]).
    pub fn described<R: RigidDynamics<N, P>>() -> Result<Self, &'static str> {
        Ok(Self { beta: R::nominal_base_parameters(), flexible: FlexibleParameters::described::<R, P>()? })
    }

    /// β finite, K and J finite and positive, Fvm finite and non-negative.
    pub fn validate(&self) -> Result<(), GainError> {
        finite("beta", &self.beta)?;
        self.flexible.validate()
    }
}

/// The flexible-joint (motor side) parameters of eqs (1)–(2): the diagonals of the
/// joint stiffness K, the rotor inertia J and the rotor viscous friction Fvm.
///
/// The link side (M, C, g, Fvl) comes from the generated robot and its base
/// parameters β (docs/equations.md §1–§2).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlexibleParameters<const N: usize> {
    /// Diagonal of the joint stiffness K \[N·m/rad or N/m\].
    pub k: SVector<f64, N>,
    /// Diagonal of the rotor inertia J (reflected to the link side).
    pub j: SVector<f64, N>,
    /// Diagonal of the rotor viscous friction Fvm.
    pub fvm: SVector<f64, N>,
}

impl<const N: usize> FlexibleParameters<N> {
    /// K, J, Fvm of robot `R` as its description gives them
    /// ([`RigidDynamics::JOINTS`]); `Err` names the first joint without flexible-joint
    /// data.
    pub fn described<R: RigidDynamics<N, P>, const P: usize>() -> Result<Self, &'static str> {
        let mut f = Self::uniform(0.0, 0.0, 0.0);
        for (i, (joint, name)) in R::JOINTS.iter().zip(R::JOINT_NAMES).enumerate() {
            let data = joint.flexible.ok_or(name)?;
            (f.k[i], f.j[i], f.fvm[i]) = (data.stiffness, data.rotor_inertia, data.rotor_friction);
        }
        Ok(f)
    }

    /// The same `k`, `j`, `fvm` on every joint (e.g. the made-up SCARA parameters).
    pub fn uniform(k: f64, j: f64, fvm: f64) -> Self {
        Self { k: SVector::repeat(k), j: SVector::repeat(j), fvm: SVector::repeat(fvm) }
    }

    /// K and J must be finite and positive, Fvm finite and non-negative.
    pub fn validate(&self) -> Result<(), GainError> {
        positive_vector("K", &self.k)?;
        positive_vector("J", &self.j)?;
        nonnegative_vector("Fvm", &self.fvm)
    }
}

/// Why a set of gains (or parameters) was rejected by `validate`.
///
/// Each variant names the offending gain as the paper writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainError {
    /// An entry is NaN or infinite.
    NonFinite(&'static str),
    /// An entry that must be positive (a diagonal of a positive definite gain, a
    /// positive scalar) is zero or negative.
    NonPositive(&'static str),
    /// An entry that must be non-negative (a friction coefficient) is negative.
    Negative(&'static str),
    /// An off-diagonal entry of a gain that must be diagonal is non-zero.
    NotDiagonal(&'static str),
    /// Gains whose closed-loop companion matrix is not Hurwitz (the ANN's A_T of
    /// (85): no positive definite P exists).
    NotHurwitz(&'static str),
    /// A dimension does not match what the controller needs (e.g. the NAC's input
    /// dimension is not 6n + 1).
    WrongSize(&'static str),
    /// A lower bound is not below its upper bound (the AJTF projection (82)).
    EmptyInterval(&'static str),
    /// A filter the controller needs could not be built.
    Filter(FilterError),
}

impl core::fmt::Display for GainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite(g) => write!(f, "gain {g} is not finite"),
            Self::NonPositive(g) => write!(f, "gain {g} must be positive"),
            Self::Negative(g) => write!(f, "gain {g} must be non-negative"),
            Self::NotDiagonal(g) => write!(f, "gain {g} must be diagonal"),
            Self::NotHurwitz(g) => write!(f, "gains {g} do not make the error dynamics Hurwitz"),
            Self::WrongSize(g) => write!(f, "gain {g} has the wrong size"),
            Self::EmptyInterval(g) => write!(f, "bounds {g}: lower bound not below upper bound"),
            Self::Filter(e) => write!(f, "filter: {e}"),
        }
    }
}

impl core::error::Error for GainError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Filter(e) => Some(e),
            _ => None,
        }
    }
}

impl From<FilterError> for GainError {
    fn from(e: FilterError) -> Self {
        Self::Filter(e)
    }
}

/// Every entry finite.
pub fn finite<const R: usize, const C: usize>(
    name: &'static str,
    m: &SMatrix<f64, R, C>,
) -> Result<(), GainError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(GainError::NonFinite(name))
    }
}

/// A finite, positive scalar.
pub fn positive_scalar(name: &'static str, x: f64) -> Result<(), GainError> {
    if !x.is_finite() {
        Err(GainError::NonFinite(name))
    } else if x <= 0.0 {
        Err(GainError::NonPositive(name))
    } else {
        Ok(())
    }
}

/// A finite vector with positive entries (the diagonal of a positive definite matrix).
pub fn positive_vector<const R: usize>(
    name: &'static str,
    v: &SVector<f64, R>,
) -> Result<(), GainError> {
    finite(name, v)?;
    if v.iter().all(|&x| x > 0.0) {
        Ok(())
    } else {
        Err(GainError::NonPositive(name))
    }
}

/// A finite vector with non-negative entries.
pub fn nonnegative_vector<const R: usize>(
    name: &'static str,
    v: &SVector<f64, R>,
) -> Result<(), GainError> {
    finite(name, v)?;
    if v.iter().all(|&x| x >= 0.0) {
        Ok(())
    } else {
        Err(GainError::Negative(name))
    }
}

/// A finite, diagonal matrix with a positive diagonal (diagonal positive definite).
pub fn diagonal_positive<const R: usize>(
    name: &'static str,
    m: &SMatrix<f64, R, R>,
) -> Result<(), GainError> {
    finite(name, m)?;
    for i in 0..R {
        for j in 0..R {
            if i != j && m[(i, j)] != 0.0 {
                return Err(GainError::NotDiagonal(name));
            }
        }
    }
    positive_vector(name, &m.diagonal())
}
