//! `cargo xtask codegen`: robot descriptions → `crates/robots/src/generated/`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use fjr_codegen::project::GENERATED_DIR;
use clap::Args;

/// Arguments of `cargo xtask codegen`.
#[derive(Args)]
pub struct CodegenArgs {
    /// Compare with the checked-in files instead of writing; fail naming stale files.
    #[arg(long)]
    check: bool,
    /// Generate only this description (default: every `robots/*.toml`).
    #[arg(long)]
    robot: Option<PathBuf>,
    /// With `--robot`: write the module to this file, or into this directory as
    /// `<module>.rs`, instead of `crates/robots/src/generated/`.
    #[arg(long, requires = "robot")]
    out: Option<PathBuf>,
}

/// The workspace root (the parent of this crate's directory).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

/// Runs `cargo xtask codegen`.
pub fn run(args: &CodegenArgs) -> Result<()> {
    let root = workspace_root();
    if let Some(robot) = &args.robot {
        let started = Instant::now();
        let module = fjr_codegen::project::generate_file(&root, robot)
            .with_context(|| format!("generating {}", robot.display()))?;
        print_stats(&module, started.elapsed());
        let out = match &args.out {
            Some(out) if out.is_dir() => out.join(format!("{}.rs", module.module)),
            Some(out) => out.clone(),
            None => root.join(GENERATED_DIR).join(format!("{}.rs", module.module)),
        };
        return ensure_file_contents(&out, &module.source, args.check);
    }
    let (files, modules) = fjr_codegen::project::generate_all(&root, print_stats)?;
    if !args.check {
        add_missing_budgets(&root, &modules)?;
    }
    let stale: Vec<String> = files
        .iter()
        .filter(|f| ensure_file_contents(&f.path, &f.contents, args.check).is_err())
        .map(|f| f.path.display().to_string())
        .collect();
    if !stale.is_empty() {
        bail!(
            "generated code is stale: {}\nrun `cargo xtask codegen` to regenerate it",
            stale.join(", ")
        );
    }
    Ok(())
}

/// Appends a first budget (2 % above today) for every robot `codegen/budgets.toml`
/// does not list yet, so that adding a robot is one command.
fn add_missing_budgets(root: &Path, modules: &[fjr_codegen::project::GeneratedModule]) -> Result<()> {
    let path = root.join(fjr_codegen::project::BUDGETS);
    let mut text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut missing = Vec::new();
    for module in modules {
        let listed = fjr_codegen::project::has_budget(&text, &module.module).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if !listed {
            missing.push(module);
        }
    }
    if missing.is_empty() {
        return Ok(());
    }
    for module in missing {
        text.push('\n');
        text.push_str(&fjr_codegen::project::budget_entry(module));
        eprintln!("added a budget for {} to {}", module.module, path.display());
    }
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

/// One line per robot (time, operations, lines), then one per emitted function
/// (operations and the length of its temporary array).
fn print_stats(module: &fjr_codegen::project::GeneratedModule, elapsed: std::time::Duration) {
    eprintln!(
        "{:<16} {:>6.2} s  {:>7} operations  {:>6} lines  (n = {}, P = {}, Φ columns = {})",
        module.module,
        elapsed.as_secs_f64(),
        module.operation_count(),
        module.lines(),
        module.dof,
        module.base_parameters,
        module.scaled_columns,
    );
    for f in &module.functions {
        eprintln!("    {:<22} {:>7} operations  {:>5} temporaries", f.name, f.operations.total(), f.temporaries);
    }
}

/// Writes `contents` to `path` unless it is already there; in check mode, fails instead
/// of writing (the rust-analyzer `ensure_file_contents` pattern).
fn ensure_file_contents(path: &Path, contents: &str, check: bool) -> Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == contents) {
        return Ok(());
    }
    if check {
        eprintln!("stale: {}", path.display());
        bail!("{} is stale", path.display());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, contents).with_context(|| format!("writing {}", path.display()))?;
    eprintln!("updated {}", path.display());
    Ok(())
}
