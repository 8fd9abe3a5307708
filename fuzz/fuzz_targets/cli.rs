//! The command line → command path, on the real binary: the input is split
//! into arguments (one per line), after a subcommand and a shipped URDF
//! chosen by its first two bytes, run in a scratch directory. The binary (`ARMCHECK_BIN`, default
//! `../target/release/armcheck`) must exit 0, 1 or 2: exit 101 is a panic and a
//! signal is an abort or a stack overflow. A run longer than `TIMEOUT` is
//! killed and recorded in `artifacts/cli/timeouts.txt` (hangs are
//! reported, not failed, because some valid commands run for minutes).
#![no_main]

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use libfuzzer_sys::fuzz_target;

const TIMEOUT: Duration = Duration::from_secs(2);

const COMMANDS: [&str; 9] = [
    "info",
    "fk",
    "ik",
    "dynamics",
    "lqr",
    "simulate",
    "crosscheck",
    "audit",
    "reproduce",
];

const URDFS: [&str; 6] = [
    "panda.urdf",
    "planar_2link.urdf",
    "puma560.urdf",
    "spherical_arm.urdf",
    "test_rotated_inertials.urdf",
    "ur5.urdf",
];

fn binary() -> String {
    std::env::var("ARMCHECK_BIN").unwrap_or_else(|_| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../target/release/armcheck").to_string()
    })
}

fuzz_target!(|data: &[u8]| {
    let [command, urdf, rest @ ..] = data else {
        return;
    };
    let Ok(rest) = std::str::from_utf8(rest) else {
        return;
    };
    let command = COMMANDS[usize::from(*command) % COMMANDS.len()];
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let urdf = format!("{root}/urdf/{}", URDFS[usize::from(*urdf) % URDFS.len()]);
    let scratch = std::env::temp_dir().join(format!("armcheck-fuzz-cli-{}", std::process::id()));
    let mut args: Vec<String> = vec![command.to_string()];
    if command != "reproduce" {
        args.push(urdf);
    }
    args.extend(rest.lines().filter(|l| !l.contains('\0')).map(str::to_string));
    // Output files go to a scratch directory, never into the repository.
    if matches!(command, "simulate" | "reproduce") {
        args.extend(["--out".to_string(), scratch.join("out").display().to_string()]);
    }
    let _ = std::fs::create_dir_all(&scratch);
    let err_path = scratch.join("stderr");
    let Ok(err_file) = std::fs::File::create(&err_path) else {
        panic!("cannot create {}", err_path.display());
    };
    let Ok(mut child) = Command::new(binary())
        .args(&args)
        .current_dir(&scratch)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(err_file)
        .spawn()
    else {
        panic!("cannot start {}", binary());
    };
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if start.elapsed() > TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(2)),
            Err(e) => panic!("waiting for the binary: {e}"),
        }
    };
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&scratch);
    let Some(status) = status else {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/artifacts/cli");
        let _ = std::fs::create_dir_all(dir);
        if let Ok(mut log) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(format!("{dir}/timeouts.txt"))
        {
            let _ = writeln!(log, "{args:?}");
        }
        return;
    };
    assert!(
        matches!(status.code(), Some(0..=2)),
        "armcheck {args:?} ended with {status}: {stderr}"
    );
});
