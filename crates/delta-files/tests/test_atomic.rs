//! Outputs replace only the user's regular files: a symbolic link stays a
//! link (its target is written), a FIFO or a device is written in place,
//! a folder is an error, a replaced file keeps its mode, and a discarded
//! or dropped write leaves nothing.
#![cfg(unix)]
use delta_files::{AtomicFile, check_distinct_outputs, landing_path};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("delta-log-atomic-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn entries(d: &PathBuf) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Files in the system's temporary folder named as staged files once
/// were (`delta-log-PID-N.partial`).
fn staged_in_tmp() -> usize {
    std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            let n = n.to_string_lossy();
            n.starts_with(&format!("delta-log-{}-", std::process::id())) && n.ends_with(".partial")
        })
        .count()
}

#[test]
fn a_symbolic_link_stays_a_link_and_its_target_is_written() {
    let d = dir("link");
    std::fs::write(d.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    AtomicFile::write(&d.join("link.json"), b"new").unwrap();
    let m = std::fs::symlink_metadata(d.join("link.json")).unwrap();
    assert!(m.file_type().is_symlink(), "the link was replaced");
    assert_eq!(std::fs::read_to_string(d.join("real.json")).unwrap(), "new");
    // A dangling link: its target is created, the link kept.
    std::os::unix::fs::symlink("later.json", d.join("dangling.json")).unwrap();
    AtomicFile::write(&d.join("dangling.json"), b"made").unwrap();
    assert!(
        std::fs::symlink_metadata(d.join("dangling.json"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read_to_string(d.join("later.json")).unwrap(),
        "made"
    );
    // A loop of links is an error, not a hang.
    std::os::unix::fs::symlink("b", d.join("a")).unwrap();
    std::os::unix::fs::symlink("a", d.join("b")).unwrap();
    assert!(AtomicFile::write(&d.join("a"), b"x").is_err());
    assert_eq!(
        entries(&d),
        [
            "a",
            "b",
            "dangling.json",
            "later.json",
            "link.json",
            "real.json"
        ]
    );
}

#[test]
fn a_replaced_file_keeps_its_mode() {
    let d = dir("mode");
    let p = d.join("s.json");
    std::fs::write(&p, "old").unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o600)).unwrap();
    AtomicFile::write(&p, b"new").unwrap();
    let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
}

#[test]
fn a_fifo_is_written_in_place_not_replaced() {
    let d = dir("fifo");
    let p = d.join("pipe");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&p)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let p = p.clone();
        std::thread::spawn(move || std::fs::read(p).unwrap())
    };
    AtomicFile::write(&p, b"through the pipe").unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe");
    assert!(std::fs::symlink_metadata(&p).unwrap().file_type().is_fifo());
    // A seeking writer (MCAP) is staged and copied in.
    let reader = {
        let p = p.clone();
        std::thread::spawn(move || std::fs::read(p).unwrap())
    };
    let staged_before = staged_in_tmp();
    let mut f = AtomicFile::create_seekable(&p).unwrap();
    f.write_all(b"staged").unwrap();
    // Staged in a file without a name: nothing to plant a link at.
    assert_eq!(f.tmp_path(), None);
    assert_eq!(staged_in_tmp(), staged_before);
    f.commit().unwrap();
    assert_eq!(reader.join().unwrap(), b"staged");
    assert!(std::fs::symlink_metadata(&p).unwrap().file_type().is_fifo());
    assert_eq!(entries(&d), ["pipe"]);
}

