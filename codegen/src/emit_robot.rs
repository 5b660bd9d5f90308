//! Emission of one robot's module: the derived dynamics as allocation-free `no_std`
//! Rust implementing `fjr_robots::RigidDynamics` and `fjr_robots::ScaledRegressor`.

use fjr_description::Joint;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derive::Dynamics;
use crate::expr::emit::{self, Naming};
use crate::expr::{Expr, Family, Graph, Node, OpCount, Var};

/// How the arguments of one generated function are spelled.
struct Arguments {
    /// Per derivative order of q: the array holding it (e.g. `q`, `qd`, `jq[2]`).
    q: Vec<TokenStream>,
    /// Per derivative order of v.
    v: Vec<TokenStream>,
    /// Per derivative order of a.
    a: Vec<TokenStream>,
}

impl Arguments {
    fn plain() -> Self {
        Arguments {
            q: vec![quote!(q), quote!(qd), quote!(qdd)],
            v: vec![quote!(v)],
            a: vec![quote!(a)],
        }
    }

    fn jets() -> Self {
        Arguments {
            q: vec![quote!(jq[0]), quote!(jq[1]), quote!(jq[2]), quote!(jq[3])],
            v: vec![quote!(jv[0]), quote!(jv[1]), quote!(jv[2])],
            a: vec![quote!(ja[0]), quote!(ja[1]), quote!(ja[2])],
        }
    }
}

