//! `armcheck survey` on a small corpus with planted failures (issue 27,
//! item 6): `tests/fixtures/survey/` holds a good arm, an arm whose mass is
//! written in grams (a lint error; it loads) and an arm with a moving link
//! without `<inertial>` (refused); each test adds, in its own folder, a
//! chain of 300 joints that no budget of seconds lets finish (a stand-in
//! for a hang). The rows, the budget, the shards through the Slurm script,
//! resume and merge are each run through the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The budget of the tests' surveys, seconds: the three small arms take
/// 0.3 s each alone, a few seconds on the loaded 2-core machine; the
/// 300-joint chain cannot finish (its Lagrange–Euler terms alone cost
/// O(n⁴), about 10¹⁰ operations, a state, at 200 states). A 1,000-joint
/// chain is no hang: within 10 s it asks for 8 GB (n³ values) and meets the
/// memory cap, a failed row.
const BUDGET: f64 = 15.0;

/// How long after the budget a killed child's row may come: the poll
/// interval (10 ms), the kill and the reaping, on a loaded machine.
const KILL_SLACK: f64 = 5.0;

const FILES: [&str; 4] = [
    "arms/grams.urdf",
    "arms/planar_2link.urdf",
    "huge/chain.urdf",
    "refused/no_inertial.urdf",
];

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    err
}

/// A chain of `n` revolute joints, axes alternating, 1 cm links of 10 g.
fn chain(n: usize) -> String {
    let mut t = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for k in 1..=n {
        t += &format!(
            "<link name=\"l{k}\"><inertial><origin xyz=\"0 0 0.005\"/><mass value=\"0.01\"/><inertia ixx=\"1e-7\" ixy=\"0\" ixz=\"0\" iyy=\"1e-7\" iyz=\"0\" izz=\"5e-8\"/></inertial></link>\n<joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{k}\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"{}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            k - 1,
            if k % 2 == 0 { "0 1 0" } else { "1 0 0" }
        );
    }
    t + "</robot>\n"
}

/// A scratch folder holding the fixtures and the huge chain.
fn corpus(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("survey-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/survey");
    for file in FILES.iter().filter(|f| !f.starts_with("huge/")) {
        std::fs::create_dir_all(dir.join("corpus").join(file).parent().unwrap()).unwrap();
        std::fs::copy(fixtures.join(file), dir.join("corpus").join(file)).unwrap();
    }
    std::fs::create_dir_all(dir.join("corpus/huge")).unwrap();
    std::fs::write(dir.join("corpus/huge/chain.urdf"), chain(300)).unwrap();
    dir
}

fn rows(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// `rows` by index, less their wall times.
fn comparable(mut rows: Vec<Value>) -> Vec<Value> {
    rows.sort_by_key(|r| r["index"].as_u64());
    for r in &mut rows {
        r.as_object_mut().unwrap().remove("seconds");
    }
    rows
}

fn survey(dir: &Path, out: &str, extra: &[&str]) -> (Vec<Value>, f64) {
    let budget = BUDGET.to_string();
    let corpus = dir.join("corpus");
    let out = dir.join(out);
    let mut args = vec![
        "survey",
        corpus.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--budget",
        &budget,
        "--jobs",
        "2",
    ];
    args.extend(extra);
    let start = Instant::now();
    ok(&armcheck(&args));
    (rows(&out), start.elapsed().as_secs_f64())
}

fn by_file<'a>(rows: &'a [Value], file: &str) -> &'a Value {
    rows.iter().find(|r| r["file"] == file).unwrap()
}

