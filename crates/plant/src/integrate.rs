//! Integrators for x' = f(t, x) over fixed-size states `SMatrix<f64, ROWS, COLS>`: a
//! vector `SVector<f64, S>` (COLS = 1), or a matrix state such as the plant's N × 4
//! columns (q_l, q̇_l, q_m, q̇_m), which stable Rust cannot flatten to `SVector<f64, 4N>`.
//!
//! * [`rk4_step`] / [`integrate_fixed`]: classical fixed-step Runge–Kutta 4, the
//!   simulation's workhorse (sub-steps per 1 ms controller period from the plant's
//!   fastest rate, see `Integrator::Rk4Auto`).
//! * [`dopri5`]: adaptive Dormand–Prince 5(4) with FSAL and the standard
//!   step-size controller, the reference integrator the fixed-step runs are checked
//!   against.
//!
//! Inputs: the right-hand side is any `FnMut(f64, &X) -> X` with `X = SMatrix<f64, ROWS, COLS>`;
//! the error norm of [`dopri5`] runs over all ROWS·COLS entries.
//! A zero-order hold of the control input over a sample period is the caller's
//! business: capture τ_m(k) in the closure and integrate over [kT, (k+1)T].

use nalgebra::SMatrix;

/// One classical RK4 step of size `h` from (t, x).
pub fn rk4_step<F, const ROWS: usize, const COLS: usize>(
    f: &mut F,
    t: f64,
    x: &SMatrix<f64, ROWS, COLS>,
    h: f64,
) -> SMatrix<f64, ROWS, COLS>
where
    F: FnMut(f64, &SMatrix<f64, ROWS, COLS>) -> SMatrix<f64, ROWS, COLS>,
{
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, &(x + k1 * (h / 2.0)));
    let k3 = f(t + h / 2.0, &(x + k2 * (h / 2.0)));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// Integrates from (t0, x0) to t1 with `substeps` equal RK4 steps (at least one;
/// `substeps = 0` is taken as 1) and returns x(t1).
pub fn integrate_fixed<F, const ROWS: usize, const COLS: usize>(
    mut f: F,
    t0: f64,
    x0: SMatrix<f64, ROWS, COLS>,
    t1: f64,
    substeps: usize,
) -> SMatrix<f64, ROWS, COLS>
where
    F: FnMut(f64, &SMatrix<f64, ROWS, COLS>) -> SMatrix<f64, ROWS, COLS>,
{
    let n = substeps.max(1);
    let h = (t1 - t0) / n as f64;
    let mut x = x0;
    for i in 0..n {
        // t from the index, not accumulated, so t0 + n·h = t1 up to one rounding.
        x = rk4_step(&mut f, t0 + i as f64 * h, &x, h);
    }
    x
}

/// Why [`dopri5`] stopped without reaching t1.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// The step budget ran out.
    #[error("dopri5: {steps} steps taken without reaching t1 (stopped at t = {t})")]
    MaxStepsExceeded {
        /// Where it stopped.
        t: f64,
        /// Steps attempted.
        steps: usize,
    },
    /// The step size fell below the resolution of t (the problem is too stiff or singular).
    #[error("dopri5: step size underflow at t = {t}")]
    StepSizeUnderflow {
        /// Where it stopped.
        t: f64,
    },
    /// The state or its derivative became non-finite.
    #[error("dopri5: non-finite state or derivative at t = {t}")]
    NonFinite {
        /// Where it stopped.
        t: f64,
    },
    /// t0, t1, the tolerances or the options are not usable (t1 < t0, non-finite, ≤ 0).
    #[error("dopri5: invalid arguments")]
    InvalidArguments,
}

/// Options of [`dopri5`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// The most steps (accepted + rejected) before [`IntegrateError::MaxStepsExceeded`].
    pub max_steps: usize,
    /// Initial step; `None` picks one by Hairer's heuristic.
    pub h0: Option<f64>,
    /// Largest step allowed; `None` means t1 − t0.
    pub h_max: Option<f64>,
}

impl Default for Dopri5Options {
    /// rtol = 1e-9, atol = 1e-12, 100 000 steps.
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            max_steps: 100_000,
            h0: None,
            h_max: None,
        }
    }
}

/// Step statistics of a [`dopri5`] run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dopri5Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of f.
    pub evaluations: usize,
}

// Dormand–Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Nørsett & Wanner,
// Solving ODEs I, Table 5.2). The 5th-order weights B equal the last row of A (FSAL).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Error weights: 5th-order minus embedded 4th-order weights (b − b̂).
const E: [f64; 7] = [
    35.0 / 384.0 - 5179.0 / 57600.0,
    0.0,
    500.0 / 1113.0 - 7571.0 / 16695.0,
    125.0 / 192.0 - 393.0 / 640.0,
    -2187.0 / 6784.0 + 92097.0 / 339200.0,
    11.0 / 84.0 - 187.0 / 2100.0,
    -1.0 / 40.0,
];

/// The scaled RMS norm √(mean((v_i / (atol + rtol·max(|a_i|, |b_i|)))²)).
fn scaled_norm<const ROWS: usize, const COLS: usize>(
    v: &SMatrix<f64, ROWS, COLS>,
    a: &SMatrix<f64, ROWS, COLS>,
    b: &SMatrix<f64, ROWS, COLS>,
    o: &Dopri5Options,
) -> f64 {
    let len = ROWS * COLS;
    if len == 0 {
        return 0.0;
    }
    let sum: f64 = (0..len)
        .map(|i| {
            let sc = o.atol + o.rtol * a[i].abs().max(b[i].abs());
            (v[i] / sc).powi(2)
        })
        .sum();
    (sum / len as f64).sqrt()
}

