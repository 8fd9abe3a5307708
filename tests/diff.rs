//! `armcheck diff`: each cause planted in one body of a test-written arm is
//! found at that body, and two readings of one file agree.

use armcheck::diff::{self, Cause, Described, NameMap, States, read_urdf};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{UnitQuaternion, Vector3};

/// One joint and the link it carries, as the test writes them.
#[derive(Clone)]
struct Part {
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: [f64; 2],
    damping: f64,
    mass: f64,
    com: [f64; 3],
    com_rpy: [f64; 3],
    /// ixx, iyy, izz, ixy, ixz, iyz
    inertia: [f64; 6],
}

/// A 4-joint arm; link 2 carries a payload on a turned fixed joint.
#[derive(Clone)]
struct TestArm {
    parts: Vec<Part>,
    payload_rpy: [f64; 3],
}

fn v(a: [f64; 3]) -> String {
    format!("{} {} {}", a[0], a[1], a[2])
}

impl TestArm {
    fn new() -> Self {
        let part = |k: f64| Part {
            xyz: [0.02 * k, -0.01, 0.25],
            rpy: [0.2 + 0.1 * k, -0.3, 0.4 - 0.05 * k],
            axis: if k as i32 % 2 == 0 {
                [0.0, 0.0, 1.0]
            } else {
                [0.0, 1.0, 0.0]
            },
            limits: [-2.0 + 0.1 * k, 2.5 - 0.1 * k],
            damping: 0.05 * (k + 1.0),
            mass: 2.0 - 0.3 * k,
            com: [0.01, 0.02 * k, 0.1],
            com_rpy: [0.3, -0.2 + 0.1 * k, 0.5],
            inertia: [0.02, 0.018 - 0.002 * k, 0.01, 0.001, -0.0005, 0.0007],
        };
        TestArm {
            parts: (0..4).map(|k| part(f64::from(k))).collect(),
            payload_rpy: [0.6, 0.4, -0.7],
        }
    }

    fn urdf(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<robot name=\"test4\">\n<link name=\"base\"/>\n",
        );
        for (i, p) in self.parts.iter().enumerate() {
            let parent = if i == 0 {
                "base".to_string()
            } else {
                format!("link{i}")
            };
            let [ixx, iyy, izz, ixy, ixz, iyz] = p.inertia;
            s += &format!(
                "<link name=\"link{n}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{}\"/>\
                 <inertia ixx=\"{ixx}\" iyy=\"{iyy}\" izz=\"{izz}\" ixy=\"{ixy}\" ixz=\"{ixz}\" iyz=\"{iyz}\"/></inertial></link>\n\
                 <joint name=\"j{n}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"link{n}\"/>\
                 <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/><limit lower=\"{}\" upper=\"{}\" effort=\"50\" velocity=\"2\"/>\
                 <dynamics damping=\"{}\"/></joint>\n",
                v(p.com),
                v(p.com_rpy),
                p.mass,
                v(p.xyz),
                v(p.rpy),
                v(p.axis),
                p.limits[0],
                p.limits[1],
                p.damping,
                n = i + 1,
            );
        }
        s += &format!(
            "<link name=\"payload\"><inertial><origin xyz=\"0.05 0.02 0.03\" rpy=\"0 0 0\"/><mass value=\"0.8\"/>\
             <inertia ixx=\"0.003\" iyy=\"0.002\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"payload_mount\" type=\"fixed\"><parent link=\"link2\"/><child link=\"payload\"/>\
             <origin xyz=\"0.1 0 0.05\" rpy=\"{}\"/></joint>\n</robot>\n",
            v(self.payload_rpy)
        );
        s
    }
}

fn rpy_of(q: UnitQuaternion<f64>) -> [f64; 3] {
    let (r, p, y) = q.euler_angles();
    [r, p, y]
}