#[test]
fn every_description_gets_its_row_and_the_hang_its_budget() {
    let dir = corpus("rows");
    let (rows, wall) = survey(&dir, "rows.jsonl", &[]);
    let mut files: Vec<&str> = rows.iter().map(|r| r["file"].as_str().unwrap()).collect();
    files.sort_unstable();
    assert_eq!(files, FILES);
    for r in &rows {
        let k = FILES.iter().position(|f| *f == r["file"]).unwrap();
        assert_eq!(r["index"], k, "the order is the relative paths' sorted");
        assert_eq!(r["total"], 4);
        assert_eq!(r["armcheck"], env!("CARGO_PKG_VERSION"));
        assert_eq!(r["options"]["budget"], BUDGET);
    }

    let good = by_file(&rows, "arms/planar_2link.urdf");
    assert_eq!(good["status"], "ok", "{good}");
    assert_eq!(good["info"]["dof"], 2);
    assert_eq!(good["checks"]["crosscheck"]["verdict"], "agrees");
    // A planar 2R arm under in-plane gravity has 6 base parameters (Khalil &
    // Dombre, "Modeling, Identification and Control of Robots", §12.3.3:
    // ZZ1R, MX1R, MY1, ZZ2, MX2, MY2; no armature or friction here).
    assert_eq!(good["checks"]["base_parameters"]["report"]["count"], 6);

    let grams = by_file(&rows, "arms/grams.urdf");
    assert_eq!(
        grams["status"], "ok",
        "a lint error is a finding, not a failure"
    );
    assert_eq!(grams["checks"]["lint"]["verdict"], "errors");
    let findings = grams["checks"]["lint"]["report"]["findings"]
        .as_array()
        .unwrap();
    assert!(
        findings.iter().any(|f| f["code"] == "mass.units"),
        "{findings:?}"
    );
    assert_eq!(grams["checks"]["crosscheck"]["verdict"], "agrees");

    let refused = by_file(&rows, "refused/no_inertial.urdf");
    assert_eq!(refused["status"], "refused");
    let why = refused["message"].as_str().unwrap();
    assert!(why.contains("inertial") && why.contains("'arm'"), "{why}");
    assert!(
        refused["checks"]["lint"].is_object(),
        "lint runs on what does not load"
    );
    assert!(refused["checks"].get("crosscheck").is_none());

    let hang = by_file(&rows, "huge/chain.urdf");
    assert_eq!(hang["status"], "timed-out", "{hang}");
    let secs = hang["seconds"].as_f64().unwrap();
    assert!(
        (BUDGET..BUDGET + KILL_SLACK).contains(&secs),
        "killed after {secs} s"
    );
    // Two workers: the hang holds one, the three arms share the other.
    assert!(
        wall < BUDGET + KILL_SLACK + 10.0,
        "the survey took {wall} s"
    );
}

/// The Slurm script's task K of N, as a job array runs it.
fn slurm_task(dir: &Path, k: usize, n: usize, min: usize) -> Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/slurm/survey.sbatch");
    Command::new("bash")
        .arg(script)
        .arg(dir.join("corpus"))
        .arg(dir.join("rows"))
        .env("ARMCHECK", env!("CARGO_BIN_EXE_armcheck"))
        .env("SLURM_ARRAY_TASK_ID", (k - 1 + min).to_string())
        .env("SLURM_ARRAY_TASK_MIN", min.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", n.to_string())
        .env("SLURM_CPUS_PER_TASK", "2")
        .env("BUDGET", BUDGET.to_string())
        .output()
        .unwrap()
}

#[test]
fn shards_of_the_slurm_array_cover_the_corpus_once_and_merge() {
    let dir = corpus("shards");
    let (whole, _) = survey(&dir, "whole.jsonl", &[]);
    let n = 3;
    let mut union = Vec::new();
    for k in 1..=n {
        // An array numbered from 0 (--array=0-2): task ID k - 1.
        ok(&slurm_task(&dir, k, n, 0));
        let shard = rows(&dir.join(format!("rows/shard-{k}-of-{n}.jsonl")));
        for r in &shard {
            assert_eq!(
                r["index"].as_u64().unwrap() as usize % n,
                k - 1,
                "{}",
                r["file"]
            );
        }
        union.extend(shard);
    }
    assert_eq!(union.len(), 4, "no overlap");
    let timed_out = |rows: &[Value]| {
        rows.iter()
            .filter(|r| r["status"] == "timed-out")
            .map(|r| r["file"].clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(timed_out(&union), timed_out(&whole));
    // The rows are the same, whichever shard ran them (a timed-out row
    // holds no result, only its message).
    assert_eq!(comparable(union), comparable(whole));

    // `survey merge` of the shards `ks` into `out`.
    let merge = |ks: &[usize], out: &Path| {
        let files: Vec<String> = ks
            .iter()
            .map(|k| format!("{}/rows/shard-{k}-of-{n}.jsonl", dir.display()))
            .collect();
        let mut args = vec!["survey", "merge"];
        args.extend(files.iter().map(String::as_str));
        args.extend(["-o", out.to_str().unwrap()]);
        armcheck(&args)
    };
    let md = dir.join("survey.md");
    ok(&merge(&[1, 2, 3], &md));
    let table = std::fs::read_to_string(&md).unwrap();
    for file in FILES {
        assert_eq!(table.matches(&format!("| {file} |")).count(), 1, "{table}");
    }
    assert!(table.contains("- 4 of 4 descriptions surveyed"), "{table}");
    assert!(
        table.contains("status: 2 ok, 1 refused, 1 timed-out"),
        "{table}"
    );
    assert!(
        table.contains("lint error mass.units (link cube)"),
        "{table}"
    );
    let json = dir.join("survey.json");
    ok(&merge(&[1, 2, 3], &json));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(summary["lines"].as_array().unwrap().len(), 4);
    assert_eq!(summary["gaps"], serde_json::json!([]));

    // A shard given twice is refused; a missing shard's descriptions are named.
    let twice = merge(&[1, 1], &md);
    assert_eq!(twice.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&twice.stderr).contains("has two rows"));
    let partial = dir.join("partial.md");
    let err = ok(&merge(&[1, 3], &partial));
    assert!(err.contains("1 of 4 descriptions have no row"), "{err}");
    let table = std::fs::read_to_string(&partial).unwrap();
    assert!(
        table.contains("missing (1): #1 arms/planar_2link.urdf"),
        "{table}"
    );
}

#[test]
fn resume_keeps_the_rows_written_and_surveys_the_rest() {
    let dir = corpus("resume");
    std::fs::remove_file(dir.join("corpus/huge/chain.urdf")).unwrap();
    let (first, _) = survey(&dir, "rows.jsonl", &[]);
    assert_eq!(first.len(), 3);
    // A run killed while writing: one whole row and half of another.
    let out = dir.join("rows.jsonl");
    let text = std::fs::read_to_string(&out).unwrap();
    let kept = text.lines().next().unwrap().to_string();
    std::fs::write(
        &out,
        format!("{kept}\n{}", &text.lines().nth(1).unwrap()[..40]),
    )
    .unwrap();
    let start = Instant::now();
    let (resumed, _) = survey(&dir, "rows.jsonl", &["--resume"]);
    assert!(start.elapsed() < Duration::from_secs_f64(3.0 * BUDGET));
    assert_eq!(resumed.len(), 3, "each description once");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().next(),
        Some(kept.as_str()),
        "the kept row is not redone"
    );
    assert_eq!(comparable(resumed), comparable(first));
    // Nothing left: a second resume surveys nothing.
    let resume = |budget: &str| {
        armcheck(&[
            "survey",
            dir.join("corpus").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--budget",
            budget,
            "--resume",
            "--json",
        ])
    };
    let again = resume(&BUDGET.to_string());
    ok(&again);
    let v: Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(
        (v["skipped"].as_u64(), v["surveyed"].as_u64()),
        (Some(3), Some(0))
    );
    // Other options than the rows': refused.
    let other = resume("7");
    assert_eq!(other.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&other.stderr).contains("other options"));
}

