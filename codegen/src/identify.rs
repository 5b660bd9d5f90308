//! Base (minimal, identifiable) parameters from numeric samples of a regressor.
//!
//! The regressor of the full parameter vector π (10 standard inertial parameters per
//! link, then one viscous friction coefficient per joint) has linearly dependent and
//! zero columns. Stacking it at random states and taking columns greedily in a
//! preferred order (Gram–Schmidt) splits them into an independent set I and a
//! dependent set D with Y_D = Y_I K, so Y π = Y_I (π_I + K π_D): the base parameters
//! are β = π_I + K π_D and the base regressor is Y_I (Gautier's numerical method).
//!
//! A description may instead name its own parametrization θ = C π (the paper's rig,
//! Table 1). It is accepted only if it is a valid base: every direction of π the
//! regressor sees is seen by C (Y (E − C⁺C) = 0: no information lost), and the
//! regressor expressed in θ has full column rank (no θ is unidentifiable or
//! redundant). Its regressor is then Y_θ = Y_S C_S⁻¹ for a set S of columns of C that
//! is invertible.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// Relative tolerance on the pivots of R that decides numerical rank.
const RANK_TOLERANCE: f64 = 1e-9;
/// Coefficients smaller than this are structural zeros produced by round-off.
const COEFFICIENT_EPSILON: f64 = 1e-10;

/// A parametrization of the dynamics by base parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    /// Name of each base parameter.
    pub names: Vec<String>,
    /// β_b = Σ (column, coefficient): each base parameter as a combination of the full
    /// parameter vector π.
    pub definitions: Vec<Vec<(usize, f64)>>,
    /// Y_b = Σ (column, coefficient): each base-parameter column of the regressor as a
    /// combination of columns of the full regressor (of the frames the derivation runs
    /// in, which for per-link inertials are slid along the joint axes; `definitions`
    /// are restated in the description's).
    pub regressor_columns: Vec<Vec<(usize, f64)>>,
}

impl BaseParameters {
    /// Number of base parameters P.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are none (a robot whose dynamics vanish).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The definition of β_b in the full parameters named `names`, e.g.
    /// `link1.izz + 0.117649·link2.m`, each coefficient to 12 significant digits (the
    /// products of offsets behind them leave round-off such as 0.42499999999999993).
    pub fn definition_text(&self, b: usize, names: &[String]) -> String {
        self.definitions[b]
            .iter()
            .map(|&(c, k)| {
                let k: f64 = format!("{k:.11e}").parse().expect("a formatted f64 parses");
                if k == 1.0 { names[c].clone() } else { format!("{k}·{}", names[c]) }
            })
            .collect::<Vec<_>>()
            .join(" + ")
    }

    /// β for given values of the full parameter vector π.
    pub fn values(&self, full: &[f64]) -> Vec<f64> {
        self.definitions
            .iter()
            .map(|d| d.iter().map(|&(c, k)| k * full[c]).sum())
            .collect()
    }
}

/// Why a parametrization could not be found or was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// A named parametrization misses a direction of π the dynamics depend on.
    #[error("the named parameters do not determine the dynamics: the regressor still depends on {0} outside their span (relative residual {1:.2e})")]
    NotSufficient(String, f64),
    /// A named parametrization has a parameter the dynamics cannot identify.
    #[error("the named parameters are not a base: the regressor in them has rank {rank} for {count} parameters")]
    NotMinimal {
        /// Numerical rank found.
        rank: usize,
        /// Number of named parameters.
        count: usize,
    },
    /// The named definitions are linearly dependent.
    #[error("the named parameter definitions are linearly dependent (rank {rank} of {count})")]
    DependentDefinitions {
        /// Rank of C.
        rank: usize,
        /// Number of definitions.
        count: usize,
    },
}

/// Column-pivoted QR of `a`: (column order, numerical rank, R).
fn pivoted_qr(a: &Mat<f64>) -> (Vec<usize>, usize, Mat<f64>) {
    let qr = a.col_piv_qr();
    let order: Vec<usize> = qr.P().arrays().0.to_vec();
    let r = qr.thin_R().to_owned();
    let diag = r.nrows().min(r.ncols());
    let largest = if diag > 0 { r[(0, 0)].abs() } else { 0.0 };
    let rank = (0..diag)
        .take_while(|&k| largest > 0.0 && r[(k, k)].abs() > RANK_TOLERANCE * largest)
        .count();
    (order, rank, r)
}

/// Solves the upper-triangular R11 x = b (R11 = leading rank × rank block of `r`).
fn back_substitute(r: &Mat<f64>, rank: usize, b: &[f64]) -> Vec<f64> {
    let mut x = b.to_vec();
    for i in (0..rank).rev() {
        let s: f64 = (i + 1..rank).map(|j| r[(i, j)] * x[j]).sum();
        x[i] = (x[i] - s) / r[(i, i)];
    }
    x
}

fn clean(x: f64) -> Option<f64> {
    (x.abs() > COEFFICIENT_EPSILON).then_some(x)
}

