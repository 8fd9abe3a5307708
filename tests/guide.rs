//! The guide's numbers are the program's: a snapshot test of every generated
//! block in `README.md` and `docs/guide/*.md`.
//!
//! A generated block is the output of a command, between two markers that
//! Markdown does not render:
//!
//! ```text
//! <!-- generated: armcheck derive urdf/planar_2link.urdf | after "#### Base" | code -->
//! …the program's output, exactly…
//! <!-- end generated -->
//! ```
//!
//! The spec is a pipeline of stages separated by ` | ` (outside quotes); the first is
//! `armcheck ARGS…` (run from the crate root, each distinct command once, in
//! the documents' order; `{out}` in the arguments is one scratch folder for
//! the whole test, so a block may use a file an earlier one wrote; double
//! quotes group an argument). The others:
//!
//! | stage | keeps |
//! |---|---|
//! | `status N` | the text; the command must exit with N (default 0) |
//! | `file NAME` | the file `{out}/NAME` (which the command wrote) |
//! | `section "HEADING"` | the lines under the line HEADING, up to the next heading of its level or above |
//! | `after "TEXT"`, `before "TEXT"` | the lines after / before the first line holding TEXT |
//! | `grep "TEXT"`, `drop "TEXT"` | the lines holding / not holding TEXT |
//! | `json PATH` | that value of the JSON document (`a/b/0/c`; `*` maps over an array, `id=eq24` picks the element whose `id` is `eq24`), as JSON, or raw if a string |
//! | `feature NAME` | the text; the block is checked only in a build with cargo feature NAME |
//! | `code [LANG]` | the text in a fenced code block |
//!
//! Blocks without `feature` are checked in the default build only (a build
//! with `mujoco` lists one more model). A block that differs fails the test
//! with the file, the line and the first differing line; when the program's
//! output changes on purpose, refresh the blocks with
//! `ARMCHECK_BLESS=1 cargo test --release --test guide` and review the diff.
//! `docs/reproduction/report.md` is checked whole the same way (`FILES`).
//! The test also fails on a block whose pipeline selects nothing, and on a
//! relative link in the README or the guide that names no file.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const OPEN: &str = "<!-- generated: ";
const CLOSE: &str = "<!-- end generated -->";

/// Committed files that are a command's output as a whole.
const FILES: &[(&str, &str)] = &[(
    "docs/reproduction/report.md",
    "armcheck reproduce --out {out} | file report.md",
)];

/// The documents whose blocks are checked: the README and every guide page.
fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut docs = vec![root.join("README.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir(root.join("docs/guide"))
        .expect("docs/guide")
        .map(|e| e.expect("docs/guide entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    guide.sort();
    docs.extend(guide);
    docs
}

/// One block: where it is, its spec, and the text between its markers.
struct Block {
    /// 1-based line of the opening marker.
    line: usize,
    spec: String,
    /// Index of the first content line and one past the last.
    body: (usize, usize),
}

fn blocks(path: &Path, lines: &[&str]) -> Vec<Block> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if let Some(rest) = lines[i].strip_prefix(OPEN) {
            let spec = rest
                .strip_suffix(" -->")
                .unwrap_or_else(|| panic!("{}:{}: marker not closed", path.display(), i + 1));
            let end = (i + 1..lines.len())
                .find(|&j| lines[j] == CLOSE)
                .unwrap_or_else(|| panic!("{}:{}: no '{CLOSE}' after it", path.display(), i + 1));
            out.push(Block {
                line: i + 1,
                spec: spec.to_string(),
                body: (i + 1, end),
            });
            i = end;
        }
        i += 1;
    }
    out
}

/// Splits on whitespace, keeping "double-quoted" groups as one word.
fn words(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = s.trim().chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '"' {
            chars.next();
            out.push(chars.by_ref().take_while(|&c| c != '"').collect());
        } else {
            let mut w = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                w.push(c);
                chars.next();
            }
            out.push(w);
        }
    }
    out
}

/// A command's run: its stdout and exit status.
struct Run {
    stdout: String,
    status: Option<i32>,
}

/// Runs each distinct command once, in the order the documents give them,
/// all with one scratch folder `{out}` (so a later block can read what an
/// earlier one wrote).
struct Runner {
    out: PathBuf,
    runs: HashMap<String, Run>,
}

impl Runner {
    fn new() -> Self {
        let out = std::env::temp_dir().join(format!("armcheck-guide-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        Runner {
            out,
            runs: HashMap::new(),
        }
    }

    fn run(&mut self, command: &str) -> &Run {
        let out = self.out.to_str().unwrap().to_string();
        self.runs.entry(command.to_string()).or_insert_with(|| {
            let args: Vec<String> = words(command)
                .into_iter()
                .skip(1)
                .map(|a| a.replace("{out}", &out))
                .collect();
            let o = Command::new(env!("CARGO_BIN_EXE_armcheck"))
                .args(&args)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .unwrap();
            Run {
                stdout: String::from_utf8(o.stdout).expect("stdout is UTF-8"),
                status: o.status.code(),
            }
        })
    }
}

impl Drop for Runner {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.out);
    }
}

