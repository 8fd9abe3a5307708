//! The HTML pages in a real browser (issue 26, item 3): Debian's chromium,
//! headless, offline, driven over the DevTools protocol (`browser/cdp.rs`).
//! Every page kind loads with no console error and no request; pixels of
//! screenshots land where forward kinematics and the page's camera say.
//! Without chromium the tests skip (CI sets `ARMCHECK_BROWSER=1`, which
//! makes that a failure). With `ARMCHECK_SCREENSHOTS=DIR` the screenshots
//! are saved there (docs/guide/view/ has the committed ones).

#[path = "browser/cdp.rs"]
mod cdp;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, MutexGuard};

use armcheck::kinematics::{body_poses, tool_pose};
use armcheck::nalgebra::{DVector, Isometry3, Point3};
use armcheck::sim::Trajectory;
use armcheck::view::{UrdfText, motion_page, report_page};
use armcheck::{ArmModel, LoadOptions};
use cdp::{Browser, Screenshot, Tab, browser_or_skip, project};
use serde_json::Value;

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 600;

/// One browser at a time: the machine's cores go to its software renderer.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The browser, one test at a time (`None`: skipped, said why).
fn start(test: &str) -> Option<(MutexGuard<'static, ()>, Browser)> {
    let one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    browser_or_skip(test).map(|b| (one, b))
}

/// World body poses at q = 0.
fn poses_at_zero(model: &ArmModel) -> Vec<Isometry3<f64>> {
    let mut poses = vec![Isometry3::identity(); model.dof() + 1];
    body_poses(model, &DVector::zeros(model.dof()), &mut poses);
    poses
}

