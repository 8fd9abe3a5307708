//! `armcheck derive`: the JSON contract, the formats, and the round trip
//! derive --format toml → audit --equations through the binary, with and
//! without the regressor.

use std::process::{Command, Output};

use serde_json::Value;

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(args: &[&str]) -> String {
    let out = armcheck(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn json_has_the_documented_keys() {
    let v: Value = serde_json::from_str(&stdout(&[
        "derive",
        "urdf/planar_2link.urdf",
        "--terms",
        "M,G",
        "--json",
    ]))
    .unwrap();
    let first = &v["terms"][0];
    assert_eq!(first["id"], "M[1,1]");
    assert_eq!(first["term"], "M[1,1]");
    assert!(first["expr"].as_str().unwrap().contains("cos(q2)"));
    assert!(first["latex"].as_str().unwrap().contains("\\cos(q_{2})"));
    // M11, M12, M22, G1, G2.
    assert_eq!(v["terms"].as_array().unwrap().len(), 5);
    assert_eq!(v["parameters"]["m1"]["binding"], "mass(link1)");
    assert_eq!(v["parameters"]["m1"]["value"], 2.0);
    assert!(v["stats"]["monomials"].as_u64().unwrap() > 0);
    assert!(v["stats"]["seconds"].as_f64().unwrap() >= 0.0);
}

#[test]
fn formats_and_bad_words() {
    let latex = stdout(&["derive", "urdf/planar_2link.urdf", "--format", "latex"]);
    assert!(
        latex.contains("\\begin{align*}") && latex.contains("M_{1,1} &="),
        "{latex}"
    );
    let md = stdout(&[
        "derive",
        "urdf/planar_2link.urdf",
        "--format",
        "markdown",
        "--symbols",
        "none",
    ]);
    assert!(md.contains("| `G[2]` |"), "{md}");
    for bad in [
        ["--symbols", "masses"],
        ["--terms", "M,X"],
        ["--format", "pdf"],
    ] {
        let out = armcheck(&["derive", "urdf/planar_2link.urdf", bad[0], bad[1]]);
        assert_eq!(out.status.code(), Some(1), "{bad:?}");
    }
}

/// `derive URDF --format toml`, then `audit URDF --equations` of it at `states`: the audit's JSON.
fn audit_derived(urdf: &str, states: &str) -> Value {
    audit_derived_with(urdf, states, &[])
}

/// [`audit_derived`] with more `derive` options.
fn audit_derived_with(urdf: &str, states: &str, derive: &[&str]) -> Value {
    let dir = std::env::temp_dir().join(format!(
        "armcheck-derive-{}-{states}-{}",
        std::process::id(),
        derive.join("")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.toml");
    let mut args = vec!["derive", urdf, "--format", "toml"];
    args.extend(derive);
    std::fs::write(&file, stdout(&args)).unwrap();
    let out = stdout(&[
        "audit",
        urdf,
        "--equations",
        file.to_str().unwrap(),
        "--states",
        states,
        "--json",
    ]);
    std::fs::remove_dir_all(&dir).unwrap();
    serde_json::from_str(&out).unwrap()
}

#[test]
fn derived_toml_audits_to_holds() {
    let v = audit_derived("urdf/spherical_arm.urdf", "100");
    let items = v["items"].as_array().unwrap();
    // 6 M, 9 C, 3 b, 3 G.
    assert_eq!(items.len(), 21);
    for i in items {
        assert_eq!(i["verdict"], "holds", "{}", i["id"]);
        assert_eq!(i["difference"], Value::Null);
    }
}

#[test]
fn json_has_y_pi_and_the_base_parameters() {
    let v: Value = serde_json::from_str(&stdout(&[
        "derive",
        "urdf/planar_2link.urdf",
        "--terms",
        "regressor",
        "--json",
    ]))
    .unwrap();
    assert_eq!(v["terms"].as_array().unwrap().len(), 0);
    let r = &v["regressor"];
    let pi = r["parameters"].as_array().unwrap();
    assert_eq!(pi.len(), 20);
    assert_eq!(pi[0]["name"], "m1");
    assert_eq!(pi[0]["value"], 2.0);
    assert_eq!(pi[9]["name"], "ZZ1");
    assert_eq!(pi[17]["name"], "YY2");
    // YY1 (column 8) acts on joint 1 as YY1·q̈1 (the axis is y); listed
    // entries are the nonzero ones, the rest counted.
    let items = r["items"].as_array().unwrap();
    let yy1 = items.iter().find(|i| i["id"] == "Y[1,8]").unwrap();
    assert_eq!(yy1["parameter"], "YY1");
    assert_eq!(yy1["expr"], "qdd1");
    assert_eq!(yy1["latex"], "\\ddot{q}_{1}");
    assert_eq!(
        items.len() + r["zero_entries"].as_u64().unwrap() as usize,
        40
    );
    assert!(items.iter().all(|i| i["expr"] != "0"));
    // Lengths and gravity stay symbols under the default --symbols all.
    let y111 = items.iter().find(|i| i["id"] == "Y[1,11]").unwrap();
    assert_eq!(y111["expr"], "qdd1*a1^2 + a1*g*cos(q1)");
    assert_eq!(v["parameters"]["a1"]["binding"], "length(link1)");
    // Only what the output uses is listed: Y holds no mass symbol.
    assert_eq!(v["parameters"].get("m1"), None);
    let b = &v["base"];
    assert_eq!(b["count"], 6);
    assert_eq!(b["standard"], 20);
    assert_eq!(b["states"], 100);
    assert_eq!(b["exact"], true);
    assert!(b["threshold"].as_f64().unwrap() > 0.0);
    assert!(b["gap"].as_f64().unwrap() > 1e10);
    let c = b["combinations"].as_array().unwrap();
    assert_eq!(c.len(), 6);
    assert_eq!(c[0]["name"], "MX1R");
    assert_eq!(c[0]["expr"], "MX1 + 1/2*m2");
    // MX1 + m2/2 = 0.5 + 0.75.
    assert_eq!(c[0]["value"], 1.25);
    assert_eq!(b["no_effect"][0], "m1");
}

#[test]
fn every_format_has_the_regressor_and_the_base() {
    let args = |f: &'static str| {
        [
            "derive",
            "urdf/spherical_arm.urdf",
            "--terms",
            "regressor",
            "--format",
            f,
        ]
    };
    let latex = stdout(&args("latex"));
    assert!(latex.contains("Y_{1,10} &= "), "{latex}");
    assert!(
        latex.contains("ZZ_{1}^{R} &= ZZ_{1} + YY_{2} + \\frac{9}{400}\\,m_{3} + YY_{3}"),
        "{latex}"
    );
    assert_eq!(latex.matches("\\begin{align*}").count(), 2);
    let md = stdout(&args("markdown"));
    assert!(md.contains("#### Base parameters"), "{md}");
    assert!(
        md.contains("| `ZZ1R` | `ZZ1 + YY2 + 9/400*m3 + YY3` |"),
        "{md}"
    );
    let text = stdout(&["derive", "urdf/spherical_arm.urdf", "--terms", "regressor"]);
    assert!(text.contains("15 base parameters of 30 standard"), "{text}");
    let toml_text = stdout(&args("toml"));
    let t: toml::Table = toml::from_str(&toml_text).unwrap();
    assert_eq!(t["base"]["count"].as_integer(), Some(15));
    assert_eq!(t["regressor"]["parameters"].as_array().unwrap().len(), 30);
    assert!(!t["regressor"]["item"].as_array().unwrap().is_empty());
}

#[test]
fn toml_with_the_regressor_still_audits_to_holds() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mine.toml");
    std::fs::write(
        &file,
        stdout(&[
            "derive",
            "urdf/spherical_arm.urdf",
            "--terms",
            "M,G,regressor",
            "--format",
            "toml",
        ]),
    )
    .unwrap();
    let v: Value = serde_json::from_str(&stdout(&[
        "audit",
        "urdf/spherical_arm.urdf",
        "--equations",
        file.to_str().unwrap(),
        "--states",
        "50",
        "--json",
    ]))
    .unwrap();
    let items = v["items"].as_array().unwrap();
    // 6 M, 3 G; the regressor tables are not items.
    assert_eq!(items.len(), 9);
    assert!(items.iter().all(|i| i["verdict"] == "holds"));
}

#[test]
fn a_bad_terms_word_still_names_regressor() {
    let out = armcheck(&["derive", "urdf/planar_2link.urdf", "--terms", "M,Y"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("regressor"));
}

#[test]
fn inertial_symbols_leave_y_alone_and_states_are_chosen() {
    let json = |symbols: &str, states: &str| -> Value {
        serde_json::from_str(&stdout(&[
            "derive",
            "urdf/puma560.urdf",
            "--terms",
            "regressor",
            "--symbols",
            symbols,
            "--states",
            states,
            "--seed",
            "3",
            "--json",
        ]))
        .unwrap()
    };
    let none = json("none", "100");
    let inertial = json("mass,com,inertia", "100");
    // π is the symbolic part: masses, centres of mass and inertias are not in Y.
    assert_eq!(none["regressor"]["items"], inertial["regressor"]["items"]);
    assert_eq!(
        none["base"]["combinations"],
        inertial["base"]["combinations"]
    );
    // Fewer states (7 × 6 = 42 rows ≥ 36) find the same 36 and the same combinations.
    let few = json("none", "7");
    assert_eq!(few["base"]["states"], 7);
    assert_eq!(few["base"]["rows"], 42);
    assert_eq!(few["base"]["count"], 36);
    assert_eq!(few["base"]["combinations"].as_array().unwrap().len(), 36);
    let names = |v: &Value| -> Vec<String> {
        v["base"]["combinations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["expr"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names(&few), names(&none));
    let out = armcheck(&[
        "derive",
        "urdf/puma560.urdf",
        "--terms",
        "regressor",
        "--states",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(1));
}

/// A serial chain of `n` revolute joints, each with this origin rpy and axis (generated, not committed).
fn chain_urdf(name: &str, n: usize, rpy: &str, axes: [&str; 2]) -> std::path::PathBuf {
    let mut t = format!("<robot name=\"{name}\"><link name=\"base\"/>");
    for j in 1..=n {
        let parent = if j == 1 {
            "base".to_string()
        } else {
            format!("l{}", j - 1)
        };
        t += &format!(
            "<joint name=\"j{j}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{j}\"/>\
             <origin xyz=\"0.1 0.02 0.15\" rpy=\"{rpy}\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>\
             <link name=\"l{j}\"><inertial><origin xyz=\"0.05 0.01 0.02\"/><mass value=\"1.5\"/>\
             <inertia ixx=\"0.01\" ixy=\"0.001\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.03\"/></inertial></link>",
            axes[j % 2]
        );
    }
    t += "</robot>";
    let dir = std::env::temp_dir().join(format!("armcheck-derive-bound-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.urdf"));
    std::fs::write(&file, t).unwrap();
    file
}

/// Arms whose closed forms outgrow the size bounds (issue 23 item 4: these
/// aborted on allocation at 4 GB, or ran past 90 s) end with an error naming
/// the term and the size reached, deterministically: the bound is on
/// monomials, not on time. With rotations off multiples of π/2 as float
/// coefficients (issue 22 item 4) the 3-joint skew arm derives, which as
/// named constants passed the bound at its first composite inertia, and the
/// 6-joint rpy arm gets past its composite inertias and M to stop at the
/// bound on what one derivation holds; chain48's forward kinematics reach
/// joint 11 (joint 8 with constants).
#[test]
fn terms_past_the_size_bound_end_with_an_error_naming_them() {
    let rpy = chain_urdf("rpy6", 6, "0.3 -0.7 1.1", ["1 0 0", "0 1 0"]);
    let skew = chain_urdf("skewrpy3", 3, "0.3 -0.7 1.1", ["0.6 0 0.8", "0 0.8 0.6"]);
    let v: Value =
        serde_json::from_str(&stdout(&["derive", skew.to_str().unwrap(), "--json"])).unwrap();
    // 6 M, 9 C, 3 b, 3 G.
    assert_eq!(v["terms"].as_array().unwrap().len(), 21);
    let per_polynomial = "monomials reached (about ";
    let cases: [(&[&str], &str, &str); 2] = [
        (
            &[rpy.to_str().unwrap()],
            "∂M[1,1]/∂q2: the polynomials derived so far hold ",
            "past the bound of 1000000 monomials or 268435456 bytes for one derivation",
        ),
        (
            &["urdf/chain48.urdf", "--terms", "fk"],
            "the forward kinematics through joint 11: 50001 ",
            "past the bound of 50000 monomials per polynomial",
        ),
    ];
    for (k, (args, term, bound)) in cases.into_iter().enumerate() {
        let started = std::time::Instant::now();
        let out = armcheck(&[&["derive"], args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&format!(": {term}")) && err.contains(bound),
            "{args:?}: {err}"
        );
        assert_eq!(err.contains(per_polynomial), k == 1, "{err}");
        // Generous for a shared 2-core machine; measured well under it.
        assert!(started.elapsed().as_secs() < 60, "{args:?}");
    }
}

/// Issue 22 item 4: SO-100 (rpy 1.57079 and −1.8, not multiples of π/2) with
/// `--symbols none` ran for 286 s and printed millions of monomials full of
/// constants k1…k12; its rotations are float coefficients now, and M, C, b
/// and G come out with no named constant.
#[test]
fn so100_without_symbols_has_float_coefficients_and_no_constants() {
    let v: Value = serde_json::from_str(&stdout(&[
        "derive",
        "tests/fixtures/erd/so100.urdf",
        "--symbols",
        "none",
        "--json",
    ]))
    .unwrap();
    assert_eq!(v["parameters"], serde_json::json!({}));
    let terms = v["terms"].as_array().unwrap();
    // 21 M, 36 C, 6 b, 6 G.
    assert_eq!(terms.len(), 69);
    let named = |t: &Value| {
        let e = t["expr"].as_str().unwrap();
        e.split(|c: char| !c.is_alphanumeric()).any(|w| {
            w.starts_with('k') && w.len() > 1 && w[1..].bytes().all(|b| b.is_ascii_digit())
        })
    };
    assert!(!terms.iter().any(named));
    // A float coefficient prints in exponent form.
    assert!(
        terms[0]["expr"].as_str().unwrap().contains("e-3"),
        "{}",
        terms[0]["expr"]
    );
    assert!(v["stats"]["seconds"].as_f64().unwrap() > 0.0);
}

/// Issue 22 item 4: SO-100's equations derived with `--symbols none` can be
/// audited, its 36 C items included. With every quantity a symbol its
/// rotations (rpy 1.57079, −1.8) were named constants and the audit's
/// Christoffel reference passed the size bound ("cannot derive the
/// Christoffel matrix: the composite inertia of body 1: 50001 monomials");
/// they are float coefficients now. The C items hold; M, G and b, derived
/// over SO-100's own numbers, hold at its values and not on the random arms
/// of the same shape: `holds-if`.
#[test]
fn so100_derived_without_symbols_audits_c_items_included() {
    let v = audit_derived_with(
        "tests/fixtures/erd/so100.urdf",
        "20",
        &["--symbols", "none"],
    );
    let items = v["items"].as_array().unwrap();
    assert_eq!(items.len(), 69);
    let c = items
        .iter()
        .filter(|i| i["id"].as_str().unwrap().starts_with("C["))
        .count();
    assert_eq!(c, 36);
    for i in items {
        let expected = if i["id"].as_str().unwrap().starts_with("C[") {
            "holds"
        } else {
            "holds-if"
        };
        assert_eq!(i["verdict"], expected, "{i}");
    }
}

/// Issue 22 item 4: SO-100 with every quantity a symbol (the default) passed
/// the size bound at its first composite inertia, within a second, because
/// its rotations (rpy 1.57079, −1.8) were named constants k1…k12 whose
/// orthonormality the algebra could not see. Rotation entries off multiples
/// of π/2 are float coefficients under every `--symbols` now: M, C and G
/// derive with the masses, centres of mass, inertias, lengths and gravity as
/// symbols and no constant, and audit to `holds` on random arms of the
/// same shape.
#[test]
fn so100_with_every_symbol_derives_and_audits() {
    let args = ["--terms", "M,C,G"];
    let v: Value = serde_json::from_str(&stdout(&[
        "derive",
        "tests/fixtures/erd/so100.urdf",
        "--terms",
        "M,C,G",
        "--json",
    ]))
    .unwrap();
    let parameters = v["parameters"].as_object().unwrap();
    assert!(parameters.contains_key("m1") && parameters.contains_key("m6"));
    assert!(
        parameters.values().all(|p| !p["binding"].is_null()),
        "a named constant: {parameters:?}"
    );
    // 21 M, 36 C, 6 G.
    assert_eq!(v["terms"].as_array().unwrap().len(), 63);
    let audit = audit_derived_with("tests/fixtures/erd/so100.urdf", "20", &args);
    let items = audit["items"].as_array().unwrap();
    assert_eq!(items.len(), 63);
    for i in items {
        assert_eq!(i["verdict"], "holds", "{i}");
    }
}

/// Issue 22 item 5: the UR3's derived equations audit to `holds`, and
/// `--states` sets the work (20 states here).
#[test]
fn ur3_derived_equations_audit_to_holds() {
    let v = audit_derived("tests/fixtures/erd/ur3.urdf", "20");
    assert_eq!(v["states"], 20);
    let items = v["items"].as_array().unwrap();
    assert_eq!(items.len(), 69);
    for i in items {
        assert_eq!(i["verdict"], "holds", "{}", i["id"]);
    }
}