/// Follows `a/b/0/*/c` through a JSON value.
fn select(v: &Value, path: &[&str]) -> Value {
    let Some((head, rest)) = path.split_first() else {
        return v.clone();
    };
    match (*head, v) {
        ("*", Value::Array(items)) => Value::Array(items.iter().map(|x| select(x, rest)).collect()),
        (k, Value::Array(items)) if k.contains('=') => {
            let (key, want) = k.split_once('=').unwrap();
            let found = items
                .iter()
                .find(|x| x.get(key).and_then(Value::as_str) == Some(want))
                .unwrap_or_else(|| panic!("no element with {key} = {want}"));
            select(found, rest)
        }
        (k, Value::Array(items)) => {
            let i: usize = k
                .parse()
                .unwrap_or_else(|_| panic!("'{k}' indexes an array"));
            select(
                items.get(i).unwrap_or_else(|| panic!("no element {i}")),
                rest,
            )
        }
        (k, Value::Object(map)) => {
            select(map.get(k).unwrap_or_else(|| panic!("no key '{k}'")), rest)
        }
        (k, other) => panic!("'{k}' of a scalar {other}"),
    }
}

fn heading_level(line: &str) -> Option<usize> {
    let n = line.chars().take_while(|&c| c == '#').count();
    (n > 0 && line[n..].starts_with(' ')).then_some(n)
}

/// The stages of a spec: split at ` | ` outside double quotes.
fn stages(spec: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in spec.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '|' if !quoted && spec[..i].ends_with(' ') && spec[i + 1..].starts_with(' ') => {
                out.push(spec[start..i - 1].trim());
                start = i + 2;
            }
            _ => {}
        }
    }
    out.push(spec[start..].trim());
    out
}

/// What the block's pipeline gives (`whole`: as it is, else trimmed of blank
/// lines at both ends and fenced if asked), or None when a `feature` stage names a
/// feature this build lacks (or, without one, when this build has extras).
fn generate(runner: &mut Runner, spec: &str, whole: bool) -> Result<Option<String>, String> {
    let stages = stages(spec);
    let command = stages[0];
    if !command.starts_with("armcheck ") {
        return Err(format!(
            "the first stage must be 'armcheck …', not '{command}'"
        ));
    }
    let features: Vec<String> = stages
        .iter()
        .filter_map(|s| s.strip_prefix("feature "))
        .map(|f| f.trim().to_string())
        .collect();
    // The optional features and whether this build has each.
    const OPTIONAL: [(&str, bool); 2] = [
        ("mujoco", cfg!(feature = "mujoco")),
        ("rapier3d-urdf", cfg!(feature = "rapier3d-urdf")),
    ];
    let built = |f: &str| OPTIONAL.iter().any(|&(name, on)| name == f && on);
    let extras = cfg!(feature = "mujoco") || cfg!(feature = "rapier3d-urdf");
    if (features.is_empty() && extras) || !features.iter().all(|f| built(f)) {
        return Ok(None);
    }
    let out = runner.out.clone();
    let run = runner.run(command);
    let status = run.status;
    let mut expected_status = 0;
    let mut text = run.stdout.clone();
    let mut fence: Option<String> = None;
    for stage in &stages[1..] {
        let w = words(stage);
        let arg = || {
            w.get(1)
                .cloned()
                .ok_or_else(|| format!("stage '{stage}' needs an argument"))
        };
        let lines: Vec<&str> = text.lines().collect();
        text = match w[0].as_str() {
            "status" => {
                expected_status = arg()?
                    .parse()
                    .map_err(|_| format!("bad status in '{stage}'"))?;
                text
            }
            "feature" => text,
            "file" => {
                std::fs::read_to_string(out.join(arg()?)).map_err(|e| format!("{stage}: {e}"))?
            }
            "section" => {
                let heading = arg()?;
                let level = heading_level(&heading).ok_or("section needs a '#' heading")?;
                let start = lines
                    .iter()
                    .position(|l| *l == heading)
                    .ok_or_else(|| format!("no line '{heading}'"))?;
                let end = (start + 1..lines.len())
                    .find(|&j| heading_level(lines[j]).is_some_and(|l| l <= level))
                    .unwrap_or(lines.len());
                lines[start + 1..end].join("\n")
            }
            "after" | "before" => {
                let needle = arg()?;
                let at = lines
                    .iter()
                    .position(|l| l.contains(&needle))
                    .ok_or_else(|| format!("no line holds '{needle}'"))?;
                if w[0] == "after" {
                    lines[at + 1..].join("\n")
                } else {
                    lines[..at].join("\n")
                }
            }
            "grep" | "drop" => {
                let needle = arg()?;
                let keep = w[0] == "grep";
                lines
                    .iter()
                    .filter(|l| l.contains(&needle) == keep)
                    .copied()
                    .collect::<Vec<_>>()
                    .join("\n")
            }
            "json" => {
                let v: Value = serde_json::from_str(&text).map_err(|e| format!("not JSON: {e}"))?;
                let path = arg()?;
                match select(&v, &path.split('/').collect::<Vec<_>>()) {
                    Value::String(s) => s,
                    other => serde_json::to_string_pretty(&other).unwrap(),
                }
            }
            "code" => {
                fence = Some(w.get(1).cloned().unwrap_or_default());
                text
            }
            other => return Err(format!("unknown stage '{other}'")),
        };
    }
    if status != Some(expected_status) {
        return Err(format!(
            "'{command}' exited with {status:?}, not {expected_status}"
        ));
    }
    if whole {
        return Ok(Some(text));
    }
    let body = text.trim_matches('\n');
    if body.trim().is_empty() {
        return Err("the pipeline selects nothing".into());
    }
    Ok(Some(match fence {
        Some(lang) => format!("```{lang}\n{body}\n```\n"),
        None => format!("{body}\n"),
    }))
}

