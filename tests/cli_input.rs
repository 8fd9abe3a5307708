//! Bad input on the command line: each case runs the binary and asserts the
//! exit status and the culprit named in the message (issue 11's regressions).

use std::io::Read;
use std::process::{Command, Stdio};

mod common;
use common::{armcheck, text};

fn assert_fails(args: &[&str], status: i32, culprit: &str) {
    let out = armcheck(args);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(status), "{args:?}: {all}");
    assert!(all.contains(culprit), "{args:?}: '{culprit}' not in: {all}");
    assert!(!all.contains("panicked"), "{args:?}: {all}");
}

const MOVE: [&str; 6] = [
    "simulate",
    "urdf/planar_2link.urdf",
    "--from",
    "0,0",
    "--to",
    "0.1,0.1",
];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    MOVE.iter().copied().chain(extra.iter().copied()).collect()
}

#[test]
fn negative_and_non_finite_options_are_refused_by_name() {
    assert_fails(&with(&["--dt", "-1e-4"]), 2, "must be positive");
    assert_fails(&with(&["--duration", "nan"]), 2, "'--duration <DURATION>'");
    assert_fails(&["crosscheck", "urdf/ur5.urdf", "--tol", "inf"], 2, "--tol");
    assert_fails(
        &["crosscheck", "urdf/ur5.urdf", "--states", "0"],
        2,
        "0 states",
    );
    assert_fails(&["audit", "--states", "1e12"], 2, "from 1 to 1000000");
    assert_fails(
        &["info", "urdf/ur5.urdf", "--lock", "finger=NaN"],
        2,
        "'NaN' is not a finite number",
    );
}

#[test]
fn an_over_long_run_is_refused_before_it_starts() {
    // 1e9 s at 1e-4 s is 1e13 steps (days of work): refused with the number.
    assert_fails(&with(&["--duration", "1e9"]), 1, "takes 1e13 steps");
    assert_fails(
        &with(&["--dt", "1e-300"]),
        1,
        "at most 100000000 are allowed",
    );
    assert_fails(&with(&["--every", "0"]), 2, "--every");
    assert_fails(&with(&["--every", "-3"]), 2, "--every");
}

#[test]
fn simulate_streams_every_nth_sample_to_its_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let mut args = with(&[
        "--plant",
        "analytic",
        "--controller",
        "lqr",
        "--duration",
        "0.5",
        "--every",
        "50",
    ]);
    let path = out_dir.to_str().unwrap();
    args.extend(["--out", path]);
    let out = armcheck(&args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let csv = std::fs::read_to_string(out_dir.join("run_analytic_lqr.csv")).unwrap();
    // 0.5 s at 1e-4 s: samples 0..=5000, of which 0, 50, …, 5000 are written.
    assert_eq!(csv.lines().count(), 1 + 101);
    assert!(csv.lines().last().unwrap().starts_with("0.5,"), "{csv}");
    assert!(out_dir.join("lqr_response.svg").exists());
}

#[test]
fn argument_errors_under_json_are_one_json_document() {
    let out = armcheck(&with(&["--dt", "-1", "--json"]));
    assert_eq!(out.status.code(), Some(2));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let message = doc["error"].as_str().unwrap();
    assert!(
        message.contains("--dt") && message.contains("must be positive"),
        "{message}"
    );
}

#[test]
fn errors_after_loading_name_the_file() {
    assert_fails(
        &["audit", "urdf/ur5.urdf"],
        1,
        "urdf/ur5.urdf: give --equations FILE",
    );
    // The LQR of a goal the paper's IK cannot reach: the message names the URDF.
    assert_fails(
        &["lqr", "urdf/spherical_arm.urdf", "--goal", "5,0,0"],
        1,
        "urdf/spherical_arm.urdf",
    );
}

#[test]
fn a_step_too_long_for_the_loop_is_shortened_and_said() {
    // Stiff weights on the planar arm put a pole at 216 /s; dt = 1e-2 s cannot
    // resolve it (Rapier's step ran away within 0.1 s, which was an error):
    // the step is shortened to 0.5/|λ| and the output says so (issue 22).
    let out = armcheck(&with(&[
        "--q-diag",
        "1e6,1e6,1,1",
        "--dt",
        "1e-2",
        "--duration",
        "1",
        "--plant",
        "rapier",
        "--controller",
        "lqr",
    ]));
    let all = text(&out);
    assert_eq!(out.status.code(), Some(0), "{all}");
    assert!(
        all.contains("dt 0.01 s → 2.319e-3 s: the lqr's fastest closed-loop pole is 2.156e2 /s"),
        "{all}"
    );
}

