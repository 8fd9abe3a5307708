//! Build script of the Python extension. Only with the feature `mujoco` does
//! it do anything: it gives the extension module (the cdylib) a run-time
//! search path to the `mujoco` package installed beside `armcheck` in the
//! same site-packages, where the `mujoco` wheel keeps its `libmujoco`
//! (`site-packages/armcheck/_armcheck.abi3.so` finds
//! `site-packages/mujoco/libmujoco.so.X.Y.Z`).
//!
//! armcheck's own build script links the library with an rpath to the folder
//! it was found in at build time, but a dependency's `rustc-link-arg` reaches
//! only that package's own binaries and tests, never this cdylib, and the
//! build-time folder (often a temporary or CI virtual environment) is not
//! where the wheel runs. Only the installed `mujoco` beside it is searched, so
//! a missing `mujoco` fails at import (the loader names the file) instead of
//! loading some other copy. The library's version against the header is still
//! checked when a model is first compiled (`engine::mujoco::check_library`),
//! and the versioned file name (the soname) already ties the extension to the
//! release it was built with.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "mujoco")]
    {
        let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
        let origin = match os.as_str() {
            "linux" => Some("$ORIGIN"),
            "macos" => Some("@loader_path"),
            // Windows has no rpath; armcheck's build.rs needs a MuJoCo
            // release's import library there, and its DLL is found on PATH.
            _ => None,
        };
        if let Some(origin) = origin {
            println!("cargo:rustc-link-arg-cdylib=-Wl,-rpath,{origin}/../mujoco");
        }
    }
}
