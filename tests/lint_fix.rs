//! `lint --fix` never destroys (issue 23 item 5): read-only files, devices,
//! FIFOs, directories and dangling links are refused and left as they were;
//! a symlink is written through and stays a link; mode is kept; no
//! temporary file is left or named. Each case runs the binary.

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;
use std::process::Output;

mod common;
use common::{armcheck, names, text};

const INPUT: &str = "urdf/planar_2link.urdf";

fn fix(out: &Path) -> Output {
    armcheck(&["lint", INPUT, "--fix", out.to_str().unwrap()])
}

fn refused(out: &Path, reason: &str) {
    let run = fix(out);
    let all = text(&run);
    assert_eq!(run.status.code(), Some(1), "{all}");
    assert!(all.contains("--fix refused"), "{all}");
    assert!(all.contains(reason), "'{reason}' not in: {all}");
    assert!(!all.contains(".armcheck-fix-"), "{all}");
}

#[test]
fn a_read_only_target_is_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let ro = dir.path().join("ro.urdf");
    std::fs::write(&ro, "keep me").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    refused(&ro, "read-only");
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep me");
    assert_eq!(
        std::fs::metadata(&ro).unwrap().permissions().mode() & 0o777,
        0o444
    );
    assert_eq!(
        names(dir.path()),
        &["ro.urdf"],
        "only these (no temporary file left behind)"
    );
}

#[test]
fn devices_fifos_directories_and_dangling_links_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = common::fifo(dir.path(), "pipe");
    refused(&fifo, "a FIFO");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    refused(Path::new("/dev/null"), "a character device");
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    refused(&sub, "a directory");
    let link = dir.path().join("link-to-pipe");
    std::os::unix::fs::symlink(&fifo, &link).unwrap();
    refused(&link, "a FIFO");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let dangling = dir.path().join("dangling");
    std::os::unix::fs::symlink(dir.path().join("nothing"), &dangling).unwrap();
    refused(&dangling, "a symbolic link to nothing");
    assert_eq!(
        names(dir.path()),
        &["dangling", "link-to-pipe", "pipe", "sub"],
        "only these (no temporary file left behind)"
    );
}

#[test]
fn a_symlink_is_written_through_and_the_mode_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.urdf");
    std::fs::write(&real, "old").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = dir.path().join("link.urdf");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let run = fix(&link);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let written = std::fs::read_to_string(&real).unwrap();
    assert!(written.contains("<robot"), "{written}");
    assert_eq!(
        std::fs::metadata(&real).unwrap().permissions().mode() & 0o777,
        0o640
    );
    assert_eq!(
        names(dir.path()),
        &["link.urdf", "real.urdf"],
        "only these (no temporary file left behind)"
    );
}

#[test]
fn a_failed_write_names_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no-such-folder").join("out.urdf");
    let run = fix(&out);
    let all = text(&run);
    assert_eq!(run.status.code(), Some(1), "{all}");
    assert!(all.contains("cannot create a file in its folder"), "{all}");
    assert!(!all.contains(".armcheck-fix-"), "{all}");
    assert_eq!(
        names(dir.path()),
        Vec::<String>::new(),
        "only these (no temporary file left behind)"
    );
}
