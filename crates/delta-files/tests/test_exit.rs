//! The temporary files of outputs in progress, removed on request (what a
//! process about to exit without unwinding calls). Its own test binary:
//! the removal takes every temporary file of the process, which other
//! tests running beside it would lose.
#![cfg(unix)]
use delta_files::AtomicFile;

/// What a process exiting without unwinding (a second Ctrl-C) calls: the
/// temporary files of its outputs in progress are removed, the outputs
/// left as they were.
#[test]
fn partial_files_are_removed_on_request() {
    let d = std::env::temp_dir().join(format!("delta-files-exit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let entries = |d: &std::path::Path| -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    std::fs::write(d.join("kept.json"), "old").unwrap();
    let mut f = AtomicFile::create(&d.join("kept.json")).unwrap();
    f.write_all(b"half").unwrap();
    let tmp = f.tmp_path().unwrap().to_path_buf();
    assert!(tmp.exists());
    delta_files::remove_partial_files();
    assert!(!tmp.exists());
    assert_eq!(entries(&d), ["kept.json"]);
    assert_eq!(std::fs::read_to_string(d.join("kept.json")).unwrap(), "old");
    f.discard();
}
