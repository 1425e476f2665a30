//! `tracksim sweep` and `tracksim sweep merge` (docs/sweeps.md), through the binary: a sweep run
//! whole and as 3 shards (3 processes, by `--shard` and by Slurm's variables) merges to the same
//! table; a shard killed midway and started again finishes with no case lost or done twice; bad
//! sweep files fail before any case runs; the Slurm script runs one array task locally; the
//! Kubernetes manifest parses (PyYAML, tests/python); the Dockerfile's stages are consistent.
//!
//! Statics cases (microseconds) except where a case must last long enough to be killed.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_tracksim");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn scene(name: &str) -> String {
    format!("{ROOT}/scenes/{name}")
}

/// A sweep file in `dir` over the paper vehicle: a grid of 3 hull masses × 5 front free angles,
/// each with 4 Latin-hypercube samples of the hull's centre of gravity x: 60 statics cases.
fn statics_sweep(dir: &Path) -> PathBuf {
    let path = dir.join("study.sweep.toml");
    std::fs::write(
        &path,
        format!(
            r#"
scene = "{}"
run = "statics"
[[vary]]
key = "vehicle.hull.mass_kg"
values = [40000.0, 41750.575, 43000.0]
[[vary]]
key = "vehicle.left[0].free_angle_deg"
range = {{ from = 33.0, to = 37.0, step = 1.0 }}
[[vary]]
key = "vehicle.hull.cg_m[0]"
between = [0.10, 0.18]
[latin_hypercube]
samples = 4
seed = 1
"#,
            scene("paper-7wheel-torsion.toml")
        ),
    )
    .unwrap();
    path
}

fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(BIN)
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok(args: &[&str], env: &[(&str, &str)]) -> String {
    let (code, stdout, stderr) = run(args, env);
    assert_eq!(code, 0, "tracksim {args:?}: {stderr}");
    stdout
}

/// Merge `dir` and return its CSV.
fn merged_csv(dir: &Path) -> String {
    ok(&["sweep", "merge", dir.to_str().unwrap()], &[]);
    std::fs::read_to_string(dir.join("sweep.csv")).unwrap()
}

