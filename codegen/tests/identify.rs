//! Base parameters from stacked regressor samples: the greedy choice follows the
//! preference, and the dependent columns are absorbed with the right coefficients.

use faer::Mat;
use fjr_codegen::identify::base_parameters;

/// Columns (4 samples each): c0 = x, c1 = 2x, c2 = y, c3 = x + y, c4 = 0.
fn samples() -> Mat<f64> {
    let x = [1.0, -0.5, 0.25, 2.0];
    let y = [0.3, 1.0, -1.5, 0.7];
    Mat::from_fn(4, 5, |i, c| match c {
        0 => x[i],
        1 => 2.0 * x[i],
        2 => y[i],
        3 => x[i] + y[i],
        _ => 0.0,
    })
}

fn names() -> Vec<String> {
    (0..5).map(|c| format!("p{c}")).collect()
}

fn close(definition: &[(usize, f64)], expected: &[(usize, f64)]) -> bool {
    let mut got = definition.to_vec();
    got.sort_by_key(|&(c, _)| c);
    got.len() == expected.len() && got.iter().zip(expected).all(|(a, b)| a.0 == b.0 && (a.1 - b.1).abs() < 1e-12)
}

#[test]
fn the_earliest_independent_columns_in_the_preferred_order_are_the_base() {
    let base = base_parameters(&samples(), &names(), &[1, 0, 2, 3, 4]);
    assert_eq!(base.names, ["p1", "p2"]);
    // Y π = Y1 (π1 + ½ π0 + ½ π3) + Y2 (π2 + π3): c0 = ½ c1, c3 = ½ c1 + c2, c4 = 0.
    assert!(close(&base.definitions[0], &[(0, 0.5), (1, 1.0), (3, 0.5)]), "{:?}", base.definitions[0]);
    assert!(close(&base.definitions[1], &[(2, 1.0), (3, 1.0)]), "{:?}", base.definitions[1]);
    assert_eq!(base.regressor_columns, vec![vec![(1, 1.0)], vec![(2, 1.0)]]);

    let other = base_parameters(&samples(), &names(), &[3, 2, 1, 0, 4]);
    assert_eq!(other.names, ["p2", "p3"], "the preference decides which columns stand for the span");
    // c0 = c3 − c2 and c1 = 2 c3 − 2 c2.
    assert!(close(&other.definitions[0], &[(0, -1.0), (1, -2.0), (2, 1.0)]), "{:?}", other.definitions[0]);
    assert!(close(&other.definitions[1], &[(0, 1.0), (1, 2.0), (3, 1.0)]), "{:?}", other.definitions[1]);
}

#[test]
#[should_panic(expected = "every column once")]
fn a_preference_missing_a_column_is_refused() {
    base_parameters(&samples(), &names(), &[0, 1, 2, 3]);
}

/// A definition is printed with a coefficient per term, the round-off of products of
/// offsets trimmed to 12 significant digits, and a unit coefficient left out.
#[test]
fn definitions_print_without_round_off() {
    let base = fjr_codegen::identify::BaseParameters {
        names: vec!["p0".into()],
        definitions: vec![vec![(0, 1.0), (1, 0.42499999999999993), (2, -1.0), (3, 0.0002608224999999999), (4, 1.25e-7)]],
        regressor_columns: vec![vec![(0, 1.0)]],
    };
    assert_eq!(base.definition_text(0, &names()), "p0 + 0.425·p1 + -1·p2 + 0.0002608225·p3 + 0.000000125·p4");
}