/// The coefficients of `x` in an orthonormal `basis` and what is left of it
/// (Gram–Schmidt, twice for numerical orthogonality).
fn project(basis: &[Vec<f64>], mut x: Vec<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut coefficients = vec![0.0; basis.len()];
    for _ in 0..2 {
        for (k, b) in basis.iter().enumerate() {
            let along: f64 = b.iter().zip(&x).map(|(u, v)| u * v).sum();
            coefficients[k] += along;
            x.iter_mut().zip(b).for_each(|(v, u)| *v -= along * u);
        }
    }
    (coefficients, x)
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Base parameters of a regressor from stacked samples `stacked` (rows: samples × n,
/// columns: the full parameter vector), with `names[c]` the name of column c.
///
/// Columns are taken greedily in the order `preference` (every column once): a column
/// is independent when what is left of it after projecting out the columns already
/// taken exceeds the rank tolerance relative to the largest column. So the base is
/// the earliest independent set in that order — deterministic, insensitive to
/// round-off in the samples, and, with the shallowest links first, the one whose
/// columns have the shortest way to travel in a recursive regressor. Each base
/// parameter is named after its independent column, with the dependent columns it
/// absorbs listed (e.g. `izz1 + 0.18·m2`) in [`BaseParameters::definitions`].
///
/// # Panics
/// If `preference` does not list every column exactly once.
pub fn base_parameters(stacked: &Mat<f64>, names: &[String], preference: &[usize]) -> BaseParameters {
    let columns = stacked.ncols();
    let mut sorted = preference.to_vec();
    sorted.sort_unstable();
    assert!(sorted.iter().copied().eq(0..columns), "the preference lists every column once");
    let column = |c: usize| -> Vec<f64> { (0..stacked.nrows()).map(|i| stacked[(i, c)]).collect() };
    let scale = (0..columns).map(|c| norm(&column(c))).fold(0.0, f64::max);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    // independent[k]: its column and its coefficients in basis[..=k] (a column of R).
    let mut independent: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut dependent: Vec<(usize, Vec<f64>)> = Vec::new();
    for &c in preference {
        let (mut coefficients, rest) = project(&basis, column(c));
        let left = norm(&rest);
        if scale > 0.0 && left > RANK_TOLERANCE * scale {
            coefficients.push(left);
            basis.push(rest.iter().map(|v| v / left).collect());
            independent.push((c, coefficients));
        } else {
            dependent.push((c, coefficients));
        }
    }
    // A dependent column in the independent ones: solve R x = its coefficients.
    let r = Mat::from_fn(independent.len(), independent.len(), |i, k| {
        independent[k].1.get(i).copied().unwrap_or(0.0)
    });
    let mut order: Vec<usize> = (0..independent.len()).collect();
    order.sort_unstable_by_key(|&k| independent[k].0);
    let mut definitions: Vec<Vec<(usize, f64)>> = order.iter().map(|&k| vec![(independent[k].0, 1.0)]).collect();
    for (d, coefficients) in &dependent {
        let x = back_substitute(&r, coefficients.len(), coefficients);
        for (b, &k) in order.iter().enumerate() {
            if let Some(x) = x.get(k).copied().and_then(clean) {
                definitions[b].push((*d, x));
            }
        }
    }
    BaseParameters {
        names: order.iter().map(|&k| names[independent[k].0].clone()).collect(),
        definitions,
        regressor_columns: order.iter().map(|&k| vec![(independent[k].0, 1.0)]).collect(),
    }
}

/// Checks a named parametrization θ = C π (rows of `definitions`, each a list of
/// (column, coefficient); parameters no row mentions are structurally zero) against
/// stacked regressor samples and returns it as base
/// parameters, or says why it is not a valid base.
pub fn named_base_parameters(
    stacked: &Mat<f64>,
    names: &[String],
    definitions: &[Vec<(usize, f64)>],
    column_names: &[String],
) -> Result<BaseParameters, IdentifyError> {
    let count = definitions.len();
    let columns = stacked.ncols();
    let c = Mat::from_fn(count, columns, |i, j| {
        definitions[i].iter().filter(|&&(col, _)| col == j).map(|&(_, k)| k).sum()
    });
    // S: an invertible set of columns of C.
    let (order, rank, _) = pivoted_qr(&c);
    if rank < count {
        return Err(IdentifyError::DependentDefinitions { rank, count });
    }
    let selected = &order[..count];
    let c_s = Mat::from_fn(count, count, |i, j| c[(i, selected[j])]);
    let g = c_s.partial_piv_lu().inverse();
    // Y_θ = Y_S G, and the residual Y − Y_θ C must vanish.
    let y_s = Mat::from_fn(stacked.nrows(), count, |i, j| stacked[(i, selected[j])]);
    let y_theta = &y_s * &g;
    let residual = stacked - &y_theta * &c;
    let scale = stacked.norm_max().max(f64::MIN_POSITIVE);
    // Parameters that no definition mentions are structurally zero: their columns
    // carry no information.
    let mentioned = |j: usize| definitions.iter().flatten().any(|&(col, _)| col == j);
    let worst = (0..columns)
        .filter(|&j| mentioned(j))
        .map(|j| (j, residual.col(j).norm_max() / scale))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    if worst.1 > 1e-8 {
        return Err(IdentifyError::NotSufficient(column_names[worst.0].clone(), worst.1));
    }
    let (_, theta_rank, _) = pivoted_qr(&y_theta);
    if theta_rank < count {
        return Err(IdentifyError::NotMinimal { rank: theta_rank, count });
    }
    Ok(BaseParameters {
        names: names.to_vec(),
        definitions: definitions.to_vec(),
        regressor_columns: (0..count)
            .map(|t| {
                (0..count)
                    .filter_map(|s| clean(g[(s, t)]).map(|x| (selected[s], x)))
                    .collect()
            })
            .collect(),
    })
}