#[test]
fn every_generated_block_is_what_the_program_prints() {
    let bless = std::env::var_os("ARMCHECK_BLESS").is_some_and(|v| v == "1");
    let mut runner = Runner::new();
    let mut failures = Vec::new();
    let mut checked = 0;
    for path in documents() {
        let source = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = source.lines().collect();
        let mut rewritten: Vec<String> = Vec::new();
        let mut copied = 0;
        let name = path
            .strip_prefix(env!("CARGO_MANIFEST_DIR"))
            .unwrap()
            .display()
            .to_string();
        for block in blocks(&path, &lines) {
            let (from, to) = block.body;
            let current = lines[from..to]
                .iter()
                .map(|l| format!("{l}\n"))
                .collect::<String>();
            let generated = match generate(&mut runner, &block.spec, false) {
                Ok(Some(g)) => g,
                Ok(None) => continue,
                Err(e) => {
                    failures.push(format!("{name}:{}: {e}", block.line));
                    continue;
                }
            };
            checked += 1;
            if generated != current {
                if bless {
                    rewritten.extend(lines[copied..from].iter().map(|l| l.to_string()));
                    rewritten.extend(generated.lines().map(str::to_string));
                    copied = to;
                } else {
                    let (k, (a, b)) = current
                        .lines()
                        .chain(std::iter::repeat("<end>"))
                        .zip(generated.lines().chain(std::iter::repeat("<end>")))
                        .enumerate()
                        .find(|(_, (a, b))| a != b)
                        .unwrap();
                    failures.push(format!(
                        "{name}:{}: `{}` differs at its line {}:\n  guide:   {a}\n  program: {b}",
                        block.line,
                        block.spec,
                        k + 1
                    ));
                }
            }
        }
        if bless && copied > 0 {
            rewritten.extend(lines[copied..].iter().map(|l| l.to_string()));
            std::fs::write(&path, rewritten.join("\n") + "\n").unwrap();
        }
    }
    // Whole files the guide shows, regenerated the same way.
    for (file, spec) in FILES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        match generate(&mut runner, spec, true) {
            Ok(Some(generated)) => {
                checked += 1;
                let current = std::fs::read_to_string(&path).unwrap_or_default();
                if generated != current {
                    if bless {
                        std::fs::write(&path, generated).unwrap();
                    } else {
                        failures.push(format!("{file}: differs from `{spec}`"));
                    }
                }
            }
            Ok(None) => {}
            Err(e) => failures.push(format!("{file}: {e}")),
        }
    }
    assert!(
        failures.is_empty(),
        "{}\n\nIf the program's output changed on purpose: \
         ARMCHECK_BLESS=1 cargo test --release --test guide, and review the diff.",
        failures.join("\n")
    );
    if !cfg!(feature = "mujoco") && !cfg!(feature = "rapier3d-urdf") {
        // The default build checks the blocks that hold the guide's numbers.
        assert!(checked >= 10, "only {checked} blocks checked");
    }
}

/// Every relative link `](path)` in the README and the guide names a file.
#[test]
fn every_relative_link_names_a_file() {
    let mut missing = Vec::new();
    for path in documents() {
        let text = std::fs::read_to_string(&path).unwrap();
        let dir = path.parent().unwrap();
        for (i, _) in text.match_indices("](") {
            let target: String = text[i + 2..].chars().take_while(|&c| c != ')').collect();
            let target = target.split('#').next().unwrap();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            if !dir.join(target).exists() {
                missing.push(format!("{}: {target}", path.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "links to nothing:\n{}",
        missing.join("\n")
    );
}

/// The README's layout table lists every folder and top-level module of
/// `src/` (issue 21 item 6): a folder added or renamed fails here until the
/// table says what it holds.
#[test]
fn the_readme_layout_table_lists_every_module_of_src() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let table: String = readme
        .split("\n## Layout")
        .nth(1)
        .expect("README has a '## Layout' section")
        .split("\n## ")
        .next()
        .unwrap()
        .to_string();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root.join("src")).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().to_string();
        let shown = if entry.path().is_dir() {
            format!("`src/{name}/`")
        } else if name.ends_with(".rs") {
            format!("`src/{name}`")
        } else {
            continue;
        };
        if !table.contains(&shown) {
            missing.push(shown);
        }
    }
    missing.sort();
    assert!(
        missing.is_empty(),
        "README's layout table lacks {missing:?}"
    );
}
