//! Checks of the claims of Montoya-Cháirez et al. (2021), docs/equations.md §6.
//!
//! * [`rig`]: the rig of Sec. 5.1 (Table 1), its workspace and the constants the
//!   paper prints;
//! * [`search`], [`constants`], [`conditions`] (from `fjr-conditions`, which
//!   `fjr conditions` also uses): extremization on an interval; Property 1 (λmin,
//!   λmax of M), Property 2 (kC1, eq (9)) and the reference-speed bound ‖q̇ld‖; the
//!   gain conditions (52)–(54), (61), (67)–(69) as rows;
//! * [`identities`]: Property 3 (eqs (10)–(11)) and Assumption 1 (eq (12)) as
//!   residuals of the generated code;
//! * [`output_dynamics`]: V1 of (51) along the output dynamics (49)–(50);
//! * [`rig_output`]: V1 of (51) along the rig's NAC closed loop, with an estimated W;
//! * [`zero_dynamics`]: V2 of (59) along the zero dynamics (56)–(58);
//! * [`summary`]: one [`summary::Outcome`] per claim, for the tests and `verify_summary`;
//! * [`closed_loop`]: simulations of the NAC (Theorem 1) and MB ((32)–(33)) loops;
//! * [`rounds_to`]: whether a computed value is a number as `MISPRINTS.md` states it.

pub mod closed_loop;
pub mod identities;
pub mod output_dynamics;
pub mod rig;
pub mod rig_output;
pub mod summary;
pub mod zero_dynamics;

pub use fjr_conditions::{conditions, constants, search};

/// Whether `value` rounds to the decimal `stated`, written as `MISPRINTS.md` states
/// numbers ("0.120", "5.7e-7", "39", "-0.0359"): |value − stated| is at most half a
/// unit in the last digit of `stated`'s mantissa.
///
/// # Panics
/// If `stated` is not a decimal number.
pub fn rounds_to(value: f64, stated: &str) -> bool {
    let (mantissa, exponent) = match stated.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().expect("a decimal exponent")),
        None => (stated, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let target: f64 = stated.parse().expect("a decimal number");
    (value - target).abs() <= 0.5 * 10f64.powi(exponent - decimals) * (1.0 + 1e-9)
}