/// Integrates x' = f(t, x) from (t0, x0) to t1 ≥ t0 with Dormand–Prince 5(4):
/// local extrapolation (the 5th-order solution is propagated), FSAL, the error
/// estimate of the embedded 4th-order solution in the scaled RMS norm, and the
/// standard controller h_new = h·min(5, max(0.2, 0.9·err^{−1/5})) (no growth right
/// after a rejection). Returns x(t1) and the step statistics, or an error instead of
/// looping forever.
pub fn dopri5<F, const ROWS: usize, const COLS: usize>(
    mut f: F,
    t0: f64,
    x0: SMatrix<f64, ROWS, COLS>,
    t1: f64,
    opts: &Dopri5Options,
) -> Result<(SMatrix<f64, ROWS, COLS>, Dopri5Stats), IntegrateError>
where
    F: FnMut(f64, &SMatrix<f64, ROWS, COLS>) -> SMatrix<f64, ROWS, COLS>,
{
    let valid = t0.is_finite()
        && t1.is_finite()
        && t1 >= t0
        && opts.rtol >= 0.0
        && opts.atol >= 0.0
        && opts.rtol + opts.atol > 0.0
        && opts.rtol.is_finite()
        && opts.atol.is_finite()
        && opts.h0.is_none_or(|h| h.is_finite() && h > 0.0)
        && opts.h_max.is_none_or(|h| h.is_finite() && h > 0.0);
    if !valid {
        return Err(IntegrateError::InvalidArguments);
    }
    let mut stats = Dopri5Stats::default();
    if t1 == t0 {
        return Ok((x0, stats));
    }
    let h_max = opts.h_max.unwrap_or(t1 - t0).min(t1 - t0);
    let mut t = t0;
    let mut x = x0;
    let mut k = [SMatrix::<f64, ROWS, COLS>::zeros(); 7];
    k[0] = f(t, &x);
    stats.evaluations += 1;
    if !(x.iter().all(|v| v.is_finite()) && k[0].iter().all(|v| v.is_finite())) {
        return Err(IntegrateError::NonFinite { t });
    }
    let mut h = match opts.h0 {
        Some(h) => h,
        None => initial_step(&mut f, t, &x, &k[0], opts, &mut stats),
    }
    .min(h_max);
    let mut just_rejected = false;
    let mut last_rejection_nonfinite = false;
    loop {
        if stats.accepted + stats.rejected >= opts.max_steps {
            return Err(IntegrateError::MaxStepsExceeded {
                t,
                steps: stats.accepted + stats.rejected,
            });
        }
        // Stretch the last step by up to 1 % rather than leave a sliver before t1.
        let last = t + 1.01 * h >= t1;
        if last {
            h = t1 - t;
        }
        if h <= f64::EPSILON * t.abs().max(1.0) {
            return Err(if last_rejection_nonfinite {
                IntegrateError::NonFinite { t }
            } else {
                IntegrateError::StepSizeUnderflow { t }
            });
        }
        // Stages 2..=7; the input of stage 7 is the 5th-order solution (A's last row
        // is b), so k[6] = f(t + h, x_new) is the next step's k[0] (FSAL).
        let mut x_new = x;
        for s in 1..7 {
            x_new = x;
            for (j, kj) in k.iter().enumerate().take(s) {
                if A[s][j] != 0.0 {
                    x_new += kj * (h * A[s][j]);
                }
            }
            k[s] = f(t + C[s] * h, &x_new);
        }
        stats.evaluations += 6;
        let mut err_vec = SMatrix::<f64, ROWS, COLS>::zeros();
        for (j, kj) in k.iter().enumerate() {
            err_vec += kj * (h * E[j]);
        }
        let err = scaled_norm(&err_vec, &x, &x_new, opts);
        if !err.is_finite() || !x_new.iter().all(|v| v.is_finite()) {
            // A step too large can overflow: shrink hard and retry; a right-hand side
            // that is non-finite at every step size ends in NonFinite at underflow.
            stats.rejected += 1;
            h *= 0.2;
            just_rejected = true;
            last_rejection_nonfinite = true;
            continue;
        }
        last_rejection_nonfinite = false;
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        if err <= 1.0 {
            stats.accepted += 1;
            t = if last { t1 } else { t + h };
            x = x_new;
            k[0] = k[6];
            if last {
                return Ok((x, stats));
            }
            h = (h * if just_rejected {
                factor.min(1.0)
            } else {
                factor
            })
            .min(h_max);
            just_rejected = false;
        } else {
            stats.rejected += 1;
            h *= factor.min(1.0);
            just_rejected = true;
        }
    }
}

/// Hairer's initial step heuristic (Solving ODEs I, Sec. II.4, for order 5).
fn initial_step<F, const ROWS: usize, const COLS: usize>(
    f: &mut F,
    t: f64,
    x: &SMatrix<f64, ROWS, COLS>,
    f0: &SMatrix<f64, ROWS, COLS>,
    o: &Dopri5Options,
    stats: &mut Dopri5Stats,
) -> f64
where
    F: FnMut(f64, &SMatrix<f64, ROWS, COLS>) -> SMatrix<f64, ROWS, COLS>,
{
    let d0 = scaled_norm(x, x, x, o);
    let d1 = scaled_norm(f0, x, x, o);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let f1 = f(t + h0, &(x + f0 * h0));
    stats.evaluations += 1;
    let d2 = scaled_norm(&(f1 - f0), x, x, o) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    let h = (100.0 * h0).min(h1);
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6
    }
}
