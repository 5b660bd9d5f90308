//! The checked-in generated code (modules, registry, the robots crate's features) is
//! what `cargo xtask codegen` would write now.

use std::path::Path;

#[test]
fn checked_in_generated_code_is_fresh() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let (files, _) = fjr_codegen::project::generate_all(&root, |_, _| {}).expect("generation succeeds");
    let stale: Vec<String> = fjr_codegen::project::stale(&files)
        .iter()
        .map(|f| f.path.display().to_string())
        .collect();
    assert!(stale.is_empty(), "stale generated code: {}; run `cargo xtask codegen`", stale.join(", "));
}
