//! `armcheck diff robot.urdf robot.xml`: armcheck's reading of a URDF against
//! MuJoCo's reading of an MJCF of the same arm (feature `mujoco`), and the
//! clear error without the feature.
//!
//! The MJCF is written here from the URDF by a converter independent of
//! both readers (urdf-rs parses, this file writes MJCF by the URDF spec:
//! fixed-axis rpy is MJCF `eulerseq="XYZ"`), so agreement says that
//! armcheck's URDF reading, the converter and MuJoCo's MJCF reading agree.

mod common;

use std::fmt::Write;

/// An MJCF document of the URDF `text`: one body per link (body frame = link
/// frame), a hinge or slide per moving joint, none per fixed joint (a
/// welded child body). `edit(joint, &mut mass, &mut axis)` plants a cause;
/// names get `prefix`.
fn mjcf(text: &str, prefix: &str, edit: &Edit) -> String {
    let robot = urdf_rs::read_from_string(text).unwrap();
    let root = robot
        .links
        .iter()
        .find(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .unwrap();
    let mut out = String::from(
        "<mujoco model=\"converted\">\n<compiler angle=\"radian\" eulerseq=\"XYZ\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>\n<worldbody>\n",
    );
    body(&robot, &root.name, None, prefix, edit, &mut out);
    out += "</worldbody>\n</mujoco>\n";
    out
}

/// Plants a cause: `edit(joint, &mut mass, &mut axis)` for the body a joint moves.
type Edit = dyn Fn(&str, &mut f64, &mut [f64; 3]);

fn triple(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn body(
    robot: &urdf_rs::Robot,
    link: &str,
    joint: Option<&urdf_rs::Joint>,
    prefix: &str,
    edit: &Edit,
    out: &mut String,
) {
    let l = robot.links.iter().find(|l| l.name == link).unwrap();
    let mut mass = l.inertial.mass.value;
    let mut axis = joint.map_or([0.0, 0.0, 1.0], |j| *j.axis.xyz);
    if let Some(j) = joint {
        edit(&j.name, &mut mass, &mut axis);
    }
    let (pos, rpy) = joint.map_or(([0.0; 3], [0.0; 3]), |j| (*j.origin.xyz, *j.origin.rpy));
    writeln!(
        out,
        "<body name=\"{prefix}{link}\" pos=\"{}\" euler=\"{}\">",
        triple(&pos),
        triple(&rpy)
    )
    .unwrap();
    if let Some(j) = joint {
        use urdf_rs::JointType as T;
        let kind = match j.joint_type {
            T::Revolute | T::Continuous => Some("hinge"),
            T::Prismatic => Some("slide"),
            _ => None,
        };
        if let Some(kind) = kind {
            let range = if matches!(j.joint_type, T::Continuous) {
                String::new()
            } else {
                format!(" range=\"{} {}\"", j.limit.lower, j.limit.upper)
            };
            let (damping, friction) = j
                .dynamics
                .as_ref()
                .map_or((0.0, 0.0), |d| (d.damping, d.friction));
            writeln!(
                out,
                "<joint name=\"{prefix}{}\" type=\"{kind}\" axis=\"{}\"{range} damping=\"{damping}\" frictionloss=\"{friction}\"/>",
                j.name,
                triple(&axis)
            )
            .unwrap();
        }
    }
    // MJCF's fullinertia is in the body frame: turn the URDF's inertial frame.
    let i = &l.inertial.inertia;
    let local = nalgebra::Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let [r, p, y] = *l.inertial.origin.rpy;
    let turn = nalgebra::Rotation3::from_euler_angles(r, p, y);
    let t = turn * local * turn.transpose();
    if mass > 0.0 {
        writeln!(
            out,
            "<inertial pos=\"{}\" mass=\"{mass}\" fullinertia=\"{} {} {} {} {} {}\"/>",
            triple(&l.inertial.origin.xyz),
            t[(0, 0)],
            t[(1, 1)],
            t[(2, 2)],
            t[(0, 1)],
            t[(0, 2)],
            t[(1, 2)]
        )
        .unwrap();
    }
    for child in robot.joints.iter().filter(|j| j.parent.link == link) {
        body(robot, &child.child.link, Some(child), prefix, edit, out);
    }
    out.push_str("</body>\n");
}

fn shipped(name: &str) -> (String, String) {
    let path = format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    (path, text)
}

fn armcheck(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

/// `diff --json A B extra…`: exit code and the JSON document.
#[cfg(feature = "mujoco")]
fn diff(a: &str, b: &std::path::Path, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let mut args = vec!["diff", a, b.to_str().unwrap(), "--json", "--tol", "1e-9"];
    args.extend_from_slice(extra);
    let out = armcheck(&args);
    let v = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| {
        panic!(
            "no JSON (exit {:?}): {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code(), v)
}

fn no_edit(_: &str, _: &mut f64, _: &mut [f64; 3]) {}

#[cfg(feature = "mujoco")]
#[test]
fn an_mjcf_of_each_arm_agrees_with_its_urdf() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "ur5.urdf",
        "test_rotated_inertials.urdf",
        "puma560.urdf",
        "planar_2link.urdf",
    ] {
        let (path, text) = shipped(name);
        let b = dir.path().join(name.replace(".urdf", ".xml"));
        std::fs::write(&b, mjcf(&text, "", &no_edit)).unwrap();
        // Two f64 readers of the same numbers: 1e-9 leaves room for
        // rounding only (a planted cause below is 1e-2 or more).
        let (code, v) = diff(&path, &b, &[]);
        assert_eq!(
            (code, &v["agree"]),
            (Some(0), &serde_json::json!(true)),
            "{name}: {}",
            v["first_divergence"]
        );
        assert!(
            v["b"].as_str().unwrap().starts_with("mujoco "),
            "{}",
            v["b"]
        );
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn a_cause_planted_in_the_mjcf_is_found_at_its_body() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    let (path, text) = shipped("ur5.urdf");
    // (what, the edit, the body, quantity and cause diff must name)
    let cases: [(&str, &Edit, &str, &str, &str); 2] = [
        (
            "mass",
            &|j, m, _| {
                if j == "elbow_joint" {
                    *m *= 1.1;
                }
            },
            "forearm_link",
            "mass",
            "unknown",
        ),
        (
            "axis",
            &|j, _, a| {
                if j == "wrist_2_joint" {
                    *a = a.map(|x| -x);
                }
            },
            "wrist_2_link",
            "axis",
            "axis-sign",
        ),
    ];
    for (what, edit, body, quantity, cause) in cases {
        let b = dir.path().join(format!("ur5_{what}.xml"));
        std::fs::write(&b, mjcf(&text, "", edit)).unwrap();
        let (code, v) = diff(&path, &b, &[]);
        assert_eq!(code, Some(3), "{what}: {v}");
        let d = &v["first_divergence"];
        assert_eq!(
            (&d["body"], &d["quantity"], &d["cause"]),
            (
                &serde_json::json!(body),
                &serde_json::json!(quantity),
                &serde_json::json!(cause)
            ),
            "{what}: {d}"
        );
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn mjcf_names_are_matched_through_map() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    let (path, text) = shipped("test_rotated_inertials.urdf");
    let b = dir.path().join("renamed.xml");
    std::fs::write(&b, mjcf(&text, "b_", &no_edit)).unwrap();
    let maps: Vec<String> = ["joint_a", "joint_b", "joint_c"]
        .iter()
        .map(|j| format!("--map={j}=b_{j}"))
        .collect();
    let maps: Vec<&str> = maps.iter().map(String::as_str).collect();
    let (code, v) = diff(&path, &b, &maps);
    assert_eq!(code, Some(0), "{}", v["first_divergence"]);
    assert_eq!(
        v["bodies"][0]["name_b"],
        serde_json::json!("b_link_a"),
        "{v}"
    );
    // Without the map, A's joint has no counterpart: an error (exit 1).
    let out = armcheck(&["diff", &path, b.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("joint_a"));
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn an_mjcf_without_the_feature_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let (path, text) = shipped("planar_2link.urdf");
    let b = dir.path().join("planar.xml");
    std::fs::write(&b, mjcf(&text, "", &no_edit)).unwrap();
    let out = armcheck(&["diff", &path, b.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--features mujoco") && err.contains("MJCF"),
        "{err}"
    );
}
