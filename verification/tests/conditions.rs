//! The gain conditions (52)–(54), (61), (67)–(69) for the paper's gains, with the
//! printed constants and with the recomputed ones; the outcome is pinned.

use fjr_verification::rig::paper_conditions;
use fjr_verification::conditions::{evaluate, Config, ConditionRow};
use fjr_verification::rig::rig_constants;
use fjr_controller::NacGains;
use fjr_verification::rig::PRINTED_KD_MIN;
use fjr_verification::rounds_to;

fn print(title: &str, rows: &[ConditionRow]) {
    println!("{title}");
    for r in rows {
        println!("  {:<62} {:>12.6} {:>12.6} {}", r.name, r.left, r.right, if r.holds { "holds" } else { "FAILS" });
    }
}

fn find<'a>(rows: &'a [ConditionRow], prefix: &str) -> &'a ConditionRow {
    rows.iter().find(|r| r.name.starts_with(prefix)).unwrap_or_else(|| panic!("no row {prefix}"))
}

#[test]
fn paper_gains_outcome_is_pinned() {
    let rows = evaluate(&paper_conditions());
    print("paper's gains, printed constants", &rows);
    // Every condition holds with the printed constants and ε̄ = ‖W‖ = 0 …
    assert!(rows.iter().all(|r| r.holds));
    // … (68) only just: γ = 0.24 against 0.2449.
    let c68 = find(&rows, "(68)");
    assert!((c68.left - 0.2449).abs() < 5e-4 && c68.left - c68.right < 0.01, "{c68:?}");
    // r of (67) is ~0.0115: the guaranteed ball is tiny.
    let r = find(&rows, "(67)");
    assert!(r.left > 0.0 && r.left < 0.02, "{r:?}");
    // (54): ‖W‖_F must stay below √(4·40·0.01/15) = 0.3266 (derived, λmin{α} = 40).
    let w = find(&rows, "(54) derived: √");
    assert!((w.left - (4.0f64 * 40.0 * 0.01 / 15.0).sqrt()).abs() < 1e-12);
    assert!(rounds_to(w.left, "0.3266"), "{w:?}");
    // (69): the printed number 0.0355 is kC1‖q̇ld‖/λmin{K} (kC1, not kC1²).
    let derived = find(&rows, "(69) derived");
    let printed = find(&rows, "(69) as printed");
    assert!((derived.right - PRINTED_KD_MIN).abs() < 5e-5, "{derived:?}");
    assert!((printed.right - PRINTED_KD_MIN).abs() > 0.03, "{printed:?}");
    assert!(rounds_to(derived.right, "0.035475") && rounds_to(printed.right, "0.0025"), "{derived:?} {printed:?}");
    // The gain list labelled Kv is Kd = diag(0.1, 0.05), and with it λmin{Kd} > 0.0355.
    let kd = NacGains::paper_rig().output.kd;
    assert_eq!((kd[(0, 0)], kd[(1, 1)], kd[(0, 1)], kd[(1, 0)]), (0.1, 0.05, 0.0, 0.0));
    assert!(derived.holds && derived.left == 0.05, "{derived:?}");
}

#[test]
fn conditions_with_recomputed_constants() {
    let config = Config { constants: rig_constants(), ..paper_conditions() };
    let rows = evaluate(&config);
    print("paper's gains, recomputed constants (tight kC1)", &rows);
    assert!(rows.iter().all(|r| r.holds));
    // The tight kC1 enlarges the ball of (67) by more than an order of magnitude.
    let (r_printed, r_tight) = (find(&evaluate(&paper_conditions()), "(67)").left, find(&rows, "(67)").left);
    println!("r of (67): printed constants {r_printed:.6}, recomputed {r_tight:.6}");
    assert!(r_tight > 10.0 * r_printed);
    assert!(rounds_to(r_printed, "0.0116") && rounds_to(r_tight, "2.10"), "{r_printed} {r_tight}");
}

#[test]
fn condition_54_fails_for_large_ideal_weights() {
    // (54) is a real restriction: with ‖W‖_F = 0.34 the printed form (λmax{α} = 45)
    // still holds while the derived one (λmin{α} = 40) fails.
    let rows = evaluate(&Config { ideal_weight_norm: 0.34, ..paper_conditions() });
    assert!(find(&rows, "(54) as printed").holds);
    assert!(!find(&rows, "(54) derived: λmin").holds);
    assert!(!find(&rows, "(54) derived: √").holds);
}

/// The sampled constants any robot gets agree with the rig's swept and refined ones:
/// the same λ's to 1 % and kC1 from below (a lower bound) within 2 %.
#[test]
fn sampled_constants_agree_with_the_rigs_swept_ones() {
    use fjr_verification::constants::sampled_constants;
    use fjr_verification::rig::{beta, trajectory, Rig, JOINT_LIMIT, RUN_END};
    let swept = rig_constants();
    let ranges = [(-JOINT_LIMIT, JOINT_LIMIT); 2];
    let sampled = sampled_constants::<Rig, 2, 5>(&beta(), &ranges, &trajectory(), RUN_END, 256);
    let c = sampled.constants;
    println!("sampled {c:?}, Frobenius {:.6}; swept {swept:?}", sampled.frobenius);
    assert!((c.mass_min / swept.mass_min - 1.0).abs() < 0.01, "λmin {} vs {}", c.mass_min, swept.mass_min);
    assert!((c.mass_max / swept.mass_max - 1.0).abs() < 0.01, "λmax {} vs {}", c.mass_max, swept.mass_max);
    assert!(c.kc1 <= swept.kc1 * (1.0 + 1e-9) && c.kc1 > 0.98 * swept.kc1, "kC1 {} vs {}", c.kc1, swept.kc1);
    assert!(sampled.frobenius >= c.kc1, "the Frobenius bound holds at the samples");
    assert_eq!(c.speed, swept.speed, "the same reference, the same sweep");
    assert_eq!(sampled.samples, 256);
}
