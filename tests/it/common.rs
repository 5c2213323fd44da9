//! What the command-line tests share: the program, its output, scratch
//! folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The program, run from the repository's root.
pub fn cowcatcher() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cowcatcher"));
    command.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")));
    command
}

/// `cowcatcher lms200 record` of `scans` scans from the device at `port`
/// (500 kBd, no probing), with `extra` options.
pub fn lms200_record(port: &str, scans: u32, extra: &[&str]) -> Output {
    cowcatcher()
        .args(["lms200", "record", "--baud", "500000", "--port", port])
        .args(["--scans", &scans.to_string()])
        .args(extra)
        .output()
        .unwrap()
}

/// A fresh, empty folder `group/<this process>/name` under the tests'
/// temporary folder.
pub fn scratch_dir(group: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(std::process::id().to_string())
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What the program wrote to standard error.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The JSON the program wrote to standard output.
pub fn json_of(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            stderr(out)
        )
    })
}

/// A Python that imports `modules` (comma-separated, as `import` takes
/// them); `None` outside CI when there is none (the caller skips, saying
/// why), a failure in CI (where `.ci/run` installs them). `packages` is
/// what pip installs them as.
pub fn python_with(modules: &str, packages: &str) -> Option<&'static str> {
    let found = ["python3", "python"].into_iter().find(|python| {
        Command::new(python)
            .args(["-c", &format!("import {modules}")])
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if found.is_none() {
        let message = format!(
            "python3 with `{modules}` is not installed (python3 -m pip install {packages})"
        );
        assert!(std::env::var_os("CI").is_none(), "{message}");
        eprintln!("SKIPPED: {message}");
    }
    found
}
