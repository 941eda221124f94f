//! The batched form of a kernel, `NAME_x4`: the kernel on 4 states per call, one per SIMD lane.
//!
//! Every input and output array of `NAME` becomes an array of `[f64; 4]` (element `i`, lane
//! `l` = element `i` of state `l`: structure of arrays), and every value of the body a value
//! of the lane type `L: math::Lanes` (`math::lanes`). The statements are those of `NAME` in
//! the same order (`super::function::statements` with `Form::X4`), each applied to the 4
//! lanes: `v12 = v10 * v11;` is one AVX2 `vmulpd` in the `avx2,fma` entry
//! (`L = math::Avx4`), two SSE2 `mulpd` in the baseline one (`L = math::PortableX4`). So each
//! lane performs the IEEE operations of `NAME` on its state, in its order, and returns its
//! result to the bit; the batched call costs the scalar kernel's operation count in 4-lane
//! instructions, for 4 states.
//!
//! `NAME_x4_body` is an `unsafe fn`: its lane type's constructors are (a `math::Avx4` needs
//! AVX2 and FMA), and only the two entries call it, the AVX2 one behind `dispatch::fma()`.

use super::function::{
    argument_names, doc_lines, doc_text, leaves_an_input_unread, statements, Form, Sections,
};
use crate::kernel::Kernel;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The name of a kernel's batched form.
pub fn batched_name(kernel: &Kernel) -> String {
    format!("{}_x4", kernel.name)
}

/// Whether the emitter writes `kernel`'s batched form: asked for, and straight-line.
pub fn has_batched_form(kernel: &Kernel) -> bool {
    kernel.batched && kernel.repeat == 1
}

/// The doc comment of `NAME_x4`.
fn doc(kernel: &Kernel) -> String {
    format!(
        "[`{name}`] on 4 states at once, one per SIMD lane: element `[i][l]` of every array is \
         element `i` of state `l`. Each lane returns what [`{name}`] returns for its state, to \
         the bit (the same operations in the same order, on 4 lanes at a time: one AVX2 \
         instruction each on a CPU with AVX2 and FMA, two SSE2 ones elsewhere).\n\n\
         The code of [`{name}`]:\n\n{}",
        doc_text(kernel),
        name = kernel.name
    )
}

/// The functions of `kernel`'s batched form: `NAME_x4` (public; picks an entry as `NAME`
/// does), `NAME_x4_avx2` (x86-64) and `NAME_x4_body<L>`. Empty unless [`has_batched_form`].
pub fn batched_tokens(kernel: &Kernel, sections: &mut Sections) -> TokenStream {
    if !has_batched_form(kernel) {
        return TokenStream::new();
    }
    let lanes = |len: usize| {
        let len = Literal::usize_unsuffixed(len);
        quote!([[f64; 4]; #len])
    };
    let args: Vec<TokenStream> = kernel
        .inputs
        .iter()
        .map(|i| {
            let (n, t) = (format_ident!("{}", i.name), lanes(i.len));
            quote!(#n: &#t)
        })
        .chain(kernel.outputs.iter().map(|o| {
            let (n, t) = (format_ident!("{}", o.name), lanes(o.exprs.len()));
            quote!(#n: &mut #t)
        }))
        .collect();
    let names = argument_names(kernel);
    let body = statements(kernel, sections, Form::X4);
    let unread = leaves_an_input_unread(kernel, &body);
    let allow = if unread {
        quote!(#[allow(clippy::all, non_snake_case, unsafe_op_in_unsafe_fn, unused_variables)])
    } else {
        quote!(#[allow(clippy::all, non_snake_case, unsafe_op_in_unsafe_fn)])
    };
    let name = batched_name(kernel);
    let (f, avx2, body_fn) = (
        format_ident!("{name}"),
        format_ident!("{name}_avx2"),
        format_ident!("{name}_body"),
    );
    let doc = doc_lines(&doc(kernel));
    let avx2_doc = format!(" [`{name}`] compiled for x86-64-v3: 4 lanes in one AVX2 register.");
    let body_doc = format!(
        " The code of [`{name}`] for the lane type `L`: [`{}`]'s, lane by lane.",
        kernel.name
    );
    let safety_avx2 =
        sections.comment("SAFETY: `dispatch::fma()` is true only on a CPU with AVX2 and FMA.");
    let safety_portable =
        sections.comment("SAFETY: the portable lanes need nothing beyond the target's baseline.");
    let safety_body = sections.comment("SAFETY: this entry runs only on a CPU with AVX2 and FMA.");
    quote! {
        #doc
        #[allow(clippy::all, non_snake_case, unused_unsafe)]
        pub fn #f(#(#args),*) {
            #[cfg(target_arch = "x86_64")]
            if math::dispatch::fma() {
                #safety_avx2
                return unsafe { #avx2(#(#names),*) };
            }
            #safety_portable
            unsafe { #body_fn::<math::PortableX4>(#(#names),*) }
        }

        #[doc = #avx2_doc]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::all, non_snake_case, unused_unsafe)]
        fn #avx2(#(#args),*) {
            #safety_body
            unsafe { #body_fn::<math::Avx4>(#(#names),*) }
        }

        #[doc = #body_doc]
        ///
        /// # Safety
        ///
        /// The CPU has the instructions of `L` (`math::lanes`).
        #allow
        #[inline(always)]
        unsafe fn #body_fn<L: math::Lanes>(#(#args),*) {
            #body
        }
    }
}

/// The batched forms behind a uniform slice interface, for tests and benchmarks: `BATCHED`
/// (the kernels that have one, by the scalar kernel's name) and `batch_fn(name)`.
pub fn batch_dispatcher(kernels: &[Kernel]) -> TokenStream {
    let batched: Vec<&Kernel> = kernels.iter().filter(|k| has_batched_form(k)).collect();
    let wrappers = batched.iter().map(|k| {
        super::slice_wrapper(
            k,
            format_ident!("{}", batched_name(k)),
            format_ident!("slices_{}", batched_name(k)),
            quote!([f64; 4]),
        )
    });
    let names = batched.iter().map(|k| &k.name);
    let arms = batched.iter().map(|k| {
        let name = &k.name;
        let w = format_ident!("slices_{}", batched_name(k));
        quote! { #name => Some(#w as BatchFn), }
    });
    quote! {
        /// A batched kernel called through slices: inputs and outputs in the order of its
        /// arguments, 4 lanes (states) per element. False when a count or length does not match.
        pub type BatchFn = fn(&[&[[f64; 4]]], &mut [&mut [[f64; 4]]]) -> bool;

        /// The kernels that have a batched form `NAME_x4` (4 states per call), by name.
        pub const BATCHED: &[&str] = &[#(#names),*];

        #(#wrappers)*

        /// The batched form of the kernel called `name` behind the uniform slice interface.
        pub fn batch_fn(name: &str) -> Option<BatchFn> {
            match name {
                #(#arms)*
                _ => None,
            }
        }
    }
}
