//! The latched fault every controller shares (docs/equations.md §3, "Fault behaviour").

use fjr_controller::JointState;
use fjr_controller::{Controller, Fault, Jet, Measurement};
use nalgebra::SVector;

fn meas<const N: usize>(x: f64) -> Measurement<N> {
    let v = SVector::repeat(x);
    Measurement { t: 0.1, state: JointState { ql: v, qld: v, qm: v * 1.01, qmd: v } }
}

fn reference<const N: usize>() -> Jet<SVector<f64, N>, 5> {
    let v = SVector::repeat(0.3);
    Jet([v, v, v, v, v])
}

/// Non-finite measurement, non-finite reference, and a finite input so large that
/// the controller's signals overflow (standing in for divergence) each latch their fault, command
/// zero torque until reset, and reset clears them.
pub fn check_latch<C: Controller<N>, const N: usize>(c: &mut C) {
    let r = reference::<N>();
    let tau = c.step(&meas(0.1), &r);
    assert!(c.fault().is_none() && tau.iter().all(|x| x.is_finite()), "{}", c.name());
    c.reset();

    let mut bad = meas::<N>(0.1);
    bad.state.qm[0] = f64::NAN;
    assert_eq!(c.step(&bad, &r), SVector::<f64, N>::zeros());
    assert_eq!(c.fault(), Some(Fault::NonFiniteMeasurement), "{}", c.name());
    assert_eq!(c.step(&meas(0.1), &r), SVector::<f64, N>::zeros(), "{}: latched", c.name());
    c.reset();
    assert!(c.fault().is_none());

    let mut bad_ref = r;
    bad_ref[4][N - 1] = f64::INFINITY;
    assert_eq!(c.step(&meas(0.1), &bad_ref), SVector::<f64, N>::zeros());
    assert_eq!(c.fault(), Some(Fault::NonFiniteReference), "{}", c.name());
    c.reset();

    let mut huge = meas::<N>(0.1);
    (huge.state.ql[0], huge.state.qm[0]) = (-1e308, 1e308); // finite, but K(qm − ql) overflows
    assert_eq!(c.step(&huge, &r), SVector::<f64, N>::zeros());
    assert_eq!(c.fault(), Some(Fault::NonFiniteState), "{}", c.name());
    assert_eq!(c.step(&meas(0.1), &r), SVector::<f64, N>::zeros(), "{}: latched", c.name());
    c.reset();
    assert!(c.fault().is_none());
    let tau = c.step(&meas(0.1), &r);
    assert!(tau.iter().all(|x| x.is_finite()) && tau != SVector::<f64, N>::zeros(), "{}: after reset", c.name());
}
