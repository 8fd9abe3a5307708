//! Arms from example-robot-data that load elsewhere load here (issue 22,
//! items 6 and 7): inertias are judged after fixed links are merged, lint and
//! the loader apply the one rule, grippers name their branch point, and an
//! empty robot says so. Each case runs the binary on the failing command.

use std::process::{Command, Output};

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn json(args: &[&str], status: i32) -> serde_json::Value {
    let out = armcheck(args);
    assert_eq!(
        out.status.code(),
        Some(status),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn stderr_of(args: &[&str], status: i32) -> String {
    let out = armcheck(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(status), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// The findings of `lint FILE --json` on `link`, as (code, severity).
fn lint_on(file: &str, link: &str) -> Vec<(String, String)> {
    let v = json(&["lint", file, "--json"], 0);
    v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["link"] == link)
        .map(|f| {
            (
                f["code"].as_str().unwrap().to_string(),
                f["severity"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

const TIAGO: &str = "tests/fixtures/erd/tiago.urdf";

#[test]
fn tiago_loads_with_its_antennas_a_warning_in_info_and_lint() {
    let v = json(&["info", TIAGO, "--tip", "arm_tool_link", "--json"], 0);
    assert_eq!(v["dof"], 8);
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("base_antenna_left_link"))
        .collect();
    // Principal moments −3.534856e-8, 3.500846e-8, 9.087010e-8 (1e-6 kg),
    // merged into the base (base_footprint, largest principal moment about 2.25 kg·m²).
    assert_eq!(warnings.len(), 1, "{:?}", v["warnings"]);
    assert!(warnings[0].contains("-3.534856e-8"), "{}", warnings[0]);
    assert!(warnings[0].contains("'base_footprint'"), "{}", warnings[0]);
    assert_eq!(
        lint_on(TIAGO, "base_antenna_left_link"),
        [(
            "inertia.not-positive-definite".to_string(),
            "warning".to_string()
        )]
    );
}

#[test]
fn finger_edu_loads_its_rod_merged_with_the_tip() {
    let file = "tests/fixtures/erd/finger_edu.urdf";
    let v = json(&["info", file, "--json"], 0);
    assert_eq!(v["dof"], 3);
    // The rod (izz = 0) is semi-definite; merged with finger_tip_link it is definite.
    assert_eq!(lint_on(file, "finger_lower_link"), []);
    // Without the tip mass the moving rod alone is refused, by both.
    let text = std::fs::read_to_string(file).unwrap();
    let start = text
        .find("<joint name=\"finger_lower_to_tip_joint\"")
        .unwrap();
    let end = start + text[start..].find("</joint>").unwrap() + "</joint>".len();
    let tip = text.find("<link name=\"finger_tip_link\">").unwrap();
    let tip_end = tip + text[tip..].find("</link>").unwrap() + "</link>".len();
    let mut bare = text[..tip].to_string() + &text[tip_end..start] + &text[end..];
    bare = bare.replace("finger_tip_link", "unused");
    let dir = std::env::temp_dir().join(format!("armcheck-erd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("finger_rod_alone.urdf");
    std::fs::write(&path, bare).unwrap();
    let path = path.to_str().unwrap();
    let err = stderr_of(&["info", path], 1);
    assert!(
        err.contains("'finger_lower_link'") && err.contains("not positive definite"),
        "{err}"
    );
    let v = json(&["lint", path, "--json"], 4);
    let codes: Vec<(&str, &str)> = v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["link"] == "finger_lower_link")
        .map(|f| (f["code"].as_str().unwrap(), f["severity"].as_str().unwrap()))
        .collect();
    assert_eq!(codes, [("inertia.not-positive-definite", "error")]);
}

#[test]
fn so101s_placeholder_frame_is_a_point_mass_not_an_error() {
    let file = "tests/fixtures/erd/so101.urdf";
    // 1e-9 kg and a zero tensor: a point mass, fixed to gripper_link.
    assert_eq!(lint_on(file, "gripper_frame_link"), []);
    let v = json(&["lint", file, "--json"], 0);
    assert_eq!(v["summary"]["errors"], 0);
}

#[test]
fn a_flaw_large_for_its_body_is_still_an_error_in_both() {
    // TIAGo's antenna tensor, 1e-6 kg, fixed to a moving link whose own
    // largest moment is 1e-6 kg·m²: the violation is 3.5e-2 of the body, not tiny.
    let antenna = r#"<inertial><mass value="0.000001"/><inertia ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"/></inertial>"#;
    let text = format!(
        r#"<robot name="r"><link name="base"/>
<link name="arm"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
<link name="antenna">{antenna}</link>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="f" type="fixed"><parent link="arm"/><child link="antenna"/></joint>
</robot>"#
    );
    let dir = std::env::temp_dir().join(format!("armcheck-erd-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("antenna_on_arm.urdf");
    std::fs::write(&path, text).unwrap();
    let path = path.to_str().unwrap();
    let err = stderr_of(&["info", path], 1);
    assert!(
        err.contains("'antenna'") && err.contains("-3.534856e-8"),
        "{err}"
    );
    let v = json(&["lint", path, "--json"], 4);
    assert!(
        v["findings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["link"] == "antenna"
                && f["code"] == "inertia.not-positive-definite"
                && f["severity"] == "error"),
        "{v}"
    );
}

#[test]
fn a_gripper_names_its_branch_point_first_and_it_works_as_tip() {
    let file = "tests/fixtures/erd/panda.urdf";
    let err = stderr_of(&["info", file], 1);
    let branch = err.find("branch at link 'panda_hand'").expect(&err);
    let leaf = err.find("panda_leftfinger").expect(&err);
    assert!(branch < leaf, "{err}");
    assert!(
        err.contains("--tip panda_hand") && err.contains("--lock JOINT=VALUE"),
        "{err}"
    );
    assert!(
        err.contains("\"panda_finger_joint1\", \"panda_finger_joint2\""),
        "{err}"
    );
    let v = json(&["info", file, "--tip", "panda_hand", "--json"], 0);
    assert_eq!(v["dof"], 7);
    let v = json(
        &[
            "info",
            file,
            "--tip",
            "panda_hand",
            "--lock",
            "panda_finger_joint1=0.04",
            "--json",
        ],
        0,
    );
    assert_eq!(v["dof"], 7);
    // TIAGo's four fingertips branch at its palm.
    let err = stderr_of(&["info", TIAGO], 1);
    assert!(err.contains("branch at link 'hand_palm_link'"), "{err}");
}

#[test]
fn an_empty_robot_says_it_has_no_links() {
    let err = stderr_of(&["info", "tests/fixtures/erd/ur3_empty.urdf"], 1);
    assert!(err.contains("no links"), "{err}");
    assert!(!err.contains("cycle"), "{err}");
}

/// TALOS's gripper joints each carry a `<mimic>`: `info` lists them in one
/// warning, not one line a joint (issue 22, item 3).
#[test]
fn mimic_joints_are_warned_about_once() {
    let out = armcheck(&[
        "info",
        "tests/fixtures/erd/talos_full_v2.urdf",
        "--tip",
        "arm_left_7_link",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().filter(|l| l.contains("<mimic>")).collect();
    assert_eq!(lines.len(), 1, "{text}");
    // Six joints of each gripper mimic its driving joint.
    assert!(
        lines[0].contains("<mimic> ignored on 12 joints: 'gripper_left_inner_double_joint', "),
        "{}",
        lines[0]
    );
    let v = json(
        &[
            "info",
            "tests/fixtures/erd/talos_full_v2.urdf",
            "--tip",
            "arm_left_7_link",
            "--json",
        ],
        0,
    );
    let mimic = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w.as_str().unwrap().contains("<mimic>"))
        .count();
    assert_eq!(mimic, 1, "{v}");
}
