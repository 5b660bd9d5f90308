//! Every claim of `fjr_verification::summary` with the quick budget: each outcome is
//! the expected one (the paper's claim holds, or fails as `MISPRINTS.md` documents).
//! `cargo xtask verify --full` runs the same functions with the full budget.

use fjr_verification::summary::{self, markdown, Budget, Outcome};

fn check(outcomes: &[Outcome]) {
    println!("{}", markdown(outcomes));
    for o in outcomes {
        assert!(o.as_expected(), "{}: holds = {}, expected {} (margin {:e})", o.claim, o.holds, o.expected, o.margin);
        assert!(!o.margin.is_nan(), "{}: NaN margin", o.claim);
    }
}

#[test]
fn properties_and_assumption1() {
    check(&[
        summary::property1(Budget::Quick),
        summary::rig_mass_extremes(),
        summary::property2_rig(),
        summary::property2_certificate(),
        summary::property2_all(Budget::Quick),
        summary::property3(Budget::Quick),
        summary::assumption1(Budget::Quick),
        summary::reference_speed_bound(),
    ]);
}

#[test]
fn gain_conditions() {
    check(&summary::gain_conditions());
}

#[test]
fn output_dynamics() {
    let mut outcomes = vec![summary::v1_synthetic(Budget::Quick)];
    outcomes.extend(summary::v1_rig(Budget::Quick));
    check(&outcomes);
}

#[test]
fn zero_dynamics() {
    check(&[summary::v2_closed_form(Budget::Quick), summary::v2_sign_in_ball(Budget::Quick), summary::initial_level()]);
}

#[test]
fn closed_loops() {
    let mut outcomes = summary::theorem1();
    outcomes.push(summary::mb_linear(Budget::Quick));
    check(&outcomes);
}

#[test]
fn constants_table_has_every_printed_constant() {
    let table = summary::constants_markdown();
    println!("{table}");
    for printed in ["2.1259", "0.2464", "0.0091", "0.0703", "0.0355"] {
        assert!(table.contains(printed), "{printed} missing");
    }
}
