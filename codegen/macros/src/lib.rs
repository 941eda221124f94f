//! `robot!("path/to/robot.urdf")`: the kernels `aerovdc-codegen` generates for a URDF, expanded
//! in place (inside a `mod` of the caller's), exactly as the build API writes them
//! (`aerovdc_codegen::build`), with the file tracked for rebuilds.
//!
//! ```ignore
//! pub mod my_robot {
//!     aerovdc_macros::robot!("urdf/my_robot.urdf");
//! }
//! let mut tau = [0.0; my_robot::N_DOF];
//! my_robot::inverse_dynamics(&euler, &q, &v, &a, &mut tau);
//! ```
//!
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`; the generated code takes
//! its math from `aerovdc_math`, or from the path given after a comma:
//! `robot!("robot.urdf", math = crate::math)`.

use proc_macro::TokenStream;
use quote::quote;
use syn::parse::{Parse, ParseStream};
use syn::{LitStr, Path, Token};

struct Args {
    urdf: LitStr,
    math: Option<Path>,
}

impl Parse for Args {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let urdf: LitStr = input.parse()?;
        let mut math = None;
        if input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let key: syn::Ident = input.parse()?;
            if key != "math" {
                return Err(syn::Error::new(key.span(), "expected `math = path`"));
            }
            input.parse::<Token![=]>()?;
            math = Some(input.parse()?);
            input.parse::<Option<Token![,]>>()?;
        }
        Ok(Args { urdf, math })
    }
}

/// See the [crate documentation](crate).
#[proc_macro]
pub fn robot(input: TokenStream) -> TokenStream {
    let args = syn::parse_macro_input!(input as Args);
    match expand(&args) {
        Ok(tokens) => tokens.into(),
        Err(message) => syn::Error::new(args.urdf.span(), message)
            .to_compile_error()
            .into(),
    }
}

fn expand(args: &Args) -> Result<proc_macro2::TokenStream, String> {
    let root =
        std::env::var("CARGO_MANIFEST_DIR").map_err(|e| format!("CARGO_MANIFEST_DIR: {e}"))?;
    let path = std::path::Path::new(&root).join(args.urdf.value());
    let math = args.math.as_ref().map_or_else(
        || "aerovdc_math".to_string(),
        |p| quote!(#p).to_string().replace(' ', ""),
    );
    let (_, source) =
        aerovdc_codegen::build::compile_urdf(&path, &math).map_err(|e| e.to_string())?;
    let file: syn::File = syn::parse_str(&source).map_err(|e| format!("generated code: {e}"))?;
    let items = file.items;
    let tracked = path.display().to_string();
    Ok(quote! {
        // Rebuild when the URDF changes.
        const _: &str = include_str!(#tracked);
        #(#items)*
    })
}