#[test]
fn a_child_over_its_memory_cap_is_that_rows_failure() {
    let dir = corpus("memory");
    std::fs::remove_file(dir.join("corpus/huge/chain.urdf")).unwrap();
    // 16 MiB: less than the program has mapped when it starts; reading a
    // file still fits, building the models does not.
    let (rows, _) = survey(&dir, "rows.jsonl", &["--memory", "16"]);
    assert_eq!(rows.len(), 3);
    for file in ["arms/grams.urdf", "arms/planar_2link.urdf"] {
        let r = by_file(&rows, file);
        assert_eq!(r["status"], "failed", "{r}");
        assert_eq!(r["options"]["memory_mib"], 16);
        let why = r["message"].as_str().unwrap();
        // A failed allocation aborts the child; a thread that cannot start panics in it.
        assert!(why.contains("memory cap of 16 MiB"), "{why}");
    }
}

#[test]
fn a_panic_in_one_description_is_that_rows_failure_and_the_survey_goes_on() {
    // No input panics today (each that did is a regression test of issue
    // 11); the survey's test hook plants one in the child of one
    // description, after its lint.
    let dir = corpus("panic");
    std::fs::remove_file(dir.join("corpus/huge/chain.urdf")).unwrap();
    let budget = BUDGET.to_string();
    let out = dir.join("rows.jsonl");
    let run = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args([
            "survey",
            dir.join("corpus").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--budget",
            &budget,
        ])
        .env(armcheck::survey::PANIC_HOOK, "arms/grams.urdf")
        .output()
        .unwrap();
    ok(&run);
    let rows = rows(&out);
    assert_eq!(rows.len(), 3);
    let panicked = by_file(&rows, "arms/grams.urdf");
    assert_eq!(panicked["status"], "failed", "{panicked}");
    let why = panicked["message"].as_str().unwrap();
    assert!(
        why.starts_with("panic: planted by ARMCHECK_SURVEY_PANIC for 'arms/grams.urdf'"),
        "{why}"
    );
    // What ran before the panic is kept; nothing after it ran.
    assert_eq!(panicked["checks"]["lint"]["verdict"], "errors");
    assert!(panicked["checks"].get("crosscheck").is_none());
    assert!(panicked.get("info").is_none());
    // The others are surveyed as without the hook.
    assert_eq!(by_file(&rows, "arms/planar_2link.urdf")["status"], "ok");
    assert_eq!(
        by_file(&rows, "refused/no_inertial.urdf")["status"],
        "refused"
    );
}