/// Three shard processes at once into `dir`, each with its own arguments and variables.
fn three_shards(
    sweep: &Path,
    dir: &Path,
    shard: impl Fn(usize) -> (Vec<String>, Vec<(String, String)>),
) {
    let children: Vec<_> = (0..3)
        .map(|i| {
            let (args, env) = shard(i);
            Command::new(BIN)
                .args([
                    "sweep",
                    sweep.to_str().unwrap(),
                    "--out",
                    dir.to_str().unwrap(),
                ])
                .args(&args)
                .env_remove("SLURM_ARRAY_TASK_ID")
                .env_remove("JOB_COMPLETION_INDEX")
                .envs(env)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let out = c.wait_with_output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // 60 cases, k mod 3: 20 each.
        assert!(stdout.contains("ran 20 cases (20 ok"), "{stdout}");
    }
}

#[test]
fn a_sweep_run_whole_and_as_three_shards_merges_to_the_same_table() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = statics_sweep(tmp.path());
    let whole = tmp.path().join("whole");
    let out = ok(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        out.contains("ran 60 cases (60 ok, 0 not settled, 0 failed)"),
        "{out}"
    );
    let table = merged_csv(&whole);
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 61, "a header and 60 cases");
    // Case numbering: the last grid key fastest, the hypercube sample fastest of all: case 4 is
    // the first mass with the second free angle (34°), its first sample.
    let head: Vec<&str> = rows[0].split(',').collect();
    let case4: Vec<&str> = rows[5].split(',').collect();
    assert_eq!(&case4[..4], ["4", "ok", "40000", "34"]);
    // Every case's wheel loads carry the whole weight (the statics' force balance, residual
    // ~1e-15): (hull + 14 × 330 kg of arms and wheels) × 9.80665 m/s² (scene and docs/paper-vehicle.md).
    let load_cols: Vec<usize> = (0..head.len())
        .filter(|&i| head[i].ends_with("_load_n"))
        .collect();
    assert_eq!(load_cols.len(), 14);
    for row in &rows[1..] {
        let cells: Vec<&str> = row.split(',').collect();
        let mass: f64 = cells[2].parse().unwrap();
        let sum: f64 = load_cols
            .iter()
            .map(|&i| cells[i].parse::<f64>().unwrap())
            .sum();
        let weight = (mass + 14.0 * 330.0) * 9.80665;
        assert!(
            (sum / weight - 1.0).abs() < 1e-9,
            "{row}: {sum} N against {weight} N"
        );
    }
    // The figure and the summary.
    assert!(whole.join("sensitivity.png").metadata().unwrap().len() > 10_000);
    let summary = std::fs::read_to_string(whole.join("summary.md")).unwrap();
    assert!(summary.contains("- ok: 60"), "{summary}");

    let sharded = tmp.path().join("sharded");
    three_shards(&sweep, &sharded, |i| {
        (vec!["--shard".into(), format!("{i}/3")], vec![])
    });
    assert_eq!(merged_csv(&sharded), table, "--shard 0/3, 1/3, 2/3");

    let slurm = tmp.path().join("slurm");
    three_shards(&sweep, &slurm, |i| {
        (
            vec![],
            vec![
                ("SLURM_ARRAY_TASK_ID".into(), i.to_string()),
                ("SLURM_ARRAY_TASK_COUNT".into(), "3".into()),
            ],
        )
    });
    assert_eq!(
        merged_csv(&slurm),
        table,
        "SLURM_ARRAY_TASK_ID 0, 1, 2 of 3"
    );

    // An Indexed Job's pod: JOB_COMPLETION_INDEX of --shard-count, into a fresh folder.
    let k8s = tmp.path().join("k8s");
    let out = ok(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            k8s.to_str().unwrap(),
            "--shard-count",
            "3",
        ],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert!(out.contains("shard 2/3: ran 20 cases"), "{out}");
    let n = std::fs::read_dir(k8s.join("cases")).unwrap().count();
    assert_eq!(n, 20);
}

#[test]
fn a_shard_killed_midway_resumes_with_no_case_lost_or_done_twice() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = tmp.path().join("settle.sweep.toml");
    // Bare settles from a drop (about 0.3-1 s each in the test build): 6 cases, long enough to
    // kill the process between two of them.
    std::fs::write(
        &sweep,
        format!(
            r#"
scene = "{}"
run = "bare_settle"
[[vary]]
key = "settle.initial_pose"
values = ["drop"]
[[vary]]
key = "vehicle.hull.mass_kg"
values = [41000.0, 41250.0, 41500.0, 41750.0, 42000.0, 42250.0]
"#,
            scene("paper-7wheel-torsion.toml")
        ),
    )
    .unwrap();
    let dir = tmp.path().join("out");
    let cases = dir.join("cases");
    let args = [
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let done = |d: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map(|r| {
                r.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "json"))
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    };
    let t0 = Instant::now();
    while done(&cases).is_empty() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no case finished in 60 s"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before a case was written"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = done(&cases);
    assert!(
        !before.is_empty() && before.len() < 6,
        "killed after {} of 6 cases",
        before.len()
    );
    let stamps: Vec<_> = before
        .iter()
        .map(|p| {
            (
                std::fs::read(p).unwrap(),
                p.metadata().unwrap().modified().unwrap(),
            )
        })
        .collect();
    let out = ok(&args, &[]);
    let skipped = before.len();
    assert!(
        out.contains(&format!("ran {} cases ({} ok", 6 - skipped, 6 - skipped))
            && out.contains(&format!("skipped {skipped} done already")),
        "{out}"
    );
    // The cases done before the kill were not run again: their files are untouched.
    for (p, (bytes, mtime)) in before.iter().zip(&stamps) {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{}", p.display());
        assert_eq!(&p.metadata().unwrap().modified().unwrap(), mtime);
    }
    let table = merged_csv(&dir);
    let statuses: Vec<&str> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(statuses, ["ok"; 6], "{table}");
}

