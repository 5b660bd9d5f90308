//! The workspace's architecture invariants (`docs/architecture.md`), read off the
//! sources and manifests: a change that breaks one turns this red.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every workspace member's package name and directory.
fn members() -> BTreeMap<String, PathBuf> {
    let manifest: toml::Table = std::fs::read_to_string(root().join("Cargo.toml")).unwrap().parse().unwrap();
    let dirs = manifest["workspace"]["members"].as_array().unwrap();
    dirs.iter()
        .map(|d| {
            let dir = root().join(d.as_str().unwrap());
            let package: toml::Table = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap().parse().unwrap();
            (package["package"]["name"].as_str().unwrap().to_string(), dir)
        })
        .collect()
}

/// The workspace crates `package` depends on (normal dependencies, any target).
fn dependencies(dir: &Path) -> Vec<String> {
    let manifest: toml::Table = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap().parse().unwrap();
    let mut tables: Vec<&toml::Table> = manifest.get("dependencies").and_then(toml::Value::as_table).into_iter().collect();
    if let Some(targets) = manifest.get("target").and_then(toml::Value::as_table) {
        tables.extend(targets.values().filter_map(|t| t.get("dependencies").and_then(toml::Value::as_table)));
    }
    tables.into_iter().flat_map(|t| t.keys().cloned()).filter(|name| name.starts_with("fjr")).collect()
}

/// The non-test code of every `.rs` file under `dir/src`: each file up to its first
/// `#[cfg(test)]` (test modules close the files here), without comment lines;
/// generated modules excluded.
fn sources(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.join("src")];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if !path.ends_with("generated") {
                    stack.push(path);
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                let before_tests = text.split("#[cfg(test)]").next().unwrap_or_default();
                let code: Vec<&str> = before_tests.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
                out.push((path, code.join("\n")));
            }
        }
    }
    out
}

#[test]
fn no_crate_but_the_cli_and_the_verification_suite_names_a_robot() {
    let robots: Vec<String> = fjr_robots::generated::ROBOTS.iter().map(|r| fjr_codegen::emit_robot::type_name(r)).collect();
    assert!(robots.contains(&"Quanser2dof".to_string()), "{robots:?}");
    let mut found = Vec::new();
    for (package, dir) in members() {
        if package == "fjr" || package == "fjr-verification" {
            continue;
        }
        for (path, code) in sources(&dir) {
            for robot in &robots {
                let named = code.match_indices(robot.as_str()).any(|(i, _)| {
                    let before = code[..i].chars().next_back().is_none_or(|c| !c.is_alphanumeric() && c != '_');
                    let after = code[i + robot.len()..].chars().next().is_none_or(|c| !c.is_alphanumeric() && c != '_');
                    before && after
                });
                if named {
                    found.push(format!("{} names {robot}", path.display()));
                }
            }
        }
    }
    assert!(found.is_empty(), "robots named outside the CLI and the verification suite:\n{}", found.join("\n"));
}

#[test]
fn the_layers_depend_downward_only() {
    let members = members();
    let deps = |package: &str| dependencies(&members[package]);
    let forbidden = [
        ("fjr-robots", &["fjr-controller", "fjr-plant", "fjr-hw", "fjr-experiment", "fjr"][..]),
        ("fjr-controller", &["fjr-plant", "fjr-hw", "fjr-experiment", "fjr"][..]),
        ("fjr-plant", &["fjr-controller", "fjr-hw", "fjr-experiment", "fjr"][..]),
        ("fjr-hw", &["fjr-robots", "fjr-core", "fjr-controller", "fjr-plant", "fjr-experiment", "fjr"][..]),
        ("fjr-experiment", &["fjr", "fjr-codegen", "fjr-description", "fjr-numeric"][..]),
        ("fjr-conditions", &["fjr-plant", "fjr-hw", "fjr-experiment", "fjr-verification", "fjr"][..]),
        // The command line runs the product's code, not the verification suite.
        ("fjr", &["fjr-verification"][..]),
    ];
    for (package, not) in forbidden {
        let have = deps(package);
        for n in not {
            assert!(!have.iter().any(|d| d == n), "{package} depends on {n}");
        }
    }
    // The vocabulary every layer speaks sits on none of them.
    assert_eq!(deps("fjr-core"), Vec::<String>::new(), "fjr-core depends on no workspace crate");
    let on_experiment: Vec<&String> = members.keys().filter(|p| deps(p).iter().any(|d| d == "fjr-experiment")).collect();
    assert_eq!(on_experiment, [&"fjr".to_string()], "only the CLI sits on the experiment library");
}

#[test]
fn nothing_the_fjr_binary_runs_finds_files_through_the_source_tree() {
    let members = members();
    for package in ["fjr", "fjr-experiment", "fjr-core", "fjr-controller", "fjr-plant", "fjr-robots", "fjr-hw"] {
        for (path, code) in sources(&members[package]) {
            assert!(!code.contains("CARGO_MANIFEST_DIR"), "{}: reads files through the source tree", path.display());
        }
    }
}