#[test]
fn output_failures_are_reported_not_panics() {
    let full = std::fs::File::create("/dev/full");
    if let Ok(full) = full {
        let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
            .args(["info", "urdf/ur5.urdf"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write the output"));
    }
    // A reader that closes the pipe at once: a quiet exit, no panic.
    let mut child = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["audit", "--json", "--states", "200"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn help_shows_numbers_as_written_and_completions_exist() {
    let help = text(&armcheck(&["crosscheck", "--help"]));
    assert!(help.contains("[default: 1e-9]"), "{help}");
    let bash = armcheck(&["completions", "bash"]);
    assert_eq!(bash.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&bash.stdout).contains("_armcheck()"));
}

#[test]
fn a_truncated_urdf_is_placed_where_it_ends() {
    let dir = tempfile::tempdir().unwrap();
    let whole = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/spherical_arm.urdf"),
    )
    .unwrap();
    // Cut inside an element, then after a whole element (an unclosed root).
    let inside = whole.match_indices("<inertia ").nth(1).unwrap().0 + 10;
    let after_link = whole.find("</link>").unwrap() + "</link>".len();
    for cut in [inside, after_link] {
        let head = &whole[..cut];
        let line = head.matches('\n').count() + 1;
        let start = head.rfind('\n').map_or(0, |n| n + 1);
        let column = head[start..].chars().count() + 1;
        let path = dir.path().join("cut.urdf");
        std::fs::write(&path, head).unwrap();
        let place =
            format!("cut.urdf:{line}:{column}: malformed XML: the file ends inside the document");
        for command in ["info", "lint"] {
            let out = armcheck(&[command, path.to_str().unwrap()]);
            let all = text(&out);
            assert_eq!(out.status.code(), Some(1), "{all}");
            assert!(all.contains(&place), "'{place}' not in: {all}");
        }
    }
}

#[test]
fn derive_refuses_an_unknown_format_with_the_accepted_list() {
    let out = armcheck(&["derive", "urdf/planar_2link.urdf", "--format", "yaml"]);
    let all = text(&out);
    assert_ne!(out.status.code(), Some(0), "{all}");
    assert!(all.contains("toml, latex or markdown, not 'yaml'"), "{all}");
}

#[test]
fn an_echoed_value_is_cut_to_an_excerpt() {
    let dir = tempfile::tempdir().unwrap();
    // 8 MB values: an unterminated string (toml's own message repeats the
    // line twice), a parameter binding, an item id, a term.
    let big = "x".repeat(8 << 20);
    let cases = [
        format!("[[item]]\nid = \"a\"\nterm = \"M[1,1]\"\nexpr = \"{big}\n"),
        format!(
            "[parameters]\nm1 = \"{big}\"\n[[item]]\nid = \"a\"\nterm = \"M[1,1]\"\nexpr = \"m1\"\n"
        ),
        format!("[[item]]\nid = \"{big}\"\nterm = \"M[9,9]\"\nexpr = \"1\"\n"),
        format!("[[item]]\nid = \"a\"\nterm = \"{big}\"\nexpr = \"1\"\n"),
    ];
    for (k, case) in cases.iter().enumerate() {
        let path = dir.path().join(format!("e{k}.toml"));
        std::fs::write(&path, case).unwrap();
        let out = armcheck(&[
            "audit",
            "urdf/spherical_arm.urdf",
            "--equations",
            path.to_str().unwrap(),
        ]);
        let all = text(&out);
        assert_eq!(out.status.code(), Some(1), "case {k}");
        // The message names the file and, quoting, at most 120 characters
        // of the value and its length.
        assert!(all.len() < 1000, "case {k}: {} bytes", all.len());
        assert!(all.contains(&format!("e{k}.toml")), "case {k}: {all}");
        if k > 0 {
            assert!(
                all.contains(&format!("{}… (8388608 characters)", "x".repeat(120))),
                "case {k}: {all}"
            );
        }
    }
    // A URDF's names are quoted the same way.
    let name = "n".repeat(1 << 20);
    let urdf = dir.path().join("name.urdf");
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="r"><link name="base"/><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="j" type="revolute"><parent link="{name}"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        ),
    )
    .unwrap();
    let out = armcheck(&["info", urdf.to_str().unwrap()]);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(1), "{}", &all[..all.len().min(500)]);
    assert!(all.len() < 1000, "{} bytes", all.len());
    assert!(all.contains("(1048576 characters)"), "{all}");
}

#[test]
fn arm_weights_that_f64_cannot_hold_name_the_links() {
    let dir = tempfile::tempdir().unwrap();
    let whole = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/spherical_arm.urdf"),
    )
    .unwrap();
    // link2's mass (the second <mass>) at 1e308 kg and at 1e100 kg: R =
    // M(q*)⁻² then has a condition number of order 1e200 or beyond.
    let second = whole.match_indices("<mass value=\"").nth(1).unwrap().0;
    let end = second + whole[second..].find("\"/>").unwrap();
    for mass in ["1e308", "1e100"] {
        let heavy = format!("{}<mass value=\"{mass}{}", &whole[..second], &whole[end..]);
        let path = dir.path().join("heavy.urdf");
        std::fs::write(&path, heavy).unwrap();
        let out = armcheck(&["crosscheck", path.to_str().unwrap(), "--states", "2"]);
        let all = text(&out);
        assert_eq!(out.status.code(), Some(1), "{all}");
        assert!(
            all.contains(&format!("to {mass} kg (link 'link2')"))
                && all.contains("from 2.5 kg (link 'link1')")
                && all.contains("R = M(q*)⁻²"),
            "{all}"
        );
        assert!(!all.contains("R is not positive definite"), "{all}");
    }
}
