//! Faults (issue 22, item 5): output into a full disk, a read-only folder and a folder that does
//! not exist; SIGINT and SIGTERM during a tracked settle and during a drive; SIGKILL during a
//! recording. The final file name never holds a partial file; what an interrupted run leaves is
//! readable by an MCAP reader (the `mcap` crate, not the recorder's writer) to its last chunk; the
//! exit code says what happened: 0 done, 1 failed, 2 usage, 128 + the signal when one stopped
//! the run (130 SIGINT, 143 SIGTERM). docs/reliability.md has the table.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const PAPER_TEXT: &str = include_str!("../scenes/paper-7wheel-torsion.toml");
const DRIVE_TEXT: &str = include_str!("../scenes/drive/paper-7wheel-torsion-drive.toml");

fn tracksim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tracksim"))
}

/// The paper scene, settled on its road wheels (fast: these cases are about the output).
fn paper(dir: &Path) -> PathBuf {
    let path = dir.join("paper.toml");
    std::fs::write(&path, PAPER_TEXT).unwrap();
    path
}

fn run(args: &[&str]) -> (i32, String) {
    let out = tracksim().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_recording_into_a_full_disk_fails_and_leaves_the_device_alone() {
    let dir = tempfile::tempdir().unwrap();
    let scene = paper(dir.path());
    let (code, stderr) = run(&[
        "settle",
        scene.to_str().unwrap(),
        "--no-track",
        "--mcap",
        "/dev/full",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("/dev/full") && stderr.contains("No space left on device"),
        "{stderr}"
    );
    // Renaming a finished recording onto it once replaced the device with a file (as root).
    let meta = std::fs::metadata("/dev/full").unwrap();
    assert!(!meta.is_file(), "/dev/full is still a device");
}

#[test]
fn outputs_into_a_read_only_or_missing_folder_fail_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let scene = paper(dir.path());
    // /proc takes no new files, whoever runs the test (a chmod'ed folder does not stop root).
    for target in [
        "/proc/tracksim-fault.mcap".to_string(),
        dir.path()
            .join("no/such/folder/run.mcap")
            .display()
            .to_string(),
    ] {
        let (code, stderr) = run(&[
            "settle",
            scene.to_str().unwrap(),
            "--no-track",
            "--mcap",
            &target,
        ]);
        assert_eq!(code, 1, "{target}: {stderr}");
        assert!(
            stderr.contains(&target) && stderr.contains("creating a temporary file"),
            "{target}: {stderr}"
        );
        assert!(!Path::new(&target).exists());
    }
    // `run --out` creates its folder; where it cannot, it says which.
    let (code, stderr) = run(&[
        "run",
        scene.to_str().unwrap(),
        "--no-track",
        "--out",
        "/proc/tracksim-fault",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("/proc/tracksim-fault"), "{stderr}");
    // Nothing of the run was left in the scene's folder either.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["paper.toml"], "{names:?}");
}

/// A tracked settle that cannot finish (an unreachable speed tolerance, a long time limit),
/// recorded to `mcap`.
fn endless_tracked_settle(dir: &Path, mcap: &Path) -> Child {
    let text = PAPER_TEXT.replacen(
        "[settle]\n",
        "[settle]\nmax_time_s = 600.0\nhull_speed_tol_mps = 1e-30\n",
        1,
    );
    let scene = dir.join("endless.toml");
    std::fs::write(&scene, text).unwrap();
    recorded_settle(&scene, mcap)
}

/// `tracksim settle SCENE --mcap MCAP`, its stderr piped.
fn recorded_settle(scene: &Path, mcap: &Path) -> Child {
    tracksim()
        .args([
            "settle",
            scene.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The hidden temporary file a recording to `mcap` is written to, once it exists.
fn temp_of(mcap: &Path) -> Option<PathBuf> {
    let prefix = format!(".{}.", mcap.file_name()?.to_string_lossy());
    std::fs::read_dir(mcap.parent()?)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(&prefix))
        })
}

/// Wait (at most `limit`) until `ready` holds.
fn wait_for(limit: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < limit, "gave up waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn signal(child: &Child, sig: &str) {
    let status = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// The `result` metadata record's `status`, read with the `mcap` crate from the file's summary.
fn recorded_status(path: &Path) -> String {
    let buf = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&buf)
        .expect("a summary")
        .expect("the file has a summary section");
    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "result")
        .expect("a result metadata record");
    let meta = mcap::read::metadata(&buf, index).unwrap();
    meta.metadata["status"].clone()
}

/// Messages an MCAP reader decodes from a file that may end anywhere (no footer, a chunk cut
/// short): it reads on to the first damaged record.
fn readable_messages(path: &Path) -> usize {
    let buf = std::fs::read(path).unwrap();
    let stream =
        mcap::MessageStream::new_with_options(&buf, mcap::read::Options::IgnoreEndMagic.into())
            .expect("the header reads");
    let mut n = 0;
    for m in stream {
        match m {
            Ok(_) => n += 1,
            Err(e) => {
                eprintln!("{}: reading stops after {n} messages: {e}", path.display());
                break;
            }
        }
    }
    n
}

/// A recorded run stopped by `sig` finishes its file, marked interrupted, and exits 128 + the
/// signal's number.
fn assert_stopped_by(child: Child, sig: &str, code: i32, mcap: &Path) {
    signal(&child, sig);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{sig}: {stderr}");
    assert!(stderr.contains("interrupted at t ="), "{stderr}");
    assert!(temp_of(mcap).is_none(), "no temporary file is left");
    assert_eq!(recorded_status(mcap), "interrupted");
    assert!(readable_messages(mcap) > 100);
}

#[test]
fn sigterm_and_sigint_during_a_tracked_settle_finish_the_recording() {
    for (sig, code) in [("TERM", 143), ("INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let mcap = dir.path().join("settle.mcap");
        let child = endless_tracked_settle(dir.path(), &mcap);
        // The track built and stepping: a first chunk of the recording written.
        wait_for(Duration::from_secs(120), "the recording", || {
            temp_of(&mcap).is_some_and(|t| std::fs::metadata(t).is_ok_and(|m| m.len() > 100_000))
        });
        assert_stopped_by(child, sig, code, &mcap);
    }
}

#[test]
fn sigint_and_sigterm_during_a_drive_finish_the_recording() {
    // A 3 m drive at 2 km/h: the settle, then the drive's progress lines on stderr.
    assert!(DRIVE_TEXT.contains("distance_m = 10.0") && DRIVE_TEXT.contains("speed_kmh = 0.5"));
    let text = DRIVE_TEXT
        .replacen("distance_m = 10.0", "distance_m = 3.0", 1)
        .replacen("speed_kmh = 0.5", "speed_kmh = 2.0", 1);
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("drive.toml");
        std::fs::write(&scene, &text).unwrap();
        let mcap = dir.path().join("drive.mcap");
        let mut child = recorded_settle(&scene, &mcap);
        let stderr = child.stderr.take().unwrap();
        let mut lines = BufReader::new(stderr).lines();
        let mut seen = Vec::new();
        loop {
            let line = lines
                .next()
                .unwrap_or_else(|| panic!("the run ended before its drive: {seen:?}"))
                .unwrap();
            if line.contains("m driven") {
                break;
            }
            seen.push(line);
        }
        signal(&child, sig);
        let rest: Vec<String> = lines.map_while(Result::ok).collect();
        let status = child.wait().unwrap();
        let rest = rest.join("\n");
        assert_eq!(status.code(), Some(code), "{sig}: {rest}");
        assert!(rest.contains("interrupted at t ="), "{rest}");
        assert!(temp_of(&mcap).is_none(), "no temporary file is left");
        assert_eq!(recorded_status(&mcap), "interrupted");
        assert!(readable_messages(&mcap) > 100);
    }
}

#[test]
fn sigkill_during_a_recording_leaves_no_final_file_and_a_readable_temporary_one() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("killed.mcap");
    let mut child = endless_tracked_settle(dir.path(), &mcap);
    // Several zstd chunks (768 KiB each before compression) in the file.
    wait_for(Duration::from_secs(120), "a few chunks", || {
        temp_of(&mcap).is_some_and(|t| std::fs::metadata(t).is_ok_and(|m| m.len() > 600_000))
    });
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), None, "ended by the signal");
    assert!(
        !mcap.exists(),
        "the final name never holds a partial recording"
    );
    let temp = temp_of(&mcap).expect("the temporary file stays, as a record of the run");
    let n = readable_messages(&temp);
    assert!(n > 100, "{n} messages readable from {}", temp.display());
}
