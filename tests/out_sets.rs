//! `--out` sets (issue 23 item 6): after any failure or signal the folder
//! holds exactly the previous set or the new one, and no `.armcheck-*`
//! staging folder remains. Each case runs the binary.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{armcheck_within, names, text};

const MOVE: [&str; 4] = ["simulate", "urdf/planar_2link.urdf", "--from", "0,0"];

/// `simulate` of the two-link arm to `to`, written to `out`.
fn simulate(out: &Path, to: &str, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(MOVE)
        .args(["--to", to])
        .args(extra)
        .arg("--out")
        .arg(out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn no_staging(dir: &Path) {
    let left: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| n.starts_with(".armcheck-"))
        .collect();
    assert!(
        left.is_empty(),
        "staging left in {}: {left:?}",
        dir.display()
    );
}

/// Each file of `dir` with its contents.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap_or_default();
            (n, bytes)
        })
        .collect()
}

#[test]
fn a_folder_where_a_file_goes_keeps_the_previous_set_whole() {
    let top = tempfile::tempdir().unwrap();
    let out = top.path().join("mix");
    let first = simulate(&out, "0.1,0.1", &[]);
    assert_eq!(first.status.code(), Some(0), "{}", text(&first));
    let files = names(&out);
    assert!(files.len() >= 2, "{files:?}");
    // One entry of the previous set is now a folder.
    let victim = out.join(&files[files.len() - 1]);
    std::fs::remove_file(&victim).unwrap();
    std::fs::create_dir(&victim).unwrap();
    std::fs::write(victim.join("mine.txt"), "user data").unwrap();
    let before = snapshot(&out);
    let second = simulate(&out, "0.2,0.2", &[]);
    let all = text(&second);
    assert_eq!(second.status.code(), Some(1), "{all}");
    assert!(
        all.contains("is a folder where the new set has a file"),
        "{all}"
    );
    assert_eq!(snapshot(&out), before, "the previous set changed");
    assert_eq!(
        std::fs::read_to_string(victim.join("mine.txt")).unwrap(),
        "user data"
    );
    no_staging(&out);
    no_staging(top.path());
}

#[test]
fn a_new_set_replaces_the_previous_one_in_place() {
    let top = tempfile::tempdir().unwrap();
    let out = top.path().join("again");
    assert_eq!(simulate(&out, "0.1,0.1", &[]).status.code(), Some(0));
    std::fs::write(out.join("notes.txt"), "kept").unwrap();
    let before = snapshot(&out);
    let second = simulate(&out, "0.2,0.2", &[]);
    assert_eq!(second.status.code(), Some(0), "{}", text(&second));
    let after = snapshot(&out);
    assert_eq!(
        after.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        before.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
    assert_ne!(after, before, "the new set was not moved in");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "kept"
    );
    no_staging(&out);
    no_staging(top.path());
}

#[test]
fn a_dangling_link_or_a_file_as_out_is_refused_before_the_run() {
    let top = tempfile::tempdir().unwrap();
    let link = top.path().join("dangling");
    std::os::unix::fs::symlink(top.path().join("nowhere"), &link).unwrap();
    let run = simulate(&link, "0.1,0.1", &["--duration", "1000"]);
    let all = text(&run);
    assert_eq!(run.status.code(), Some(1), "{all}");
    assert!(all.contains("is a symbolic link to"), "{all}");
    assert!(all.contains("which does not exist"), "{all}");
    let file = top.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let run = simulate(&file, "0.1,0.1", &["--duration", "1000"]);
    let all = text(&run);
    assert_eq!(run.status.code(), Some(1), "{all}");
    assert!(all.contains("is a file, not a folder"), "{all}");
    assert!(!all.contains("os error 17"), "{all}");
    assert_eq!(names(top.path()), ["dangling", "plain"]);
}

#[test]
fn a_stale_staging_folder_of_a_dead_run_is_removed() {
    let top = tempfile::tempdir().unwrap();
    // No process has this id (above Linux's largest pid_max, 2^22).
    let stale = top.path().join(".armcheck-99999999-abcdef");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("run.csv"), "half a run").unwrap();
    let out = top.path().join("fresh");
    assert_eq!(simulate(&out, "0.1,0.1", &[]).status.code(), Some(0));
    assert_eq!(names(top.path()), ["fresh"]);
}

