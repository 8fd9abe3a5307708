//! The folder tree is the architecture: every `crate::…` path in the library
//! points at its own layer or one below it (the order of `src/lib.rs`'s front
//! page). A new top-level module must be added here, in its layer.

use std::path::Path;

/// The layers, bottom up; modules in one entry are peers.
const LAYERS: &[&[&str]] = &[
    &["rng", "par", "input", "number", "verdict", "quote"],
    &["spatial"],
    &["model"],
    &["kinematics"],
    &["dynamics"],
    &["symbolic"],
    &["engine"],
    &["paper_arm"],
    &["registry"],
    &["log"],
    &["identify"],
    &["control"],
    &["sim"],
    &["metrics"],
    &["scenario"],
    &["crosscheck", "audit", "lint", "diff"],
    &["paper"],
    &["output"],
    &["view", "survey"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The top-level module a source file belongs to (`src/dynamics/recursive.rs`
/// → `dynamics`), or `None` for the crate root and the binary.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    (!matches!(name, "lib" | "main" | "cli" | "bin")).then(|| name.to_string())
}

/// Every top-level module that a line of code names after `crate::`,
/// including those in a `use crate::{a, b::c}` group.
fn referenced(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn imports_never_point_up_the_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else {
            continue;
        };
        let own = layer_of(&module)
            .unwrap_or_else(|| panic!("module `{module}` is in no layer: add it to LAYERS"));
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue; // comments and doc links are not imports
            }
            for target in referenced(line) {
                // Re-exports at the crate root (`crate::ArmModel`) belong to the model layer.
                let target = match target.as_str() {
                    "ArmModel" | "LoadOptions" | "ModelError" => "model".to_string(),
                    _ => target,
                };
                let layer = layer_of(&target).unwrap_or_else(|| {
                    panic!(
                        "{}:{}: `crate::{target}` is in no layer",
                        file.display(),
                        n + 1
                    )
                });
                if layer > own {
                    violations.push(format!(
                        "{}:{}: `{module}` imports `{target}` from above it",
                        file.display(),
                        n + 1
                    ));
                }
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

#[test]
fn the_check_sees_an_upward_import() {
    // The parser finds plain and grouped paths, so a violation cannot hide.
    assert_eq!(referenced("use crate::paper::ClosedForm;"), ["paper"]);
    assert_eq!(
        referenced("use crate::{engine::RapierDynamics, sim};"),
        ["engine", "sim"]
    );
    assert!(layer_of("paper") > layer_of("dynamics"));
}
