//! Regression tests of issue 23 items 7–12 and issue 22 items 9–10: runs that
//! never settle, false relations, numbers that print with sense, results
//! that overflow, and messages that say what happened.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ARM: &str = "urdf/spherical_arm.urdf";
const PLANAR: &str = "urdf/planar_2link.urdf";

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A fresh folder under the target directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The longest run of digits in `text` (a number printed without sense has 40).
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// Issue 23 item 7: with no run settling (0.3 s), reproduce used to fail on
/// the trade-off figure (`x[0] is not finite`) after all runs; now the
/// figure is written and names the points it could not draw.
#[test]
fn reproduce_with_runs_that_never_settle_writes_every_figure() {
    let dir = scratch("reproduce_short");
    let out_dir = dir.join("out");
    let out = armcheck(&[
        "reproduce",
        "--duration",
        "0.3",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(out_dir.join("tradeoff.svg")).unwrap();
    assert!(
        svg.contains("not drawn (never settled within the run), LQR"),
        "the figure says which LQR runs never settled"
    );
    assert!(svg.contains("ω = 2.72"), "and names them: {svg:.2000}");
}

/// Issue 23 item 7: options that cannot work are refused before any run.
#[test]
fn reproduce_refuses_a_run_shorter_than_a_step_before_running() {
    let dir = scratch("reproduce_step");
    let out_dir = dir.join("out");
    let started = std::time::Instant::now();
    let out = armcheck(&[
        "reproduce",
        "--dt",
        "0.5",
        "--duration",
        "0.1",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("a run of 0.1 s is shorter than one step of dt = 0.5 s"),
        "{}",
        stderr(&out)
    );
    // The 52 runs take seconds; the refusal comes after the audit only.
    assert!(started.elapsed().as_secs_f64() < 20.0);
    assert!(!out_dir.exists(), "no output set is left");
}

/// Issue 22 item 9: the trade-off plot labels its ticks below 100 N·m (in
/// 1.5 s the settled points span about 32 to 680 N·m).
#[test]
fn tradeoff_ticks_are_labelled_below_100_nm() {
    let dir = scratch("reproduce_ticks");
    let out_dir = dir.join("out");
    let out = armcheck(&[
        "reproduce",
        "--duration",
        "1.5",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(out_dir.join("tradeoff.svg")).unwrap();
    let labels: Vec<&str> = svg
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next())
        .map(str::trim)
        .collect();
    for tick in ["50", "100", "200", "500"] {
        assert!(labels.contains(&tick), "tick {tick} missing: {labels:?}");
    }
}

/// Issue 23 item 8: a constant offset of 1 is wrong wherever the terms are
/// of order 1, however large they grow elsewhere.
#[test]
fn false_relations_are_wrong() {
    let dir = scratch("false_relations");
    let file = dir.join("false.toml");
    std::fs::write(
        &file,
        r#"
[ik]
target = ["X", "Y", "Z"]
frame = "tip"
q_lower = [-3.13, -3.13, 0.02]
q_upper = [3.13, 3.13, 3.12]

[[item]]
id = "exp"
term = "relation"
expr = "exp(10*q1) + 1 = exp(10*q1)"

[[item]]
id = "tan"
term = "relation"
expr = "tan(q1)^9 + 1 = tan(q1)^9"

[[item]]
id = "same"
term = "relation"
expr = "exp(10*q1) + 1 = 1 + exp(10*q1)"
"#,
    )
    .unwrap();
    let out = armcheck(&[
        "audit",
        ARM,
        "--equations",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let verdict = |id: &str| {
        report["items"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["id"] == id)
            .unwrap()["verdict"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(verdict("exp"), "wrong");
    assert_eq!(verdict("tan"), "wrong");
    // The control: the same terms, truly equal, still hold.
    assert_eq!(verdict("same"), "holds");
}

/// A copy of the planar arm with link 1 of 1e40 kg (inertia scaled with it).
fn heavy_arm(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(PLANAR)
        .unwrap()
        .replace(r#"<mass value="2.0"/>"#, r#"<mass value="1e40"/>"#)
        .replace("4.1666666666666664e-04", "4e35")
        .replace(
            r#"iyy="0.041666666666666664" iyz="0" izz="0.041666666666666664""#,
            r#"iyy="4e37" iyz="0" izz="4e37""#,
        );
    let path = dir.join("heavy.urdf");
    std::fs::write(&path, text).unwrap();
    path
}

/// Issue 23 item 9: info, lint, ik and simulate print six significant
/// digits, with exponents, never 40 digits.
#[test]
fn numbers_print_with_sense() {
    let dir = scratch("numbers");
    let heavy = heavy_arm(&dir);
    let heavy = heavy.to_str().unwrap();
    let info = armcheck(&["info", heavy]);
    assert!(info.status.success(), "{}", stderr(&info));
    assert!(
        stdout(&info).contains("moving mass 1e40 kg"),
        "{}",
        stdout(&info)
    );
    let lint = armcheck(&["lint", heavy]);
    for (what, text) in [
        ("info", stdout(&info)),
        ("lint", stdout(&lint) + &stderr(&lint)),
    ] {
        assert!(longest_digit_run(&text) <= 8, "{what}: {text}");
    }
    let ik = armcheck(&["ik", ARM, "--target", "1e30,0,1e30"]);
    assert_eq!(ik.status.code(), Some(1));
    assert!(
        stderr(&ik).contains("target (1e30, 0, 1e30) m"),
        "{}",
        stderr(&ik)
    );
    assert!(longest_digit_run(&stderr(&ik)) <= 8, "{}", stderr(&ik));
    let sim = armcheck(&[
        "simulate",
        ARM,
        "--from",
        "0,0,0",
        "--to",
        "0.1,0.1,0.1",
        "--dt",
        "0.5",
        "--duration",
        "1e7",
        "--controller",
        "lqr",
        "--plant",
        "analytic",
    ]);
    // A step too long for the loop is shortened (issue 22), so the failure
    // left to format is a run too long for the stable step.
    assert_eq!(sim.status.code(), Some(1));
    assert!(
        stderr(&sim)
            .contains("and 1e7 s at that dt takes 1.182e11 steps, more than the 1e8 allowed"),
        "{}",
        stderr(&sim)
    );
    assert!(longest_digit_run(&stderr(&sim)) <= 8, "{}", stderr(&sim));
}

/// Issue 23 item 11: a target 1000× beyond reach asks about millimetres.
#[test]
fn ik_far_beyond_reach_asks_about_millimetres() {
    for arm in [ARM, PLANAR] {
        let out = armcheck(&["ik", arm, "--target", "900,0,1"]);
        assert_eq!(out.status.code(), Some(1));
        assert!(
            stderr(&out).contains("were these millimetres?"),
            "{arm}: {}",
            stderr(&out)
        );
    }
}

/// Issue 23 item 10: a result that overflows is an error naming the model,
/// the term and the input, with exit 1, for every model (Rapier gave 0).
#[test]
fn overflowing_results_are_errors() {
    for model in ["all", "recursive", "rapier", "lagrange-euler"] {
        let out = armcheck(&[
            "dynamics",
            ARM,
            "--q",
            "0.3,0.2,0.1",
            "--qd",
            "1e200,1e200,1e200",
            "--model",
            model,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(1), "{model}: {}", stdout(&out));
        let e = stderr(&out);
        assert!(e.contains("bias C(q, q̇)q̇ is not finite"), "{model}: {e}");
        assert!(e.contains("q̇ = [1e200, 1e200, 1e200]"), "{model}: {e}");
        if model != "all" {
            assert!(e.contains(&format!("model '{model}'")), "{e}");
        }
        assert!(!stdout(&out).contains("null"), "{}", stdout(&out));
    }
    // A large but representable input still gives terms.
    let out = armcheck(&["dynamics", ARM, "--q", "0.3,0.2,0.1", "--qd", "1e100,0,0"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// Issue 23 item 12: `dynamics --model all` on a 1,000-joint chain finishes,
/// skipping (and saying so) the models that cannot (Lagrange–Euler, Rapier).
#[test]
fn dynamics_of_a_thousand_joints_finishes() {
    const JOINTS: usize = 1000;
    let dir = scratch("chain1000");
    let mut urdf = String::from("<robot name=\"chain1000\"><link name=\"l0\"/>");
    for i in 1..=JOINTS {
        let axis = if i % 2 == 1 { "0 0 1" } else { "0 1 0" };
        urdf += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0.1 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>",
            i - 1
        );
    }
    urdf += "</robot>";
    let path = dir.join("chain1000.urdf");
    std::fs::write(&path, urdf).unwrap();
    let q = vec!["0.1"; JOINTS].join(",");
    let started = std::time::Instant::now();
    let out = armcheck(&[
        "dynamics",
        path.to_str().unwrap(),
        "--q",
        &q,
        "--model",
        "all",
        "--json",
    ]);
    let seconds = started.elapsed().as_secs_f64();
    assert!(out.status.success(), "{}", stderr(&out));
    // The issue's bound (about 1 s of CPU on this machine's cores).
    assert!(seconds < 30.0, "{seconds} s");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let models = &report["models"];
    assert_eq!(models["recursive"]["M"].as_array().unwrap().len(), JOINTS);
    for skipped in ["rapier", "lagrange-euler", "closed-form"] {
        assert_eq!(models[skipped]["available"], false, "{skipped}");
    }
    let reason = models["rapier"]["reason"].as_str().unwrap();
    assert!(reason.contains("skipped above 256"), "{reason}");
    // The reason does not repeat the model's name (issue 22 item 10).
    assert!(!reason.contains("model 'rapier'"), "{reason}");
}

/// Issue 23 item 11: a model left out of this build says so.
#[test]
fn a_model_not_built_in_says_so() {
    if cfg!(feature = "mujoco") {
        return;
    }
    let out = armcheck(&["dynamics", ARM, "--q", "0.1,0.2,0.3", "--model", "mujoco"]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("model 'mujoco' is not built in"), "{e}");
    assert!(!e.contains("no dynamics model is called"), "{e}");
}

/// Issue 23 item 11: the audit refuses duplicate ids, a parameter named
/// like a joint variable, and a requirement that is never a number.
#[test]
fn audit_refuses_ambiguous_files() {
    let dir = scratch("audit_files");
    let cases = [
        (
            "dup",
            "[[item]]\nid = \"a\"\nterm = \"G[1]\"\nexpr = \"0\"\n\n[[item]]\nid = \"a\"\nterm = \"G[2]\"\nexpr = \"0\"\n",
            "the id is used by an earlier item",
        ),
        (
            "q2",
            "[parameters]\nq2 = \"mass(body 2)\"\n\n[[item]]\nid = \"a\"\nterm = \"G[1]\"\nexpr = \"q2\"\n",
            "named like a joint variable",
        ),
        (
            "nan",
            "[ik]\ntarget = [\"X\", \"Y\", \"Z\"]\nframe = \"tip\"\nq_lower = [-3, -3, 0.1]\nq_upper = [3, 3, 3]\nrequire = \"0/0\"\n\n[[item]]\nid = \"a\"\nterm = \"relation\"\nexpr = \"q1 = q1\"\n",
            "require is never positive",
        ),
    ];
    for (name, text, culprit) in cases {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = armcheck(&["audit", ARM, "--equations", file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{name}: {}", stdout(&out));
        assert!(stderr(&out).contains(culprit), "{name}: {}", stderr(&out));
    }
}

/// Issue 23 item 11: an error about `--out` names the folder, not the URDF.
#[test]
fn output_errors_are_not_prefixed_with_the_urdf() {
    let dir = scratch("out_file");
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let out = armcheck(&[
        "simulate",
        ARM,
        "--from",
        "0,0,0.5",
        "--to",
        "0.1,0.1,0.6",
        "--duration",
        "0.01",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(!e.contains("spherical_arm.urdf"), "{e}");
}
