//! Running the `tracksim` binary from the integration tests.

#![allow(dead_code)] // each test file uses its own part

use std::process::Command;

use serde_json::Value;

/// Run `tracksim ARGS`: (exit code, stdout, stderr).
pub fn tracksim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Run `tracksim ARGS`, which must succeed and print one JSON object on stdout.
pub fn json(args: &[&str]) -> Value {
    let (code, stdout, stderr) = tracksim(args);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout)
        .unwrap_or_else(|e| panic!("stdout is one JSON object: {e}\n{stdout}"))
}

/// Run `tests/python/run.sh ARGS` (the independent readers, in the venv it builds): its stdout,
/// which must be a success.
pub fn python_readers(args: &[&std::ffi::OsStr]) -> String {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/run.sh");
    let out = Command::new("bash")
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "tests/python/run.sh {args:?}: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}
