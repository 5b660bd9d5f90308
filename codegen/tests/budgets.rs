//! The generated code stays within its committed budgets (`codegen/budgets.toml`):
//! operations per emitted function and lines per module for every shipped robot, and
//! no emitted function keeps more than [`MAX_TEMPORARIES`] temporaries (read from the
//! checked-in files, so a module whose stack cost would break the no_std promise
//! fails here even before it is regenerated).

use std::collections::BTreeMap;
use std::path::Path;

/// The most `f64` temporaries one emitted function may keep (32 KiB of stack).
const MAX_TEMPORARIES: usize = 4096;

/// One robot's budget.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Budget {
    /// Most lines the module may have.
    lines: usize,
    /// Most operations per emitted function, by trait method name.
    operations: BTreeMap<String, usize>,
}

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn budgets() -> BTreeMap<String, Budget> {
    let path = root().join("codegen/budgets.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_robot_is_within_its_budget() {
    let budgets = budgets();
    let (_, modules) = fjr_codegen::project::generate_all(root(), |_, _| {}).expect("generation succeeds");
    let mut over = Vec::new();
    for module in &modules {
        let Some(budget) = budgets.get(&module.module) else {
            over.push(format!("{}: no budget in codegen/budgets.toml", module.module));
            continue;
        };
        if module.lines() > budget.lines {
            over.push(format!("{}: {} lines > {}", module.module, module.lines(), budget.lines));
        }
        for f in &module.functions {
            match budget.operations.get(f.name) {
                None => over.push(format!("{}::{}: no operation budget", module.module, f.name)),
                Some(&most) if f.operations.total() > most => {
                    over.push(format!("{}::{}: {} operations > {most}", module.module, f.name, f.operations.total()));
                }
                Some(_) => {}
            }
        }
        for name in budget.operations.keys() {
            if !module.functions.iter().any(|f| f.name == name) {
                over.push(format!("{}: budget for {name}, which is not emitted", module.module));
            }
        }
    }
    for name in budgets.keys() {
        if !modules.iter().any(|m| &m.module == name) {
            over.push(format!("budget for {name}, which is not a shipped robot"));
        }
    }
    assert!(over.is_empty(), "over budget:\n{}", over.join("\n"));
}

/// The length of every temporary array `let mut t = [0.0f64; N];` in `source`.
fn temporary_arrays(source: &str) -> Vec<usize> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("let mut t = [0.0f64; "))
        .map(|rest| rest.trim_end_matches("];").parse().expect("a literal length"))
        .collect()
}

#[test]
fn no_checked_in_function_keeps_more_than_4096_temporaries() {
    let dir = root().join(fjr_codegen::project::GENERATED_DIR);
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).expect("the generated directory lists") {
        let path = entry.expect("entry").path();
        let source = std::fs::read_to_string(&path).expect("readable");
        files += 1;
        for length in temporary_arrays(&source) {
            assert!(length <= MAX_TEMPORARIES, "{}: a function keeps {length} temporaries", path.display());
        }
    }
    assert!(files > 1, "no generated modules found in {}", dir.display());
    assert_eq!(temporary_arrays("        let mut t = [0.0f64; 5000];\n"), vec![5000], "the reader sees an array");
}