fn fixed_axis(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// B = A with `cause` planted at part `p` (0-based; the body is link{p+1}).
fn plant(cause: Cause, p: usize) -> TestArm {
    let mut b = TestArm::new();
    let part = &mut b.parts[p];
    match cause {
        Cause::RpyConvention => {
            let r = part.rpy;
            let intrinsic = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r[0])
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), r[1])
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r[2]);
            part.rpy = rpy_of(intrinsic);
        }
        Cause::InertialRotationDropped => part.com_rpy = [0.0; 3],
        Cause::AxisSign => part.axis = part.axis.map(|x| -x),
        Cause::JointZeroOffset => {
            let axis = nalgebra::Unit::new_normalize(Vector3::from(part.axis));
            part.rpy = rpy_of(fixed_axis(part.rpy) * UnitQuaternion::from_axis_angle(&axis, 0.3));
        }
        Cause::FixedJointMerge => b.payload_rpy = [0.0; 3],
        Cause::DegreesRadians => part.limits = part.limits.map(f64::to_degrees),
        Cause::DampingDefault => part.damping = diff::causes::RAPIER_DEFAULT_DAMPING,
        Cause::DampingChanged => part.damping = 0.0,
        Cause::Armature | Cause::Unknown => unreachable!("planted through the reading"),
        Cause::MasslessInertiaDropped => unreachable!("planted on a massless link: its own test"),
    }
    b
}

fn load(text: &str, name: &str) -> ArmModel {
    ArmModel::from_urdf_str(text, name, &LoadOptions::default()).expect("the test arm loads")
}

fn diff_pair(
    a_text: &str,
    b_reading: &diff::Reading,
    model: &ArmModel,
    states: &States,
) -> diff::DiffReport {
    let options = LoadOptions::default();
    let urdf = armcheck::model::UrdfDocument::parse(a_text, "a.urdf")
        .unwrap()
        .robot()
        .unwrap();
    let a = Described {
        urdf: &urdf,
        model,
        options: &options,
    };
    // 1e-6: the planted changes are 1e-2 or more; the two readers' rounding is 1e-15.
    diff::diff(&a, b_reading, states, &NameMap::default(), 1e-6).unwrap()
}

#[test]
fn each_planted_cause_is_found_at_its_body() {
    let a_text = TestArm::new().urdf();
    let a = load(&a_text, "A");
    let states = States::sample(&a, 8, 3);
    let planted = [
        (Cause::RpyConvention, 1),
        (Cause::InertialRotationDropped, 2),
        (Cause::AxisSign, 3),
        (Cause::JointZeroOffset, 2),
        (Cause::FixedJointMerge, 1),
        (Cause::DegreesRadians, 1),
        (Cause::DampingDefault, 2),
        (Cause::DampingChanged, 3),
    ];
    for (cause, p) in planted {
        let b_model = load(&plant(cause, p).urdf(), "B");
        let b = read_urdf(&b_model, &states.states).unwrap();
        let report = diff_pair(&a_text, &b, &a, &states);
        let d = report
            .first_divergence
            .as_ref()
            .unwrap_or_else(|| panic!("{cause:?}: no divergence"));
        assert!(!report.agree);
        assert_eq!(
            (d.body.as_str(), d.cause),
            (format!("link{}", p + 1).as_str(), cause),
            "planted {cause:?} at link{}: found {} ({}), tried {:?}",
            p + 1,
            d.body,
            d.quantity,
            d.tried
        );
    }
}

#[test]
fn another_mass_com_or_inertia_is_listed_with_cause_unknown() {
    // A cause that would only restate the quantity is "unknown".
    let a_text = TestArm::new().urdf();
    let a = load(&a_text, "A");
    let states = States::sample(&a, 8, 3);
    let mut b_arm = TestArm::new();
    b_arm.parts[0].mass *= 1.5;
    b_arm.parts[3].com[1] += 0.03;
    let b_model = load(&b_arm.urdf(), "B");
    let b = read_urdf(&b_model, &states.states).unwrap();
    let report = diff_pair(&a_text, &b, &a, &states);
    let d = report.first_divergence.as_ref().unwrap();
    assert_eq!(
        (d.body.as_str(), d.quantity, d.cause),
        ("link1", "mass", Cause::Unknown)
    );
    // Both planted bodies are listed, in body order, link4's com among them.
    let listed: Vec<(&str, &str)> = report
        .divergences
        .iter()
        .map(|d| (d.body.as_str(), d.quantity))
        .collect();
    assert_eq!(listed.first(), Some(&("link1", "mass")), "{listed:?}");
    assert!(listed.contains(&("link4", "com")), "{listed:?}");
    assert!(
        report
            .divergences
            .iter()
            .filter(|d| d.body == "link4" && d.quantity == "com")
            .all(|d| d.cause == Cause::Unknown)
    );
}

