//! Links Debian's (or any pkg-config-visible) OpenBLAS, which provides both BLAS and LAPACK,
//! when the `openblas-system` feature is on (the default). Without it, nothing is linked here
//! and the embedder chooses a LAPACK backend (for example an `ndarray-linalg` backend feature).
//!
//! This replaces `openblas-src`, whose build script pulls an HTTP downloader stack into every
//! build even when only the system library is wanted.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "openblas-system")]
    openblas();
}

#[cfg(feature = "openblas-system")]
fn openblas() {
    println!("cargo:rerun-if-env-changed=OPENBLAS_LIB_DIR");
    // An explicit directory wins (no pkg-config needed), as in openblas-src.
    if let Ok(dir) = std::env::var("OPENBLAS_LIB_DIR") {
        println!("cargo:rustc-link-search=native={dir}");
        println!("cargo:rustc-link-lib=dylib=openblas");
        return;
    }
    if let Err(e) = pkg_config::Config::new().probe("openblas") {
        // Debian/Ubuntu: `sh .ci/setup` installs libopenblas-dev and pkg-config.
        println!(
            "cargo:warning=pkg-config did not find openblas ({e}); linking -lopenblas from the default search path. Install it with `sh .ci/setup` (Debian: libopenblas-dev pkg-config) or set OPENBLAS_LIB_DIR."
        );
        println!("cargo:rustc-link-lib=dylib=openblas");
    }
}
