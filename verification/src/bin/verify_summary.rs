//! `verify_summary [--quick]`: every claim of `fjr_verification::summary` with the full
//! budget (the quick one with `--quick`), printed as Markdown — the claims table and
//! the constants of Sec. 5.1 beside the paper's. Exits non-zero if an outcome differs
//! from the expected one.

use std::time::Instant;

use fjr_verification::summary::{all, constants_markdown, markdown, Budget};

fn main() {
    let budget = if std::env::args().any(|a| a == "--quick") { Budget::Quick } else { Budget::Full };
    let start = Instant::now();
    let outcomes = all(budget);
    println!("## Claims ({budget:?} budget)\n\n{}", markdown(&outcomes));
    println!("## Constants of Sec. 5.1\n\n{}", constants_markdown());
    println!("({} claims in {:.1} s)", outcomes.len(), start.elapsed().as_secs_f64());
    let unexpected: Vec<&str> = outcomes.iter().filter(|o| !o.as_expected()).map(|o| o.claim.as_str()).collect();
    if !unexpected.is_empty() {
        eprintln!("unexpected outcomes: {unexpected:?}");
        std::process::exit(1);
    }
}