/// The statics cases' files are not synced one by one, so after a power cut a file may be empty or
/// short: a shard started again runs such a case again, and one whose file holds another case's
/// result, and skips the rest.
#[test]
fn a_case_file_cut_short_or_of_another_case_runs_again() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = statics_sweep(tmp.path());
    let dir = tmp.path().join("out");
    let args = [
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    ok(&args, &[]);
    let whole = merged_csv(&dir);
    let case = |k: usize| dir.join("cases").join(format!("case-{k:06}.json"));
    let full = std::fs::read(case(3)).unwrap();
    std::fs::write(case(3), &full[..full.len() / 2]).unwrap();
    std::fs::write(case(7), b"").unwrap();
    std::fs::copy(case(8), case(9)).unwrap();
    let out = ok(&args, &[]);
    assert!(
        out.contains("ran 3 cases (3 ok") && out.contains("skipped 57 done already"),
        "{out}"
    );
    assert_eq!(std::fs::read(case(3)).unwrap(), full);
    assert_eq!(merged_csv(&dir), whole);
}

#[test]
fn bad_sweep_files_fail_before_any_case_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let paper = scene("paper-7wheel-torsion.toml");
    let cases = [
        (
            "unknown key",
            "[[vary]]\nkey = \"vehicle.hull.mas_kg\"\nvalues = [1.0]\n",
            vec![
                "vary[0].key",
                "`vehicle.hull.mas_kg` is not a key of the scene",
                "unknown field `mas_kg`",
            ],
        ),
        (
            "no such station",
            "[[vary]]\nkey = \"vehicle.left[9].free_angle_deg\"\nvalues = [40.0]\n",
            vec!["vary[0].key", "`vehicle.left` has 7 entries"],
        ),
        (
            "empty range",
            "[[vary]]\nkey = \"vehicle.hull.mass_kg\"\nrange = { from = 42000.0, to = 41000.0, step = 100.0 }\n",
            vec!["vary[0].range", "the range is empty"],
        ),
        (
            "a value the scene refuses",
            "[[vary]]\nkey = \"vehicle.springs.bar.torsion_bar.diameter_m\"\nvalues = [0.058, -0.01]\n",
            vec![
                "case 1",
                "diameter_m = -0.01",
                "the scene refuses it",
                "must be positive",
            ],
        ),
        (
            "a typo in the sweep file",
            "[[vary]]\nkey = \"vehicle.hull.mass_kg\"\nvalue = [1.0]\n",
            vec!["vary[0]", "unknown field `value`"],
        ),
    ];
    for (what, vary, expected) in cases {
        let sweep = tmp.path().join("bad.sweep.toml");
        std::fs::write(
            &sweep,
            format!("scene = \"{paper}\"\nrun = \"statics\"\n{vary}"),
        )
        .unwrap();
        let out = tmp.path().join(what.replace(' ', "-"));
        let (code, _, stderr) = run(
            &[
                "sweep",
                sweep.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert_eq!(code, 1, "{what}: {stderr}");
        assert!(
            stderr.contains("bad.sweep.toml"),
            "{what}: names the file: {stderr}"
        );
        for e in expected {
            assert!(stderr.contains(e), "{what}: `{e}` in: {stderr}");
        }
        assert!(!out.exists(), "{what}: nothing ran, no results folder");
    }
}

#[test]
fn the_slurm_script_runs_one_array_task_locally() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = statics_sweep(tmp.path());
    let dir = tmp.path().join("out");
    let out = Command::new("bash")
        .arg(format!("{ROOT}/deploy/slurm/sweep.sbatch"))
        .arg(&sweep)
        .env("TRACKSIM", BIN)
        .env("SWEEP_OUT", &dir)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_CPUS_PER_TASK", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("shard 1/3: ran 20 cases"), "{stdout}");
    let mut names: Vec<String> = std::fs::read_dir(dir.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected: Vec<String> = (0..60)
        .filter(|k| k % 3 == 1)
        .map(|k| format!("case-{k:06}.json"))
        .collect();
    assert_eq!(names, expected, "the cases k mod 3 = 1");
}

#[test]
fn the_kubernetes_manifest_parses_as_an_indexed_job_with_a_shared_volume() {
    let script = format!("{ROOT}/tests/python/run.sh");
    let out = Command::new(&script)
        .args(["check_k8s.py", &format!("{ROOT}/deploy/k8s/sweep-job.yaml")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Indexed Job"), "{stdout}");
}

/// The image is not built in CI (a release build of rapier takes more than 10 minutes on 2
/// cores; `docker build .` builds it, docs/sweeps.md): check what can be checked without it.
#[test]
fn the_dockerfile_is_multi_stage_and_copies_what_exists() {
    let text = std::fs::read_to_string(format!("{ROOT}/Dockerfile")).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    let stages: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("FROM "))
        .collect();
    assert!(stages.len() >= 2, "multi-stage: {stages:?}");
    assert!(
        stages[0].to_lowercase().contains(" as build"),
        "{}",
        stages[0]
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("COPY --from=build") && l.contains("tracksim")),
        "the last stage takes the binary from the build stage"
    );
    assert!(
        lines.iter().any(|l| l.contains("cargo build")
            && l.contains("--release")
            && l.contains("--locked"))
    );
    assert!(
        lines.last().unwrap().starts_with("ENTRYPOINT")
            || lines.iter().any(|l| l.starts_with("ENTRYPOINT"))
    );
    // Every path the build stage copies from the context is in the repository.
    for l in lines
        .iter()
        .filter(|l| l.starts_with("COPY ") && !l.contains("--from"))
    {
        let parts: Vec<&str> = l.split_whitespace().collect();
        for src in &parts[1..parts.len() - 1] {
            assert!(
                Path::new(ROOT).join(src).exists(),
                "COPY {src}: not in the repository"
            );
        }
    }
    let ignore = std::fs::read_to_string(format!("{ROOT}/.dockerignore")).unwrap();
    assert!(
        ignore.lines().any(|l| l.trim() == "target"),
        "the build context leaves target/ out"
    );
}

#[test]
fn a_shard_of_the_shipped_study_runs_and_the_merge_counts_the_rest_missing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("paper-design");
    let study = format!("{ROOT}/scenes/sweeps/paper-design.sweep.toml");
    let out = ok(
        &[
            "sweep",
            &study,
            "--out",
            dir.to_str().unwrap(),
            "--shard",
            "7/50",
        ],
        &[],
    );
    // 3 bar diameters × 500 hypercube samples = 1500 cases, 30 in each of 50 shards.
    assert!(out.contains("shard 7/50: ran 30 cases (30 ok"), "{out}");
    let table = merged_csv(&dir);
    assert_eq!(table.lines().count(), 1501);
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("- missing: 1470") && summary.contains("- ok: 30"),
        "{summary}"
    );
    assert!(summary.contains("## Against the goal"), "{summary}");
}

#[test]
fn a_case_without_an_equilibrium_is_a_failed_row_with_its_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = tmp.path().join("heavy.sweep.toml");
    // 200 t on the paper vehicle's bars puts the arms past their bump stops: no equilibrium.
    std::fs::write(
        &sweep,
        format!(
            "scene = \"{}\"\nrun = \"statics\"\n[[vary]]\nkey = \"vehicle.hull.mass_kg\"\nvalues = [41750.575, 200000.0]\n",
            scene("paper-7wheel-torsion.toml")
        ),
    )
    .unwrap();
    let dir = tmp.path().join("out");
    let out = ok(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        out.contains("ran 2 cases (1 ok, 0 not settled, 1 failed)"),
        "{out}"
    );
    let table = merged_csv(&dir);
    let row: Vec<&str> = table.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(&row[..3], ["1", "failed", "200000"]);
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("- 1 case (1): failed: ") && summary.contains("no static equilibrium"),
        "{summary}"
    );
}