#[test]
fn a_massless_links_inertia_dropped_by_b_is_named() {
    // bolt's FL_FOOT (example-robot-data): mass 0 and a nonzero inertia on a
    // fixed link. armcheck adds its rotational inertia to the body it is
    // merged into, as the URDF writes it; MuJoCo's importer drops it. Here
    // the payload of link2 is made massless, and B is A without its inertia.
    let payload = r#"<mass value="0.8"/><inertia ixx="0.003" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/>"#;
    let a_text = TestArm::new().urdf();
    assert!(a_text.contains(payload));
    let a_text = a_text.replace(
        payload,
        r#"<mass value="0"/><inertia ixx="0.003" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/>"#,
    );
    let b_text = a_text.replace(
        r#"<mass value="0"/><inertia ixx="0.003" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/>"#,
        r#"<mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>"#,
    );
    let a = load(&a_text, "A");
    let states = States::sample(&a, 8, 3);
    let b = read_urdf(&load(&b_text, "B"), &states.states).unwrap();
    let report = diff_pair(&a_text, &b, &a, &states);
    let d = report.first_divergence.as_ref().unwrap();
    assert_eq!(
        (d.body.as_str(), d.quantity, d.cause),
        ("link2", "inertia", Cause::MasslessInertiaDropped),
        "tried {:?}",
        d.tried
    );
    assert_eq!(report.divergences.len(), 1, "{:?}", report.divergences);
    // A massive link's inertia is another matter: B without the payload's
    // inertia at its 0.8 kg is not this cause (nor any other).
    let massive = TestArm::new().urdf();
    let b_text = massive.replace(
        payload,
        r#"<mass value="0.8"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>"#,
    );
    let a = load(&massive, "A");
    let b = read_urdf(&load(&b_text, "B"), &states.states).unwrap();
    let report = diff_pair(&massive, &b, &a, &states);
    let d = report.first_divergence.as_ref().unwrap();
    assert_eq!(
        (d.body.as_str(), d.quantity, d.cause),
        ("link2", "inertia", Cause::Unknown)
    );
}

#[test]
fn planted_armature_is_found_on_m_diagonal() {
    let a_text = TestArm::new().urdf();
    let a = load(&a_text, "A");
    let states = States::sample(&a, 8, 3);
    let mut b = read_urdf(&a, &states.states).unwrap();
    b.joints[2].armature = 0.1;
    for t in &mut b.terms {
        t.m[(2, 2)] += 0.1;
    }
    let report = diff_pair(&a_text, &b, &a, &states);
    let d = report.first_divergence.unwrap();
    assert_eq!(
        (d.body.as_str(), d.quantity, d.cause),
        ("link3", "armature", Cause::Armature)
    );
    assert!(report.terms.m.max_rel > 1e-3);
}

#[test]
fn a_file_agrees_with_itself_and_its_rewrite() {
    let a_text = TestArm::new().urdf();
    let a = load(&a_text, "A");
    let states = States::sample(&a, 8, 3);
    let b = read_urdf(&a, &states.states).unwrap();
    let report = diff_pair(&a_text, &b, &a, &states);
    assert!(report.agree && report.first_divergence.is_none());
    assert_eq!(report.terms.m.max_rel, 0.0);
    // urdf-rs's rewrite, on which every cause edit is made, reads the same.
    let rewritten = urdf_rs::write_to_string(&urdf_rs::read_from_string(&a_text).unwrap()).unwrap();
    let again = read_urdf(&load(&rewritten, "A"), &states.states).unwrap();
    let report = diff_pair(&a_text, &again, &a, &states);
    assert!(report.agree, "{:?}", report.first_divergence);
}

