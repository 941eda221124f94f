//! Generates this crate's robot: `urdf/quad_pick.urdf` → `$OUT_DIR/aerovdc/quad_pick.rs`. A
//! URDF the front-end rejects fails the build with its message.

fn main() {
    if let Err(e) = aerovdc_codegen::build::Builder::new()
        .urdf("urdf/quad_pick.urdf")
        .compile()
    {
        println!("cargo::error={e}");
        std::process::exit(1);
    }
}
