//! The generator as the workspace runs it: descriptions in `robots/`, one module per
//! robot in `crates/robots/src/generated/`, the registry `generated/mod.rs`, and one
//! feature per robot in `crates/robots/Cargo.toml` — adding a description to `robots/`
//! and running `cargo xtask codegen` is all it takes to add a robot.

use std::path::{Path, PathBuf};

use quote::{format_ident, quote};

use crate::derive::{self, DeriveError};
use crate::emit_robot::{self, FunctionStats, ModuleInfo};

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The description could not be loaded.
    #[error(transparent)]
    Description(#[from] fjr_description::DescriptionError),
    /// The dynamics could not be derived.
    #[error(transparent)]
    Derive(#[from] DeriveError),
    /// The robots directory could not be listed.
    #[error("{path}: {source}")]
    Io {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The robots crate's manifest is not TOML or has no `[features]` table for the generator to write.
    #[error("{path}: {reason}")]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The emitted tokens did not parse (a generator bug).
    #[error("internal: emitted code for {robot} does not parse: {reason}")]
    Emit {
        /// Robot name.
        robot: String,
        /// The parse error.
        reason: String,
    },
}

/// One generated robot module.
#[derive(Debug, Clone)]
pub struct GeneratedModule {
    /// Module (and file stem) name.
    pub module: String,
    /// The robot type's name.
    pub type_name: String,
    /// Formatted source text.
    pub source: String,
    /// Number of joints n.
    pub dof: usize,
    /// Number of base parameters P.
    pub base_parameters: usize,
    /// Number of columns of Φ.
    pub scaled_columns: usize,
    /// The cost of each emitted function.
    pub functions: Vec<FunctionStats>,
}

impl GeneratedModule {
    /// Total emitted operations (adds, muls, negs) over every function.
    pub fn operation_count(&self) -> usize {
        self.functions.iter().map(|f| f.operations.total()).sum()
    }

    /// Lines of the module's source.
    pub fn lines(&self) -> usize {
        self.source.lines().count()
    }
}

/// Where generated modules live, relative to the workspace root.
pub const GENERATED_DIR: &str = "crates/robots/src/generated";
/// The robots crate's manifest, whose `[features]` the generator writes.
pub const ROBOTS_MANIFEST: &str = "crates/robots/Cargo.toml";

/// A file the generator owns: its path and the contents it must have.
#[derive(Debug, Clone)]
pub struct OwnedFile {
    /// Absolute path.
    pub path: PathBuf,
    /// Expected contents.
    pub contents: String,
}

/// Generates every robot of `root/robots` and the registry: the files as they must be
/// (with the modules, for their statistics).
pub fn generate_all(
    root: &Path,
    mut each: impl FnMut(&GeneratedModule, std::time::Duration),
) -> Result<(Vec<OwnedFile>, Vec<GeneratedModule>), GenerateError> {
    let dir = root.join(GENERATED_DIR);
    let mut files = Vec::new();
    let mut modules = Vec::new();
    for path in descriptions(&root.join("robots"))? {
        let started = std::time::Instant::now();
        let module = generate_file(root, &path)?;
        each(&module, started.elapsed());
        files.push(OwnedFile {
            path: dir.join(format!("{}.rs", module.module)),
            contents: module.source.clone(),
        });
        modules.push(module);
    }
    files.push(OwnedFile { path: dir.join("mod.rs"), contents: registry(&modules) });
    let manifest = root.join(ROBOTS_MANIFEST);
    let text = std::fs::read_to_string(&manifest).map_err(|source| GenerateError::Io { path: manifest.clone(), source })?;
    let contents = with_features(&text, &modules).map_err(|reason| GenerateError::Manifest { path: manifest.clone(), reason })?;
    files.push(OwnedFile { path: manifest, contents });
    Ok((files, modules))
}

/// The owned files whose contents on disk differ from what they must be.
pub fn stale(files: &[OwnedFile]) -> Vec<&OwnedFile> {
    files
        .iter()
        .filter(|f| std::fs::read_to_string(&f.path).map_or(true, |old| old != f.contents))
        .collect()
}

/// Every `*.toml` description in `dir`, sorted by name.
pub fn descriptions(dir: &Path) -> Result<Vec<PathBuf>, GenerateError> {
    let io = |source| GenerateError::Io { path: dir.to_path_buf(), source };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .map(|entry| entry.map(|e| e.path()).map_err(io))
        .collect::<Result<_, _>>()?;
    paths.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    paths.sort();
    Ok(paths)
}

/// Loads, derives and emits the module of the description at `path`; `root` is the
/// workspace root, used to name the description in the generated header.
pub fn generate_file(root: &Path, path: &Path) -> Result<GeneratedModule, GenerateError> {
    let model = fjr_description::load(path)?;
    let mut dynamics = derive::derive(&model)?;
    let shown = path.strip_prefix(root).unwrap_or(path).to_string_lossy().replace('\\', "/");
    let names = derive::full_parameter_names(&model);
    let info = ModuleInfo {
        robot: &model.name,
        coordinates: model.coordinate_joints().collect(),
        default_configuration: model.default_configuration.as_deref(),
        full_parameter_names: &names,
        description: &shown,
    };
    let (tokens, functions) = emit_robot::robot_module(&info, &mut dynamics);
    Ok(GeneratedModule {
        module: emit_robot::module_name(&model.name),
        type_name: emit_robot::type_name(&model.name),
        source: format_tokens(&model.name, tokens)?,
        dof: dynamics.dof,
        base_parameters: dynamics.base.len(),
        scaled_columns: dynamics.scaled_layout.len(),
        functions,
    })
}

fn format_tokens(robot: &str, tokens: proc_macro2::TokenStream) -> Result<String, GenerateError> {
    let file: syn::File = syn::parse2(tokens).map_err(|e| GenerateError::Emit {
        robot: robot.to_string(),
        reason: e.to_string(),
    })?;
    Ok(prettyplease::unparse(&file))
}

/// The registry `generated/mod.rs`: one module per robot, each behind the cargo
/// feature of its name (so a crate can build only the robots it needs), their types
/// re-exported, the list of enabled robots and `visit_robot` to run a
/// `fjr_robots::RobotVisitor` for one of them by name.
pub fn registry(modules: &[GeneratedModule]) -> String {
    let items = modules.iter().map(|m| {
        let (module, ty) = (format_ident!("{}", m.module), format_ident!("{}", m.type_name));
        let feature = m.module.as_str();
        let doc = format!("The `{}` robot (cargo feature `{feature}`).", m.module);
        quote! {
            #[doc = #doc]
            #[cfg(feature = #feature)]
            pub mod #module;
            #[cfg(feature = #feature)]
            pub use #module::#ty;
        }
    });
    let arms = modules.iter().map(|m| {
        let ty = format_ident!("{}", m.type_name);
        let name = m.module.as_str();
        let [n, p, s, x] = [m.dof, m.base_parameters, m.scaled_columns, 6 * m.dof + 1].map(proc_macro2::Literal::usize_unsuffixed);
        quote! {
            #[cfg(feature = #name)]
            #name => Some(visitor.visit::<#ty, #n, #p, #s, #x>()),
        }
    });
    let names = modules.iter().map(|m| m.module.as_str());
    let enabled = modules.iter().map(|m| {
        let name = m.module.as_str();
        quote!(#[cfg(feature = #name)] #name)
    });
    let tokens = quote! {
        //! Generated by `cargo xtask codegen`: do not edit.
        //! Regenerate with `cargo xtask codegen`; `cargo xtask codegen --check` fails when stale.
        #![doc = "The generated robots, each behind the cargo feature of its name."]

        use crate::RobotVisitor;

        #(#items)*

        /// The module names of every generated robot, enabled or not.
        pub const ROBOTS: &[&str] = &[#(#names),*];

        /// The module names of the robots this build has (their cargo features on), in
        /// the order of [`ROBOTS`].
        pub const ENABLED: &[&str] = &[#(#enabled),*];

        /// Runs `visitor` for the enabled robot named `name` (its module name); `None`
        /// when no enabled robot has that name.
        #[allow(unused_variables)]
        pub fn visit_robot<V: RobotVisitor>(name: &str, visitor: &mut V) -> Option<V::Output> {
            match name {
                #(#arms)*
                _ => None,
            }
        }
    };
    prettyplease::unparse(&syn::parse2(tokens).expect("the registry is valid Rust"))
}

/// Where the committed budgets of the generated code live (checked by
/// `codegen/tests/budgets.rs`), relative to the workspace root.
pub const BUDGETS: &str = "codegen/budgets.toml";

/// A first budget for a robot that has none: its module's lines and each function's
/// operations, 2 % above what was just emitted (rounded up).
pub fn budget_entry(module: &GeneratedModule) -> String {
    let margin = |x: usize| x + x.div_ceil(50);
    let mut text = format!("[{0}]\nlines = {1}\n\n[{0}.operations]\n", module.module, margin(module.lines()));
    for f in &module.functions {
        text.push_str(&format!("{} = {}\n", f.name, margin(f.operations.total())));
    }
    text
}

/// Whether `budgets` (the text of [`BUDGETS`]) has a table for `module`; `Err` when it
/// is not TOML.
pub fn has_budget(budgets: &str, module: &str) -> Result<bool, String> {
    let document: toml_edit::DocumentMut = budgets.parse().map_err(|e: toml_edit::TomlError| e.to_string())?;
    Ok(document.contains_table(module))
}

/// `manifest` with its `[features]` table replaced: one feature per generated robot
/// (so a crate can build only the robots it needs) and `all`, the default, enabling
/// every one. The rest of the manifest (comments included) is kept as it is.
pub fn with_features(manifest: &str, modules: &[GeneratedModule]) -> Result<String, String> {
    let mut document: toml_edit::DocumentMut = manifest.parse().map_err(|e: toml_edit::TomlError| e.to_string())?;
    let features = document
        .get_mut("features")
        .and_then(toml_edit::Item::as_table_mut)
        .ok_or("no `[features]` table (the generator writes one feature per robot there)")?;
    let names = |list: &[&str]| toml_edit::value(list.iter().copied().collect::<toml_edit::Array>());
    let all: Vec<&str> = modules.iter().map(|m| m.module.as_str()).collect();
    features.clear();
    features.insert("default", names(&["all"]));
    features.insert("all", names(&all));
    for m in modules {
        features.insert(&m.module, names(&[]));
    }
    Ok(document.to_string())
}
