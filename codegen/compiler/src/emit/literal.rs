//! f64 constants as Rust tokens that read back to the very same bits.

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use std::str::FromStr;

/// The shortest decimal text that parses back to `v` exactly, always a valid float literal:
/// `2.0`, `0.1`, `1e-300`, `1.7976931348623157e308` (Rust's `{:?}` is shortest round-trip and
/// always has a `.` or an exponent). `v` must be finite and non-negative.
pub fn float_text(v: f64) -> String {
    debug_assert!(v.is_finite() && v >= 0.0);
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains('E') {
        s
    } else {
        s + ".0"
    }
}

/// A constant as an expression: a literal, `-` and a literal for negative values, or
/// `f64::INFINITY` / `f64::NEG_INFINITY` / `f64::NAN` (which [`super::check_kernel`] rejects in
/// a robot file).
pub fn float(v: f64) -> TokenStream {
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let lit = positive(v.abs());
    // −0.0 is never stored (sym::constant folds it to 0.0); keep its sign anyway.
    if v.is_sign_negative() {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

/// An unsuffixed literal token for a finite, non-negative value.
pub fn positive(v: f64) -> Literal {
    Literal::from_str(&float_text(v)).expect("a float literal")
}