#[test]
fn diff_of_two_files_prints_the_json_shape_and_exits_3() {
    let dir = std::env::temp_dir().join(format!("armcheck-diff-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (pa, pb) = (dir.join("a.urdf"), dir.join("b.urdf"));
    std::fs::write(&pa, TestArm::new().urdf()).unwrap();
    std::fs::write(&pb, plant(Cause::AxisSign, 2).urdf()).unwrap();
    let run = |b: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
            .arg("diff")
            .arg(&pa)
            .arg(b)
            .args(["--states", "5", "--json"])
            .output()
            .unwrap()
    };
    let out = run(&pb);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["agree"], false);
    let d = &v["first_divergence"];
    assert_eq!(
        (
            d["body"].as_str(),
            d["quantity"].as_str(),
            d["cause"].as_str()
        ),
        (Some("link3"), Some("axis"), Some("axis-sign"))
    );
    assert_eq!(v["bodies"].as_array().map(Vec::len), Some(4));
    assert_eq!(v["joints"].as_array().map(Vec::len), Some(4));
    for term in ["M", "G", "b"] {
        assert!(
            v["terms"][term]["max_rel"]
                .as_f64()
                .is_some_and(|r| r > 1e-3),
            "{term}"
        );
    }
    let same = run(&pa);
    assert_eq!(same.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&same.stdout).unwrap();
    assert_eq!(
        (v["agree"].as_bool(), v["first_divergence"].is_null()),
        (Some(true), true)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_takes_a_rule_refuses_empty_or_unused_pairs_and_carries_the_tip_only_when_b_has_it() {
    let dir = std::env::temp_dir().join(format!("armcheck-diff-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a_text = TestArm::new().urdf();
    // B: every joint and link renamed; A's tip link4 is arm_link4 there.
    let b_text = a_text
        .replace("name=\"j", "name=\"arm_j")
        .replace("\"link", "\"arm_link");
    let (pa, pb) = (dir.join("a.urdf"), dir.join("b.urdf"));
    std::fs::write(&pa, &a_text).unwrap();
    std::fs::write(&pb, &b_text).unwrap();
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
            .arg("diff")
            .arg(&pa)
            .arg(&pb)
            .args(["--states", "4", "--json"])
            .args(extra)
            .output()
            .unwrap()
    };
    // The rule maps j1…j4; link4 is not in B, so B's own default tip is taken.
    let out = run(&["--map", "j*=arm_j*"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["agree"], true);
    assert_eq!(v["joints"][3]["name_b"], "arm_j4");
    for (args, status, culprit) in [
        (&["--map", "="][..], 2, "names no joint"),
        (&["--map", "j1="][..], 2, "names no joint"),
        (
            &["--map", "nosuch=other"][..],
            1,
            "no joint or link 'nosuch'",
        ),
        (&["--map", "x*=arm_x*"][..], 1, "matching the rule"),
        (
            &["--map", "j*=arm_j*", "--map", "j1=arm_j2"][..],
            1,
            "joints 'j1' and 'j2' both 'arm_j2'",
        ),
    ] {
        let out = run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{args:?}: {err}");
        assert!(err.contains(culprit), "{args:?}: {err}");
    }
}

/// A robot moved and turned as a whole (here the first joint's origin: what
/// the first joint carries is rigidly the base's) is one divergence, the
/// base's, and the bodies below compare in its frame (issue 22, item 8):
/// before, each of the four bodies repeated it as its pose, centre of mass,
/// inertia and pose at q.
#[test]
fn a_base_offset_is_reported_once_as_the_base_s() {
    let dir = tempfile::tempdir().unwrap();
    let mut moved = TestArm::new();
    moved.parts[0].xyz = [0.1, 0.05, 0.3];
    moved.parts[0].rpy[0] += 0.3;
    let (pa, pb) = (dir.path().join("a.urdf"), dir.path().join("b.urdf"));
    std::fs::write(&pa, TestArm::new().urdf()).unwrap();
    std::fs::write(&pb, moved.urdf()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .arg("diff")
        .arg(&pa)
        .arg(&pb)
        .args(["--states", "5", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let listed: Vec<(&str, &str)> = v["divergences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| (d["body"].as_str().unwrap(), d["quantity"].as_str().unwrap()))
        .collect();
    assert_eq!(listed, [("base", "pose")], "{v:#}");
    assert_eq!(v["first_divergence"]["body"], "base");
    assert_eq!(v["base"]["differs"], true);
    // The base's offset is B's first body against A's: a turn of 0.3 rad
    // (the roll added; 1e-12 for rounding) and the origin's shift.
    let q = &v["base"]["b"]["quaternion_wxyz"];
    let w = q[0].as_f64().unwrap();
    assert!((2.0 * w.abs().acos() - 0.3).abs() < 1e-12, "{q}");
    // M and b do not see where the robot stands; G does, as it is turned
    // against gravity.
    assert!(v["terms"]["M"]["max_rel"].as_f64().unwrap() < 1e-12);
    assert!(v["terms"]["b"]["max_rel"].as_f64().unwrap() < 1e-12);
    assert!(v["terms"]["G"]["max_rel"].as_f64().unwrap() > 1e-3);
    // The text says so once.
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .arg("diff")
        .arg(&pa)
        .arg(&pb)
        .args(["--states", "5"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert_eq!(text.matches("differs").count(), 1, "{text}");
    assert!(
        text.contains("first divergence: base (the bodies below are compared in its frame) 'base': pose differs"),
        "{text}"
    );
}
