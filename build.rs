//! Build script. Only with the `mujoco` feature does it do anything: it finds
//! the `mujoco` Python wheel (`pip install mujoco`), compiles the small C shim
//! `csrc/mujoco_shim.c` against the wheel's headers and links `libmujoco` with
//! an rpath to the wheel's folder, so no environment variable is needed.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "mujoco")]
    mujoco::build();
}

#[cfg(feature = "mujoco")]
mod mujoco {
    use std::path::{Path, PathBuf};
    use std::process::Command;

    const FIND: &str = "import mujoco, os; print(os.path.dirname(mujoco.__file__))";

    /// The wheel's package folder, from the first Python that imports `mujoco`.
    fn wheel_dir() -> PathBuf {
        for python in ["python3", "python"] {
            if let Ok(out) = Command::new(python).args(["-c", FIND]).output()
                && out.status.success()
            {
                let dir = String::from_utf8_lossy(&out.stdout).trim().to_string();
                return PathBuf::from(dir);
            }
        }
        panic!(
            "feature `mujoco`: no Python on PATH can import the `mujoco` wheel; run `pip install mujoco` (3.x or later)"
        );
    }

    /// `libmujoco.so` or its versioned name (`libmujoco.so.3.3.0`) in `dir`.
    fn library(dir: &Path) -> PathBuf {
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("feature `mujoco`: cannot list {}: {e}", dir.display()))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("libmujoco.so"))
            })
            .collect();
        found.sort();
        found.into_iter().next().unwrap_or_else(|| {
            panic!(
                "feature `mujoco`: no libmujoco.so* in {}; is the wheel complete?",
                dir.display()
            )
        })
    }

    pub fn build() {
        println!("cargo:rerun-if-changed=csrc/mujoco_shim.c");
        let dir = wheel_dir();
        let include = dir.join("include");
        assert!(
            include.join("mujoco").join("mujoco.h").is_file(),
            "feature `mujoco`: {} has no include/mujoco/mujoco.h",
            dir.display()
        );
        let lib = library(&dir);
        // The wheel ships only the versioned file; link through a plain-named link to it.
        let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
        let link = out.join("libmujoco.so");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&lib, &link)
            .unwrap_or_else(|e| panic!("feature `mujoco`: cannot link {}: {e}", link.display()));
        cc::Build::new()
            .file("csrc/mujoco_shim.c")
            .include(&include)
            .warnings(true)
            .compile("armcheck_mujoco_shim");
        println!("cargo:rustc-link-search=native={}", out.display());
        println!("cargo:rustc-link-lib=dylib=mujoco");
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
    }
}
