//! Build script of the C library: gives the shared library (`libnartplan.so`)
//! its SONAME on Linux, `libnartplan.so.0` (the major version of a 0.x
//! library is 0: every 0.x shared library answers to the same SONAME, and the
//! installed file is `libnartplan.so.0.MINOR.PATCH`, see ffi/README.md).
//! Other targets (macOS, Windows, bare metal) get nothing: their shared
//! library naming is not the ELF one, and a bare-metal build has no cdylib.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libnartplan.so.0");
    }
}
