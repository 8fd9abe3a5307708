//! Build script. Only with the `mujoco` feature does it do anything: it finds
//! MuJoCo's headers and library, compiles the small C shim
//! `csrc/mujoco_shim.c` against those headers and links the library with an
//! rpath to its folder, so no environment variable is needed at run time.
//!
//! Where it looks: `MUJOCO_DIR` when set (a MuJoCo release or a wheel's
//! package folder: `include/mujoco/mujoco.h`, the library in `lib/` or in the
//! folder itself); otherwise the `mujoco` Python wheel of the first of
//! `PYO3_PYTHON` (the interpreter maturin builds the Python package for),
//! `python3` and `python` on PATH that imports it (`pip install mujoco`). It says what it
//! found in a cargo warning, and reruns when `MUJOCO_DIR`, the header or the
//! library changes. The library's own `mj_version()` is checked against the
//! header's `mjVERSION_HEADER` when armcheck first compiles a model.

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

    /// Stops the build with a message that starts with the feature's name.
    fn fail(message: String) -> ! {
        panic!("feature `mujoco`: {message}")
    }

    /// The folder to search and how it was chosen: `MUJOCO_DIR`, or the
    /// wheel's package folder from the first Python that imports `mujoco`.
    fn root() -> (PathBuf, String) {
        println!("cargo:rerun-if-env-changed=MUJOCO_DIR");
        // A different virtual environment may hold a different wheel.
        println!("cargo:rerun-if-env-changed=VIRTUAL_ENV");
        if let Some(dir) = std::env::var_os("MUJOCO_DIR") {
            let dir = PathBuf::from(dir);
            if !dir.is_dir() {
                fail(format!("MUJOCO_DIR={} is not a folder", dir.display()));
            }
            return (dir, "MUJOCO_DIR".into());
        }
        // The interpreter maturin builds the Python package for (PYO3_PYTHON),
        // asked outside pip's build isolation: pip hides the target
        // environment's site-packages from the build through PYTHONPATH (a
        // sitecustomize), and that environment is where `pip install mujoco`
        // put the wheel the package will load at run time.
        println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
        let target = std::env::var("PYO3_PYTHON").ok();
        let pythons = target.iter().map(|p| (p.as_str(), true));
        for (python, isolated) in pythons.chain([("python3", false), ("python", false)]) {
            let mut command = Command::new(python);
            command.args(["-c", FIND]);
            if isolated {
                command
                    .env_remove("PYTHONPATH")
                    .env_remove("PYTHONNOUSERSITE");
            }
            if let Ok(out) = command.output()
                && out.status.success()
            {
                let dir = String::from_utf8_lossy(&out.stdout).trim().to_string();
                return (PathBuf::from(dir), format!("the wheel `{python}` imports"));
            }
        }
        fail(
            "MUJOCO_DIR is not set and no Python on PATH (nor PYO3_PYTHON) can import the `mujoco` wheel; \
             run `pip install mujoco` (3.x or later) or set MUJOCO_DIR to a folder with \
             include/mujoco/mujoco.h and the library"
                .into(),
        )
    }

    /// How the target names MuJoCo's library: the plain name the linker
    /// looks for, and whether a file name is one of its versioned forms.
    struct Naming {
        plain: &'static str,
        versioned: fn(&str) -> bool,
    }

    fn naming() -> Naming {
        let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
        match os.as_str() {
            // libmujoco.so, or the wheel's libmujoco.so.3.3.0.
            "linux" => Naming {
                plain: "libmujoco.so",
                versioned: |n| n.starts_with("libmujoco.so."),
            },
            // libmujoco.dylib, or the wheel's libmujoco.3.3.0.dylib.
            "macos" => Naming {
                plain: "libmujoco.dylib",
                versioned: |n| n.starts_with("libmujoco.") && n.ends_with(".dylib"),
            },
            // The import library of a MuJoCo release (lib/mujoco.lib); the
            // DLL itself is found on PATH at run time.
            "windows" => Naming {
                plain: "mujoco.lib",
                versioned: |_| false,
            },
            other => fail(format!(
                "target OS `{other}` is not supported (Linux, macOS and Windows are)"
            )),
        }
    }

    /// The library in `dir`: its plain name, else the last versioned name.
    fn library_in(dir: &Path, naming: &Naming) -> Option<PathBuf> {
        let plain = dir.join(naming.plain);
        if plain.is_file() {
            return Some(plain);
        }
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(naming.versioned)
            })
            .collect();
        found.sort();
        found.pop()
    }

    /// `mjVERSION_HEADER` as the header defines it.
    fn header_version(header: &Path) -> i64 {
        let text = std::fs::read_to_string(header)
            .unwrap_or_else(|e| fail(format!("cannot read {}: {e}", header.display())));
        text.lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix("#define mjVERSION_HEADER")
                    .and_then(|v| v.trim().parse().ok())
            })
            .unwrap_or_else(|| {
                fail(format!(
                    "{} defines no mjVERSION_HEADER; is it MuJoCo's?",
                    header.display()
                ))
            })
    }

    pub fn build() {
        println!("cargo:rerun-if-changed=csrc/mujoco_shim.c");
        let (dir, source) = root();
        let include = dir.join("include");
        let header = include.join("mujoco").join("mujoco.h");
        if !header.is_file() {
            fail(format!(
                "{} (from {source}) has no include/mujoco/mujoco.h",
                dir.display()
            ));
        }
        let naming = naming();
        let lib = library_in(&dir.join("lib"), &naming)
            .or_else(|| library_in(&dir, &naming))
            .unwrap_or_else(|| {
                fail(format!(
                    "no {} (or a versioned name of it) in {} or its lib/ (from {source})",
                    naming.plain,
                    dir.display()
                ))
            });
        println!("cargo:rerun-if-changed={}", header.display());
        println!("cargo:rerun-if-changed={}", lib.display());
        let version = header_version(&header);
        let lib_dir = lib.parent().expect("a file has a folder").to_path_buf();
        // A versioned file only: link through a plain-named link to it.
        let search = if lib.file_name().and_then(|n| n.to_str()) == Some(naming.plain) {
            lib_dir.clone()
        } else {
            let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
            let link = out.join(naming.plain);
            let _ = std::fs::remove_file(&link);
            #[cfg(unix)]
            let made = std::os::unix::fs::symlink(&lib, &link);
            #[cfg(not(unix))]
            let made = std::fs::copy(&lib, &link).map(|_| ());
            made.unwrap_or_else(|e| fail(format!("cannot link {}: {e}", link.display())));
            out
        };
        cc::Build::new()
            .file("csrc/mujoco_shim.c")
            .include(&include)
            .warnings(true)
            .compile("armcheck_mujoco_shim");
        println!("cargo:rustc-link-search=native={}", search.display());
        println!("cargo:rustc-link-lib=dylib=mujoco");
        if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("windows") {
            println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib_dir.display());
        }
        // For the run-time check's message (engine::mujoco::MujocoError::Version).
        println!("cargo:rustc-env=ARMCHECK_MUJOCO_LIBRARY={}", lib.display());
        println!(
            "cargo:warning=MuJoCo (mjVERSION_HEADER {version}) from {source}: headers {}, library {}",
            include.display(),
            lib.display()
        );
    }
}
