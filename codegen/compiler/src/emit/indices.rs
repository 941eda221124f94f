//! Named index constants of a generated robot module: `joint::NAME` (into the n + m joint
//! arrays, arm joints then rotors), `dof::NAME` (into 𝒱 = [V_B0; q̇_m; q̇_p] (3.10)),
//! `rotor::NAME` (0..m) and `body::NAME` (the order of (3.12): B0, B1..Bn, B(n+1), P1..Pm), so
//! that users index by name, not by counting.

use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashSet;

/// `name` as a SCREAMING_SNAKE_CASE Rust identifier: other characters become `_`, a leading
/// digit gets a `_` prefix, and a name already taken gets `_2`, `_3`, … appended.
fn constant_name(name: &str, taken: &mut HashSet<String>) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    if s == "_" {
        s.push('X');
    }
    let mut candidate = s.clone();
    let mut k = 2;
    while !taken.insert(candidate.clone()) {
        candidate = format!("{s}_{k}");
        k += 1;
    }
    candidate
}

/// `pub mod NAME { pub const A: usize = i; … }` with a doc line per constant.
fn index_module(module: &str, doc: &str, entries: &[(String, usize, String)]) -> TokenStream {
    let module = format_ident!("{module}");
    let mut taken = HashSet::new();
    let consts = entries.iter().map(|(name, index, what)| {
        let ident = format_ident!("{}", constant_name(name, &mut taken));
        let index = Literal::usize_unsuffixed(*index);
        let doc = format!("{what} `{name}`.");
        quote! {
            #[doc = #doc]
            pub const #ident: usize = #index;
        }
    });
    quote! {
        #[doc = #doc]
        pub mod #module {
            #(#consts)*
        }
    }
}

/// The `joint`, `dof`, `rotor` and `body` index modules and `N_BODIES` of `model`.
pub fn index_constants(model: &Model) -> TokenStream {
    let n = model.n_arm();
    let joints: Vec<(String, usize, String)> = model
        .joint_names()
        .enumerate()
        .map(|(i, name)| {
            let kind = if i < n { "Arm joint" } else { "Rotor joint" };
            (name.to_string(), i, kind.to_string())
        })
        .collect();
    let dofs: Vec<(String, usize, String)> = joints
        .iter()
        .map(|(name, i, _)| (name.clone(), 6 + i, "The rate of joint".to_string()))
        .collect();
    let rotors: Vec<(String, usize, String)> = model
        .rotors
        .iter()
        .enumerate()
        .map(|(i, r)| (r.joint.name.clone(), i, "Rotor driven by".to_string()))
        .collect();
    let mut bodies = vec![(model.base.link.clone(), 0, "B0, the base, link".to_string())];
    for (i, l) in model.arm.iter().enumerate() {
        bodies.push((l.body.link.clone(), i + 1, format!("B{}, link", i + 1)));
    }
    bodies.push((
        model.end_effector.link.clone(),
        n + 1,
        format!("B{}, the end-effector / held object, link", n + 1),
    ));
    for (i, r) in model.rotors.iter().enumerate() {
        bodies.push((
            r.body.link.clone(),
            n + 2 + i,
            format!("P{}, rotor link", i + 1),
        ));
    }
    let n_bodies = Literal::usize_unsuffixed(bodies.len());
    let joint = index_module(
        "joint",
        "Indices into the n + m joint arrays (arm joints, then rotor joints).",
        &joints,
    );
    let dof = index_module(
        "dof",
        "Indices of the joint rates in 𝒱 = [V_B0; q̇_m; q̇_p] (3.10) (0..6 are V_B0 = [v; ω]).",
        &dofs,
    );
    let rotor = index_module("rotor", "Rotor indices 0..m (P1..Pm).", &rotors);
    let body = index_module(
        "body",
        "Body indices in the order of (3.12): B0, B1..Bn, B(n+1), P1..Pm.",
        &bodies,
    );
    quote! {
        /// N_b = n + m + 2 bodies (§3.1.2).
        pub const N_BODIES: usize = #n_bodies;
        #joint
        #dof
        #rotor
        #body
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_names_are_identifiers_and_unique() {
        let mut taken = HashSet::new();
        assert_eq!(constant_name("arm_joint-1", &mut taken), "ARM_JOINT_1");
        assert_eq!(constant_name("arm.joint.1", &mut taken), "ARM_JOINT_1_2");
        assert_eq!(constant_name("3rd", &mut taken), "_3RD");
        assert_eq!(constant_name("", &mut taken), "_X");
        for name in ["ARM_JOINT_1", "ARM_JOINT_1_2", "_3RD", "_X"] {
            assert!(syn::parse_str::<syn::Ident>(name).is_ok(), "{name}");
        }
    }
}