/// Runs the binary; panics unless it exits with `status`.
fn armcheck_exits(status: i32, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(status),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs the binary; panics unless it succeeds.
fn armcheck(args: &[&str]) {
    armcheck_exits(0, args);
}

/// q(t) = t·`rate`, 101 samples over 1 s (every sample is a page frame).
fn ramp(rate: &[f64]) -> Trajectory {
    let mut run = Trajectory::with_capacity(101);
    for k in 0..=100 {
        let t = f64::from(k) / 100.0;
        run.t.push(t);
        run.q.push(DVector::from_iterator(
            rate.len(),
            rate.iter().map(|r| r * t),
        ));
        run.qd.push(DVector::from_column_slice(rate));
        run.tau.push(DVector::zeros(rate.len()));
    }
    run
}

/// The pages whose screenshots docs/guide/view.md shows.
const GUIDE_PAGES: [&str; 9] = [
    "view",
    "lint",
    "diff",
    "simulate",
    "crosscheck",
    "reproduce",
    "log-check",
    "identify",
    "ur5-meshes",
];

/// The Panda log of `docs/guide/log-check.md`, with its arm's tip.
const PANDA: [&str; 4] = [
    "urdf/panda.urdf",
    "tests/fixtures/panda_gaz2019/exciting_traj_1.csv",
    "--tip",
    "panda_hand",
];

/// Opens `page`, checks it loaded cleanly, and saves its screenshot as
/// `name` when `ARMCHECK_SCREENSHOTS` is set and the guide shows it.
fn open_clean(b: &mut Browser, page: &Path, name: &str) -> Tab {
    let tab = b.open(page, WIDTH, HEIGHT);
    let problems = tab.problems(b);
    assert!(problems.is_empty(), "{name}: {problems:#?}");
    let folder = std::env::var_os("ARMCHECK_SCREENSHOTS").filter(|_| GUIDE_PAGES.contains(&name));
    if let Some(dir) = folder {
        std::fs::write(
            Path::new(&dir).join(format!("{name}.png")),
            tab.screenshot(b).png,
        )
        .unwrap();
    }
    tab
}

/// Shows only what `json` (an object of the page's toggles) says, then draws.
fn show(b: &mut Browser, tab: &Tab, json: &str) {
    tab.eval(b, &format!("armcheck.set({json}); armcheck.drawn()"));
}

fn world(pose: &Isometry3<f64>, p: &armcheck::nalgebra::Vector3<f64>) -> [f64; 3] {
    let w = pose * Point3::from(*p);
    [w.x, w.y, w.z]
}

#[test]
fn every_page_kind_loads_offline_without_errors() {
    let Some((_one, mut b)) = start("every_page_kind_loads_offline_without_errors") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = |n: &str| dir.path().join(n).display().to_string();
    armcheck(&[
        "view",
        "urdf/ur5.urdf",
        "--q",
        "0.3,-1.2,1.4,-0.4,0.5,0",
        "-o",
        &file("view.html"),
    ]);
    // lint exits 4 on lint_arm's errors, diff 3 on the flipped joint: pages all the same.
    armcheck_exits(
        4,
        &[
            "lint",
            "docs/guide/examples/lint_arm.urdf",
            "--html",
            &file("lint.html"),
        ],
    );
    armcheck_exits(
        3,
        &[
            "diff",
            "urdf/planar_2link.urdf",
            "docs/guide/examples/planar_2link_flipped.urdf",
            "--html",
            &file("diff.html"),
        ],
    );
    armcheck(&[
        "simulate",
        "urdf/spherical_arm.urdf",
        "--from",
        "0,0,0",
        "--to",
        "0.8,-0.5,0.9",
        "--duration",
        "1.5",
        "--html",
        &file("simulate.html"),
    ]);
    armcheck(&[
        "crosscheck",
        "urdf/spherical_arm.urdf",
        "--states",
        "20",
        "--html",
        &file("crosscheck.html"),
    ]);
    let log_check = ["log-check", PANDA[0], PANDA[1], PANDA[2], PANDA[3]];
    armcheck(&[&log_check[..], &["--html", &file("log-check.html")]].concat());
    let identify = ["identify", PANDA[0], PANDA[1], PANDA[2], PANDA[3]];
    armcheck(&[&identify[..], &["--html", &file("identify.html")]].concat());
    // The report page of the committed report, beside a move of the paper's arm.
    let path = repo("urdf/spherical_arm.urdf");
    let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
    let report = std::fs::read_to_string(repo("docs/reproduction/report.md")).unwrap();
    let run = ramp(&[0.8, -0.6, 0.9]);
    let urdf = UrdfText::read(&path).unwrap();
    let page = report_page(&urdf, &model, &[("ramp".to_string(), &run)], &report).unwrap();
    std::fs::write(dir.path().join("reproduce.html"), page.html().unwrap()).unwrap();
    for name in [
        "view",
        "lint",
        "diff",
        "simulate",
        "crosscheck",
        "reproduce",
        "log-check",
        "identify",
    ] {
        let tab = open_clean(&mut b, &dir.path().join(format!("{name}.html")), name);
        // A click on the first finding (lint) or a slider move (simulate) raises nothing either.
        tab.eval(
            &mut b,
            "armcheck.select(0); armcheck.setTime(0.7); armcheck.drawn()",
        );
        let problems = tab.problems(&mut b);
        assert!(
            problems.is_empty(),
            "{name} after interaction: {problems:#?}"
        );
    }
}

/// Whether a pixel is the page's error red (0.86, 0.10, 0.08, shaded by a
/// light factor of 0.45 to 1): red well above green and blue.
fn is_red([r, g, b]: [u8; 3]) -> bool {
    r > 100 && u16::from(g) * 2 < u16::from(r) && u16::from(b) * 2 < u16::from(r)
}

#[test]
fn a_planted_lint_error_is_red_where_its_centre_of_mass_projects() {
    let Some((_one, mut b)) =
        start("a_planted_lint_error_is_red_where_its_centre_of_mass_projects")
    else {
        return;
    };
    // lint_arm.urdf's upper_arm has its mass in grams: an error on that link.
    let urdf = "docs/guide/examples/lint_arm.urdf";
    let dir = tempfile::tempdir().unwrap();
    let (lint, plain) = (dir.path().join("lint.html"), dir.path().join("view.html"));
    armcheck_exits(4, &["lint", urdf, "--html", &lint.display().to_string()]);
    armcheck(&[
        "view",
        urdf,
        "--allow-missing-inertial",
        "-o",
        &plain.display().to_string(),
    ]);
    let options = LoadOptions {
        allow_missing_inertial: true,
        ..LoadOptions::default()
    };
    let model = ArmModel::from_urdf_file(repo(urdf), &options).unwrap();
    let i = model
        .bodies()
        .iter()
        .position(|b| b.name == "upper_arm")
        .unwrap();
    assert!(model.bodies()[i].merged.is_empty());
    let poses = poses_at_zero(&model);
    let com = world(&poses[i], &model.bodies()[i].inertial.com);
    let mut seen = Vec::new();
    for page in [&lint, &plain] {
        let tab = open_clean(&mut b, page, "lint-pixel");
        show(&mut b, &tab, "{com: false, grid: false, axes: false}");
        let (x, y) = project(&tab.eval(&mut b, "armcheck.camera()"), com);
        seen.push(
            tab.screenshot(&mut b)
                .at(x.round() as u32, y.round() as u32),
        );
    }
    // The lint page is red there; the plain page's same link is not (it is grey).
    assert!(is_red(seen[0]), "lint page at the COM: {:?}", seen[0]);
    assert!(!is_red(seen[1]), "plain page at the COM: {:?}", seen[1]);
}

/// Pixels of the tool-tip marker (magenta (1, 0, 1) shaded by 0.45 to 1).
fn tip_centroid(shot: &Screenshot, canvas_width: u32) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..shot.height {
        for x in 0..canvas_width {
            let [r, g, b] = shot.at(x, y);
            if r > 100 && b > 100 && g < 60 && r.abs_diff(b) < 30 {
                sx += f64::from(x) + 0.5;
                sy += f64::from(y) + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(
        n > 10.0,
        "no tool-tip marker on the screenshot ({n} pixels)"
    );
    (sx / n, sy / n)
}

/// On the motion page `file` of `model`, the slider at each of `at`'s
/// times puts the tool-tip marker's pixels where FK of its q projects.
fn tip_follows_the_slider(
    b: &mut Browser,
    file: &Path,
    model: &ArmModel,
    at: &[(f64, DVector<f64>)],
) {
    let tab = open_clean(b, file, "motion-pixel");
    show(
        b,
        &tab,
        "{geometry: false, com: false, inertia: false, grid: false, axes: false, ghost: false}",
    );
    let mut seen_at = Vec::new();
    for (t, q) in at {
        tab.eval(b, &format!("armcheck.setTime({t}); armcheck.drawn()"));
        let camera = tab.eval(b, "armcheck.camera()");
        let tip = tool_pose(model, q).translation.vector;
        let expected = project(&camera, [tip.x, tip.y, tip.z]);
        let width = camera["width"].as_f64().unwrap() as u32;
        let seen = tip_centroid(&tab.screenshot(b), width);
        // The marker is a sphere of radius 1.2 % of the eye distance (about
        // 8 px here); its image's centroid is its centre's projection to
        // well within a pixel at this field of view, plus rasterisation: 1.5 px.
        let miss = ((seen.0 - expected.0).powi(2) + (seen.1 - expected.1).powi(2)).sqrt();
        assert!(
            miss < 1.5,
            "t = {t} s: tip at {seen:?}, FK says {expected:?}"
        );
        seen_at.push(seen);
    }
    // And the slider did move it (the check above could not pass twice by luck).
    let (first, last) = (seen_at[0], seen_at[seen_at.len() - 1]);
    let moved = ((first.0 - last.0).powi(2) + (first.1 - last.1).powi(2)).sqrt();
    assert!(moved > 20.0, "the tip moved {moved} px");
}

#[test]
fn the_time_slider_moves_the_tool_tip_where_forward_kinematics_says() {
    let Some((_one, mut b)) =
        start("the_time_slider_moves_the_tool_tip_where_forward_kinematics_says")
    else {
        return;
    };
    let path = repo("urdf/spherical_arm.urdf");
    let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
    let run = ramp(&[0.8, -0.6, 0.9]);
    let urdf = UrdfText::read(&path).unwrap();
    let page = motion_page(&urdf, &model, &[("ramp".to_string(), &run)], Vec::new()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("motion.html");
    std::fs::write(&file, page.html().unwrap()).unwrap();
    let at: Vec<_> = [20usize, 90].map(|k| (run.t[k], run.q[k].clone())).into();
    tip_follows_the_slider(&mut b, &file, &model, &at);
}

#[test]
fn the_crosscheck_pages_slider_moves_the_tool_tip_where_forward_kinematics_says() {
    let Some((_one, mut b)) =
        start("the_crosscheck_pages_slider_moves_the_tool_tip_where_forward_kinematics_says")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("crosscheck.html");
    let urdf = "urdf/spherical_arm.urdf";
    let html = file.display().to_string();
    armcheck(&["crosscheck", urdf, "--states", "20", "--html", &html]);
    // The page's solid arm is the analytic plant's finest-dt run, which the
    // study here repeats (it is deterministic).
    let model = ArmModel::from_urdf_file(repo(urdf), &LoadOptions::default()).unwrap();
    let study = armcheck::crosscheck::compare_trajectories(&model).unwrap();
    let run = &study.finest.0;
    assert!(run.len() > 100 && run.len() <= armcheck::crosscheck::KEPT_SAMPLES);
    // The start (0.2 rad below the goal on each joint) and a third of the way
    // in, where (1 + ωt) e^{−ωt} says 85 % of the move is done.
    let at: Vec<_> = [0, run.len() / 3]
        .map(|k| (run.t[k], run.q[k].clone()))
        .into();
    tip_follows_the_slider(&mut b, &file, &model, &at);
}

#[test]
fn the_log_pages_slider_poses_the_arm_at_the_measured_q() {
    let Some((_one, mut b)) = start("the_log_pages_slider_poses_the_arm_at_the_measured_q") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("log-check.html");
    let html = file.display().to_string();
    armcheck(&[
        "log-check",
        PANDA[0],
        PANDA[1],
        PANDA[2],
        PANDA[3],
        "--html",
        &html,
    ]);
    let options = LoadOptions {
        tip: Some(PANDA[3].into()),
        ..LoadOptions::default()
    };
    let model = ArmModel::from_urdf_file(repo(PANDA[0]), &options).unwrap();
    let log = armcheck::log::read_log(
        &repo(PANDA[1]),
        &model,
        &armcheck::log::LogOptions::default(),
    )
    .unwrap();
    // The page keeps every stride-th sample (at most MOTION_FRAMES): pick kept ones.
    let stride = log.t.len().div_ceil(armcheck::view::MOTION_FRAMES);
    let at: Vec<_> = [100 * stride, 700 * stride]
        .map(|k| {
            let q = DVector::from_iterator(model.dof(), log.q.row(k).iter().copied());
            (log.t[k], q)
        })
        .into();
    tip_follows_the_slider(&mut b, &file, &model, &at);
}

/// Pixels of a centre-of-mass sphere (blue (0.1, 0.3, 0.85), shaded).
fn is_blue([r, g, b]: [u8; 3]) -> bool {
    b > 80 && u16::from(b) > 2 * u16::from(r) + 20 && b > g.saturating_add(30)
}

/// The radius (px) of the blue disc centred at (x, y): the run of blue
/// pixels from its centre, averaged over left, right, up and down.
fn disc_radius(shot: &Screenshot, (x, y): (f64, f64)) -> f64 {
    let (cx, cy) = (x.round() as i64, y.round() as i64);
    let mut sum = 0.0;
    for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
        let mut k = 0;
        while is_blue(shot.at((cx + dx * k) as u32, (cy + dy * k) as u32)) {
            k += 1;
        }
        sum += k as f64;
    }
    sum / 4.0
}

#[test]
fn a_heavier_link_has_a_larger_centre_of_mass_sphere() {
    let Some((_one, mut b)) = start("a_heavier_link_has_a_larger_centre_of_mass_sphere") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("ur5.html");
    armcheck(&["view", "urdf/ur5.urdf", "-o", &page.display().to_string()]);
    let model = ArmModel::from_urdf_file(repo("urdf/ur5.urdf"), &LoadOptions::default()).unwrap();
    let poses = poses_at_zero(&model);
    let tab = open_clean(&mut b, &page, "com-spheres");
    show(&mut b, &tab, "{geometry: false, grid: false, axes: false}");
    let camera = tab.eval(&mut b, "armcheck.camera()");
    let shot = tab.screenshot(&mut b);
    let eye: Vec<f64> = (0..3).map(|k| camera["eye"][k].as_f64().unwrap()).collect();
    let mut seen = Vec::new();
    // Two spheres that stand apart at q = 0 (the forearm's touches the wrists').
    for name in ["upper_arm_link", "shoulder_link"] {
        let i = model.bodies().iter().position(|b| b.name == name).unwrap();
        let body = &model.bodies()[i];
        assert!(body.merged.is_empty(), "{name} is one link");
        let com = world(&poses[i], &body.inertial.com);
        let distance = (0..3)
            .map(|k| (com[k] - eye[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let r = disc_radius(&shot, project(&camera, com));
        seen.push((body.inertial.mass, distance, r));
    }
    let [(m1, d1, r1), (m2, d2, r2)] = [seen[0], seen[1]];
    assert!(
        m1 > m2 && r1 > r2,
        "heavier {m1} kg: {r1} px; lighter {m2} kg: {r2} px"
    );
    // Volume ∝ mass: radius ∝ ∛m, and on screen ∝ 1 / distance. Each radius
    // is counted to a pixel (about 1/20 of it here): 10 % on the ratio.
    let expected = (m1 / m2).cbrt() * d2 / d1;
    assert!(
        ((r1 / r2) / expected - 1.0).abs() < 0.1,
        "radius ratio {} vs {expected}",
        r1 / r2
    );
}

/// example-robot-data's UR5 (`ARMCHECK_ERD` = its `share` folder, which
/// `.ci/run` installs with pip), or `None` after saying why.
fn erd_ur5() -> Option<(PathBuf, PathBuf)> {
    match std::env::var_os("ARMCHECK_ERD") {
        Some(share) => {
            let share = PathBuf::from(share);
            let urdf = share.join("example-robot-data/robots/ur_description/urdf/ur5_robot.urdf");
            Some((urdf, share))
        }
        None if std::env::var("ARMCHECK_BROWSER").is_ok_and(|v| v == "1") => {
            panic!(
                "ARMCHECK_BROWSER=1 but ARMCHECK_ERD (example-robot-data's share folder) is unset"
            )
        }
        None => {
            eprintln!(
                "skipped: ARMCHECK_ERD is unset (pip install example-robot-data; .ci/run sets it)"
            );
            None
        }
    }
}

#[test]
fn the_ur5_page_with_its_meshes_is_under_3_mb_and_loads_cleanly() {
    let Some((urdf, share)) = erd_ur5() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("ur5-meshes.html");
    armcheck(&[
        "view",
        &urdf.display().to_string(),
        "--package-path",
        &share.display().to_string(),
        "--q",
        "0.3,-1.2,1.4,-0.4,0.5,0",
        "-o",
        &page.display().to_string(),
    ]);
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size < 3 << 20, "{size} bytes");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        !html.contains("drawn as its bounding primitive"),
        "a mesh was not read"
    );
    let Some((_one, mut b)) = start("the_ur5_page_with_its_meshes_is_under_3_mb_and_loads_cleanly")
    else {
        return;
    };
    let tab = open_clean(&mut b, &page, "ur5-meshes");
    let meshes: Value = tab.eval(
        &mut b,
        "JSON.parse(document.getElementById('armcheck-data').textContent).meshes.length",
    );
    assert!(meshes.as_u64().unwrap() >= 6, "{meshes}");
}