#[test]
fn a_device_stays_a_device_and_its_errors_are_reported() {
    AtomicFile::write(std::path::Path::new("/dev/null"), b"gone").unwrap();
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    if std::path::Path::new("/dev/full").exists() {
        let e = AtomicFile::write(std::path::Path::new("/dev/full"), b"x").unwrap_err();
        assert!(e.to_string().contains("/dev/full"), "{e}");
        assert!(
            std::fs::metadata("/dev/full")
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
}

/// A temporary file's error names the output as the user gave it (a name
/// they never typed would not say which output failed), then the
/// temporary file, and leaves the output as it was.
#[test]
fn a_temporary_files_error_names_the_output_as_given() {
    // A regular file in a folder that takes no new file, whoever runs
    // the test (Linux's /proc).
    let version = std::path::Path::new("/proc/version");
    if version.is_file() {
        let before = std::fs::read(version).unwrap();
        let e = AtomicFile::create(version).unwrap_err().to_string();
        assert!(e.starts_with("/proc/version: "), "{e}");
        assert!(e.contains("temporary file in /proc"), "{e}");
        assert_eq!(std::fs::read(version).unwrap(), before);
    }
    // The temporary file's folder gone while the output is written: the
    // commit fails, naming the output and its temporary file.
    let d = dir("gone");
    let out = d.join("x.json");
    let mut f = AtomicFile::create(&out).unwrap();
    f.write_all(b"lost").unwrap();
    std::fs::remove_dir_all(&d).unwrap();
    let e = f.commit().unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: ", out.display())), "{e}");
    assert!(e.contains("temporary file"), "{e}");
    // A write handle asked for after the commit.
    let e = f.handle().unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: ", out.display())), "{e}");
}

/// Class 1 of the hostile-input issue (round three): a link planted at
/// the name a temporary file used to get (`.STEM.partial-PID.EXT`) is
/// neither followed nor replaced, the output becomes a regular file, and
/// temporary names differ from one write to the next.
#[test]
fn a_link_planted_at_a_temporary_name_is_never_followed() {
    let d = dir("planted");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let pid = std::process::id();
    for name in [
        format!(".out.partial-{pid}.json"),
        format!(".out.partial-{pid}.json.tmp"),
    ] {
        std::os::unix::fs::symlink(&victim, d.join(name)).unwrap();
    }
    let out = d.join("out.json");
    AtomicFile::write(&out, b"result").unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(
        std::fs::symlink_metadata(&out)
            .unwrap()
            .file_type()
            .is_file()
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "result");
    // Two writes in flight at once get two names, both unguessable.
    let a = AtomicFile::create(&out).unwrap();
    let b = AtomicFile::create(&out).unwrap();
    let (na, nb) = (a.tmp_path().unwrap(), b.tmp_path().unwrap());
    assert_ne!(na, nb);
    for n in [na, nb] {
        let name = n.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".out.partial-") && name.ends_with(".json"),
            "{name}"
        );
        assert!(!name.contains(&pid.to_string()), "{name}");
    }
    drop((a, b));
    let mut left = entries(&d);
    left.retain(|n| n.contains("partial"));
    assert_eq!(left.len(), 2, "only the planted links remain: {left:?}");
}

/// Class 10: a file name as long as the system allows (here 250 bytes)
/// is written, its temporary name shortened to fit.
#[test]
fn an_output_with_a_name_of_250_bytes_is_written() {
    let d = dir("long");
    let out = d.join(format!("{}.csv", "n".repeat(246)));
    assert_eq!(out.file_name().unwrap().len(), 250);
    AtomicFile::write(&out, b"a,b\n").unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"a,b\n");
    // Multi-byte characters are cut on a character's boundary.
    let out = d.join(format!("{}.csv", "é".repeat(125)));
    AtomicFile::write(&out, b"x").unwrap();
    assert_eq!(entries(&d).len(), 2);
}

#[test]
fn a_folder_is_an_error_and_an_abandoned_write_leaves_nothing() {
    let d = dir("folder");
    let e = AtomicFile::create(&d).unwrap_err().to_string();
    assert!(e.contains("is a folder"), "{e}");
    let e = AtomicFile::create(&d.join("no/such/x.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not exist"), "{e}");
    let mut f = AtomicFile::create(&d.join("x.json")).unwrap();
    f.write_all(b"half").unwrap();
    drop(f);
    let f = AtomicFile::create(&d.join("y.json")).unwrap();
    f.discard();
    assert!(entries(&d).is_empty(), "{:?}", entries(&d));
}

#[test]
fn two_outputs_landing_on_one_file_are_refused_naming_both() {
    let d = dir("same");
    std::fs::write(d.join("real.json"), "x").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    let (a, b) = (d.join("link.json"), d.join("./real.json"));
    assert_eq!(landing_path(&a), landing_path(&b));
    let e = check_distinct_outputs(&[
        ("--out", Some(&a)),
        ("--summary", None),
        ("--csv", Some(&b)),
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("--out") && e.contains("--csv"), "{e}");
    assert!(
        check_distinct_outputs(&[("--out", Some(&a)), ("--csv", Some(&d.join("other.json")))])
            .is_ok()
    );
}