impl Naming for Arguments {
    fn var(&self, v: Var) -> TokenStream {
        match v {
            Var::Signal { family, order, index } => {
                let arrays = match family {
                    Family::Q => &self.q,
                    Family::V => &self.v,
                    Family::A => &self.a,
                };
                let array = arrays
                    .get(usize::from(order))
                    .unwrap_or_else(|| panic!("internal: {v} is not an argument here"));
                let i = Literal::usize_unsuffixed(usize::from(index));
                quote!(#array[#i])
            }
            Var::Param(b) => {
                let b = Literal::usize_unsuffixed(b as usize);
                quote!(beta[#b])
            }
        }
    }
}

/// One value a generated function stores: the places it goes to and its expression.
struct Store {
    places: Vec<TokenStream>,
    value: Expr,
}

/// What one emitted function costs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FunctionStats {
    /// The trait method's name.
    pub name: &'static str,
    /// Operations of its straight-line program.
    pub operations: OpCount,
    /// Length of its temporary array (slots live at once, 8 bytes each on the stack).
    pub temporaries: u32,
}

/// A function body computing `stores` (zeros are skipped: outputs start at zero),
/// with sin/cos of the joints it needs computed once up front, and its cost.
fn body(graph: &Graph, stores: &[Store], names: &Arguments, name: &'static str) -> (TokenStream, FunctionStats) {
    let live: Vec<&Store> = stores
        .iter()
        .filter(|s| graph.as_const(s.value) != Some(0.0))
        .collect();
    let outputs: Vec<Expr> = live.iter().map(|s| s.value).collect();
    let program = graph.schedule(&outputs);
    let operations = program.operation_count();
    // sin θ_i and cos θ_i of every joint angle used, all from one call of the robots
    // crate's `trig::sincos`, which computes them side by side (SIMD lanes).
    // θ_i is q_i, or k·q_c + o for a joint that mimics coordinate c.
    let mut joints: Vec<u16> = graph
        .reachable(&outputs)
        .into_iter()
        .filter_map(|e| match graph.node(e) {
            Node::Sin(i) | Node::Cos(i) => Some(i),
            _ => None,
        })
        .collect();
    joints.sort_unstable();
    joints.dedup();
    let angles = joints.iter().map(|&joint| {
        let angle = graph.angle(joint);
        let coordinate = names.var(Var::q(angle.coordinate));
        let (k, o) = (emit::constant(angle.multiplier), emit::constant(angle.offset));
        match (angle.multiplier, angle.offset) {
            (1.0, 0.0) => coordinate,
            (_, 0.0) => quote!(#k * #coordinate),
            _ => quote!(#k * #coordinate + #o),
        }
    });
    let (sines, cosines): (Vec<_>, Vec<_>) = joints.iter().map(|&j| (names.sin(j), names.cos(j))).unzip();
    let trig = if joints.is_empty() {
        quote!()
    } else {
        quote!(let ([#(#sines),*], [#(#cosines),*]) = crate::trig::sincos([#(#angles),*]);)
    };
    let (statements, values, temporaries) = emit::slotted(&program, names);
    let assignments = live.iter().zip(values).flat_map(|(store, value)| {
        store.places.iter().map(move |p| quote!(#p = #value;)).collect::<Vec<_>>()
    });
    let tokens = quote!(#trig #statements #(#assignments)*);
    (tokens, FunctionStats { name, operations, temporaries })
}

fn index2(i: usize, j: usize) -> TokenStream {
    let (i, j) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
    quote!((#i, #j))
}

/// Stores of a matrix into `target[(i, j)]`; symmetric matrices store the upper
/// triangle once into both places.
fn matrix_stores(target: &TokenStream, m: &[Vec<Expr>], symmetric: bool) -> Vec<Store> {
    let mut stores = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, &value) in row.iter().enumerate() {
            if symmetric && j < i {
                continue;
            }
            let ij = index2(i, j);
            let mut places = vec![quote!(#target[#ij])];
            if symmetric && i != j {
                let ji = index2(j, i);
                places.push(quote!(#target[#ji]));
            }
            stores.push(Store { places, value });
        }
    }
    stores
}

fn vector_stores(target: &TokenStream, v: &[Expr]) -> Vec<Store> {
    v.iter()
        .enumerate()
        .map(|(i, &value)| {
            let i = Literal::usize_unsuffixed(i);
            Store { places: vec![quote!(#target[#i])], value }
        })
        .collect()
}

fn map_matrix(m: &[Vec<Expr>], mut f: impl FnMut(&[Expr]) -> Vec<Expr>) -> Vec<Vec<Expr>> {
    m.iter().map(|row| f(row)).collect()
}

/// (value, first, second) time derivatives of a matrix of expressions.
fn jet(graph: &mut Graph, m: &[Vec<Expr>]) -> [Vec<Vec<Expr>>; 3] {
    let d1 = map_matrix(m, |row| graph.dt_many(row));
    let d2 = map_matrix(&d1, |row| graph.dt_many(row));
    [m.to_vec(), d1, d2]
}

/// Stores of a jet of a matrix into `value`, `d1`, `d2`.
fn jet_stores(jet: &[Vec<Vec<Expr>>; 3], symmetric: bool) -> Vec<Store> {
    [quote!(value), quote!(d1), quote!(d2)]
        .iter()
        .zip(jet)
        .flat_map(|(target, m)| matrix_stores(target, m, symmetric))
        .collect()
}

/// A Rust type name for a robot name: `quanser_2dof` → `Quanser2dof`.
pub fn type_name(robot: &str) -> String {
    let mut out = String::new();
    for word in robot.split(|c: char| !c.is_ascii_alphanumeric()).filter(|w| !w.is_empty()) {
        let mut chars = word.chars();
        if let Some(first) = chars.next() {
            out.push(first.to_ascii_uppercase());
            out.extend(chars);
        }
    }
    if out.chars().next().is_none_or(|c| c.is_ascii_digit()) {
        out.insert_str(0, "Robot");
    }
    out
}

/// A Rust module name for a robot name: `UR5e-arm` → `ur5e_arm`.
pub fn module_name(robot: &str) -> String {
    let mut out: String = robot
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' })
        .collect();
    if out.chars().next().is_none_or(|c| c.is_ascii_digit()) {
        out.insert_str(0, "robot_");
    }
    out
}

/// A coordinate's `JointData` literal: its limits and flexible-joint data.
fn joint_data(joint: &Joint) -> TokenStream {
    let optional = |x: Option<f64>| match x {
        Some(x) => {
            let x = emit::constant(x);
            quote!(Some(#x))
        }
        None => quote!(None),
    };
    let limits = match joint.limits {
        Some(l) => {
            let (lower, upper) = (emit::constant(l.lower), emit::constant(l.upper));
            let (velocity, effort) = (optional(l.velocity), optional(l.effort));
            quote!(Some(JointLimits { lower: #lower, upper: #upper, velocity: #velocity, effort: #effort }))
        }
        None => quote!(None),
    };
    let flexible = match joint.flexible {
        Some(f) => {
            let [k, j, fvm, gear, link] =
                [f.stiffness, f.rotor_inertia, f.rotor_friction, f.gear_ratio, f.link_encoder_ratio].map(emit::constant);
            let counts = Literal::u32_unsuffixed(f.encoder_counts_per_rev);
            quote!(Some(FlexibleJoint {
                stiffness: #k,
                rotor_inertia: #j,
                rotor_friction: #fvm,
                gear_ratio: #gear,
                link_encoder_ratio: #link,
                encoder_counts_per_rev: #counts,
            }))
        }
        None => quote!(None),
    };
    quote!(JointData { limits: #limits, flexible: #flexible })
}

/// What the emitted module needs to know beyond the derived dynamics.
pub struct ModuleInfo<'a> {
    /// Robot name.
    pub robot: &'a str,
    /// The joints that are coordinates (not mimic joints), in tree order.
    pub coordinates: Vec<&'a Joint>,
    /// The text of the configuration the description names, if any.
    pub default_configuration: Option<&'a str>,
    /// Names of the full parameter vector (10 per link, then friction), for docs.
    pub full_parameter_names: &'a [String],
    /// The description the module was generated from, relative to the workspace.
    pub description: &'a str,
}

/// The emitted module's source tokens and the cost of each function in it.
pub fn robot_module(info: &ModuleInfo<'_>, dynamics: &mut Dynamics) -> (TokenStream, Vec<FunctionStats>) {
    let n = dynamics.dof;
    let p = dynamics.base.len();
    let s = dynamics.scaled_layout.len();
    let ty = format_ident!("{}", type_name(info.robot));
    let (n_lit, p_lit, s_lit) = (
        Literal::usize_unsuffixed(n),
        Literal::usize_unsuffixed(p),
        Literal::usize_unsuffixed(s),
    );
    let plain = Arguments::plain();
    let jets = Arguments::jets();

    // Only the jets a controller or the plant calls are emitted (Ṁ, M̈ and Ẏ, Ÿ);
    // Φ's are the rows of Y's.
    let mass_jet = jet(&mut dynamics.graph, &dynamics.mass.clone());
    let regressor_jet = jet(&mut dynamics.graph, &dynamics.regressor.clone());
    let bias: Vec<Expr> = (0..n)
        .map(|i| {
            let terms = [dynamics.coriolis_torque[i], dynamics.gravity[i], dynamics.friction[i]];
            dynamics.graph.sum(terms)
        })
        .collect();
    let g = &dynamics.graph;
    let out = quote!(out);

    let mut stats = Vec::new();
    let mut emit = |name: &'static str, stores: Vec<Store>, names: &Arguments| {
        let (tokens, cost) = body(g, &stores, names, name);
        stats.push(cost);
        tokens
    };
    let mass = emit("mass_matrix", matrix_stores(&out, &dynamics.mass, true), &plain);
    let coriolis = emit("coriolis_matrix", matrix_stores(&out, &dynamics.coriolis, false), &plain);
    let gravity = emit("gravity", vector_stores(&out, &dynamics.gravity), &plain);
    let inverse_dynamics = emit("inverse_dynamics", vector_stores(&out, &dynamics.inverse_dynamics), &plain);
    let coriolis_torque = emit("coriolis_torque", vector_stores(&out, &dynamics.coriolis_torque), &plain);
    let friction = emit("friction", vector_stores(&out, &dynamics.friction), &plain);
    let mut mass_and_bias_stores = matrix_stores(&quote!(mass), &dynamics.mass, true);
    mass_and_bias_stores.extend(vector_stores(&quote!(bias), &bias));
    let mass_and_bias = emit("mass_matrix_and_bias", mass_and_bias_stores, &plain);
    let regressor = emit("regressor", matrix_stores(&out, &dynamics.regressor, false), &plain);
    let mass_jet = emit("mass_matrix_jet", jet_stores(&mass_jet, true), &jets);
    let regressor_jet = emit("regressor_jet", jet_stores(&regressor_jet, false), &jets);
    let total = stats.iter().map(|f| f.operations.total()).sum::<usize>();

    let robot = info.robot;
    let joint_names = info.coordinates.iter().map(|j| j.name.as_str());
    let joint_data = info.coordinates.iter().map(|j| joint_data(j));
    let default_configuration = match info.default_configuration {
        Some(text) => quote!(Some(#text)),
        None => quote!(None),
    };
    let imports = {
        let with_limits = info.coordinates.iter().any(|j| j.limits.is_some());
        let with_flexible = info.coordinates.iter().any(|j| j.flexible.is_some());
        let mut names = vec!["Jet", "JointData", "JointMatrix", "JointVector", "ParameterVector"];
        names.extend(with_flexible.then_some("FlexibleJoint"));
        names.extend(with_limits.then_some("JointLimits"));
        names.extend(["RigidDynamics", "ScaledRegressor"]);
        names.sort_unstable();
        names.into_iter().map(|name| format_ident!("{name}"))
    };
    let base_names = &dynamics.base.names;
    let nominal = dynamics.nominal.iter().map(|&x| emit::constant(x));
    let layout = dynamics.scaled_layout.iter().map(|&(b, row)| {
        let (b, row) = (Literal::usize_unsuffixed(b), Literal::usize_unsuffixed(row));
        quote!((#b, #row))
    });
    let header = [
        format!("Generated by `cargo xtask codegen` from `{}`: do not edit.", info.description),
        "Regenerate with `cargo xtask codegen`; `cargo xtask codegen --check` fails when this file is stale.".to_string(),
        String::new(),
        format!("Rigid link dynamics of `{robot}`: n = {n} joints, P = {p} base parameters, S = {s} columns of Φ; {total} emitted operations."),
    ];
    let struct_doc: Vec<String> = std::iter::once(format!("The `{robot}` robot. Base parameters β:"))
        .chain(std::iter::once(String::new()))
        .chain(base_names.iter().enumerate().map(|(b, name)| {
            format!("- β{b} `{name}` = {}", dynamics.base.definition_text(b, info.full_parameter_names))
        }))
        .collect();
    let tokens = quote! {
        #(#![doc = #header])*
        #![allow(unused_variables, unused_mut, clippy::all, clippy::pedantic)]

        use crate::traits::{#(#imports),*};
        use nalgebra::SMatrix;

        #(#[doc = #struct_doc])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct #ty;

        impl RigidDynamics<#n_lit, #p_lit> for #ty {
            const NAME: &'static str = #robot;
            const JOINT_NAMES: [&'static str; #n_lit] = [#(#joint_names),*];
            const BASE_PARAMETER_NAMES: [&'static str; #p_lit] = [#(#base_names),*];
            const JOINTS: [JointData; #n_lit] = [#(#joint_data),*];
            const DEFAULT_CONFIGURATION: Option<&'static str> = #default_configuration;

            fn nominal_base_parameters() -> ParameterVector<#p_lit> {
                ParameterVector::from_column_slice(&[#(#nominal),*])
            }

            fn mass_matrix(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>) -> JointMatrix<#n_lit> {
                let mut out = JointMatrix::zeros();
                #mass
                out
            }

            fn coriolis_matrix(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>, qd: &JointVector<#n_lit>) -> JointMatrix<#n_lit> {
                let mut out = JointMatrix::zeros();
                #coriolis
                out
            }

            fn gravity(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>) -> JointVector<#n_lit> {
                let mut out = JointVector::zeros();
                #gravity
                out
            }

            fn inverse_dynamics(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>, qd: &JointVector<#n_lit>, qdd: &JointVector<#n_lit>) -> JointVector<#n_lit> {
                let mut out = JointVector::zeros();
                #inverse_dynamics
                out
            }

            fn coriolis_torque(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>, qd: &JointVector<#n_lit>) -> JointVector<#n_lit> {
                let mut out = JointVector::zeros();
                #coriolis_torque
                out
            }

            fn friction(beta: &ParameterVector<#p_lit>, qd: &JointVector<#n_lit>) -> JointVector<#n_lit> {
                let mut out = JointVector::zeros();
                #friction
                out
            }

            fn mass_matrix_and_bias(beta: &ParameterVector<#p_lit>, q: &JointVector<#n_lit>, qd: &JointVector<#n_lit>) -> (JointMatrix<#n_lit>, JointVector<#n_lit>) {
                let (mut mass, mut bias) = (JointMatrix::zeros(), JointVector::zeros());
                #mass_and_bias
                (mass, bias)
            }

            fn regressor(q: &JointVector<#n_lit>, qd: &JointVector<#n_lit>, v: &JointVector<#n_lit>, a: &JointVector<#n_lit>) -> SMatrix<f64, #n_lit, #p_lit> {
                let mut out = SMatrix::zeros();
                #regressor
                out
            }

            fn mass_matrix_jet(beta: &ParameterVector<#p_lit>, jq: &Jet<JointVector<#n_lit>, 4>) -> Jet<JointMatrix<#n_lit>, 3> {
                let (mut value, mut d1, mut d2) = (JointMatrix::zeros(), JointMatrix::zeros(), JointMatrix::zeros());
                #mass_jet
                Jet([value, d1, d2])
            }

            fn regressor_jet(jq: &Jet<JointVector<#n_lit>, 4>, jv: &Jet<JointVector<#n_lit>, 3>, ja: &Jet<JointVector<#n_lit>, 3>) -> Jet<SMatrix<f64, #n_lit, #p_lit>, 3> {
                let (mut value, mut d1, mut d2) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
                #regressor_jet
                Jet([value, d1, d2])
            }
        }

        impl ScaledRegressor<#n_lit, #p_lit, #s_lit> for #ty {
            const THETA_LAYOUT: [(usize, usize); #s_lit] = [#(#layout),*];
        }
    };
    (tokens, stats)
}