/// The staging folder of a running armcheck in `dir`, once it exists.
fn wait_for_staging(child: &mut Child, dir: &Path) -> PathBuf {
    let start = Instant::now();
    loop {
        if let Some(s) = names(dir).into_iter().find(|n| n.starts_with(".armcheck-")) {
            return dir.join(s);
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before staging anything"
        );
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no staging folder"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_signal_mid_run_removes_the_staging_folder() {
    for (signal, existing) in [
        (libc::SIGINT, false),
        (libc::SIGTERM, true),
        (libc::SIGHUP, false),
    ] {
        let top = tempfile::tempdir().unwrap();
        let out = top.path().join("run");
        let home = if existing {
            std::fs::create_dir(&out).unwrap();
            std::fs::write(out.join("previous.csv"), "old").unwrap();
            out.clone()
        } else {
            top.path().to_path_buf()
        };
        // A long run (it is stopped well before its end).
        let mut child = Command::new(env!("CARGO_BIN_EXE_armcheck"))
            .args(MOVE)
            .args(["--to", "0.1,0.1", "--duration", "2000", "--out"])
            .arg(&out)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let staging = wait_for_staging(&mut child, &home);
        // Let it write into the staging folder for a moment.
        std::thread::sleep(Duration::from_millis(300));
        // SAFETY: sends a signal to the child this test spawned.
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        let status = child.wait().unwrap();
        assert!(!status.success(), "signal {signal}: {status:?}");
        assert!(
            !staging.exists(),
            "signal {signal}: {} left",
            staging.display()
        );
        no_staging(&home);
        if existing {
            assert_eq!(names(&out), ["previous.csv"]);
        } else {
            assert!(!out.exists());
        }
    }
}

/// The child of [`a_signal_mid_write_removes_the_temporary_file`]: with
/// `ARMCHECK_SLOW_WRITE` set, writes that file through the library's
/// single-file writer, slowly (4 KiB every 10 ms, for at most 30 s), until
/// a signal ends it.
#[test]
fn slow_single_file_write() {
    let Some(target) = std::env::var_os("ARMCHECK_SLOW_WRITE") else {
        return;
    };
    let _ = armcheck::output::write_with(Path::new(&target), |out| {
        for _ in 0..3000 {
            out.write_all(&[b'x'; 4096])?;
            out.flush()?;
            std::thread::sleep(Duration::from_millis(10));
        }
        Ok(())
    });
}

#[test]
fn a_signal_mid_write_removes_the_temporary_file() {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("figure.svg");
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "slow_single_file_write", "--nocapture"])
            .env("ARMCHECK_SLOW_WRITE", &target)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let temporary = loop {
            if let Some(n) = names(dir.path()).pop() {
                break n;
            }
            assert!(child.try_wait().unwrap().is_none(), "the writer ended");
            assert!(start.elapsed() < Duration::from_secs(30), "nothing written");
            std::thread::sleep(Duration::from_millis(10));
        };
        assert!(temporary.starts_with(".tmp"), "{temporary}");
        // Mid-write: it has written for a while and goes on for 30 s.
        std::thread::sleep(Duration::from_millis(300));
        assert!(dir.path().join(&temporary).metadata().unwrap().len() > 0);
        // SAFETY: sends a signal to the child this test spawned.
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        let status = child.wait().unwrap();
        assert!(!status.success(), "signal {signal}: {status:?}");
        assert_eq!(names(dir.path()), Vec::<String>::new(), "signal {signal}");
    }
}

#[test]
fn a_file_in_the_way_of_an_output_folder_is_named_before_the_run() {
    let top = tempfile::tempdir().unwrap();
    let file = top.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let (file_s, inside) = (file.to_str().unwrap(), file.join("sub"));
    let inside_s = inside.to_str().unwrap();
    let culprit = format!("{file_s}: is a file, not a folder");
    // Checked first: the URDF of crosscheck and reproduce does not exist,
    // and the move of simulate would run for 1000 s.
    let long_move = [&MOVE[..], &["--to", "0.1,0.1", "--duration", "1000"]].concat();
    for args in [
        vec!["crosscheck", "no-such.urdf", "--figures", file_s],
        vec!["crosscheck", "no-such.urdf", "--figures", inside_s],
        [&long_move[..], &["--out", inside_s]].concat(),
        vec!["reproduce", "no-such.urdf", "--out", inside_s],
    ] {
        let run = armcheck_within(&args, Duration::from_secs(60));
        let all = text(&run);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {all}");
        assert!(all.contains(&culprit), "{args:?}: {all}");
        assert!(!all.contains("os error"), "{args:?}: {all}");
        assert!(!all.contains(".urdf:"), "{args:?}: {all}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    assert_eq!(names(top.path()), ["plain"]);
}
