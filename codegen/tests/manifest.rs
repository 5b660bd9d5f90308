//! The generator's edits of TOML files it shares with people: the robots crate's
//! `[features]` and the budgets' tables, read as TOML, never by matching lines.

use fjr_codegen::project::{has_budget, with_features, GeneratedModule};

fn module(name: &str) -> GeneratedModule {
    GeneratedModule {
        module: name.into(),
        type_name: String::new(),
        source: String::new(),
        dof: 1,
        base_parameters: 1,
        scaled_columns: 1,
        functions: Vec::new(),
    }
}

#[test]
fn features_are_rewritten_wherever_the_table_is_and_the_rest_is_kept() {
    let manifest = "[package]\nname = \"r\" # the crate\n\n# robots\n[features]\nold = []\n\n[lints]\nworkspace = true\n";
    let text = with_features(manifest, &[module("arm"), module("rig")]).unwrap();
    let table: toml_edit::DocumentMut = text.parse().unwrap();
    assert_eq!(table["features"]["default"].to_string().trim(), "[\"all\"]");
    assert_eq!(table["features"]["all"].to_string().trim(), "[\"arm\", \"rig\"]");
    assert!(table["features"].get("old").is_none(), "{text}");
    assert!(table["features"]["arm"].as_array().is_some_and(|a| a.is_empty()));
    assert!(text.contains("name = \"r\" # the crate") && text.contains("[lints]\nworkspace = true"), "{text}");
    let e = with_features("[package]\nname = \"r\"\n", &[]).unwrap_err();
    assert!(e.contains("no `[features]` table"), "{e}");
    assert!(with_features("[features\n", &[]).is_err());
}

#[test]
fn a_budget_is_a_table_not_a_line() {
    let budgets = "# [ur5] is listed below\n[ur5]\nlines = 1\n\n[ur5.operations]\nmass_matrix = 2\n";
    assert_eq!(has_budget(budgets, "ur5"), Ok(true));
    assert_eq!(has_budget(budgets, "operations"), Ok(false));
    assert_eq!(has_budget("lines = 1\n", "ur5"), Ok(false));
    assert!(has_budget("[ur5", "ur5").is_err());
}
