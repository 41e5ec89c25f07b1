//! The outside readers the export tests run: three.js under node (tests/js) and
//! scripts that print one JSON object.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// tests/js with three.js installed, and node's version; or why not (the caller skips).
pub fn three_js() -> Result<(PathBuf, String), &'static str> {
    let js = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/js");
    let node = match Command::new("node").arg("--version").output() {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        _ => return Err("node is not installed (apt-get install nodejs npm)"),
    };
    if !js.join("node_modules/three/package.json").exists() {
        return Err("tests/js/node_modules/three is missing: run npm ci --prefix tests/js");
    }
    Ok((js, node))
}

/// Run a reader's script and parse the one JSON object it prints; a failure names
/// `what` and gives its stderr.
pub fn run_json(cmd: &mut Command, what: &str) -> serde_json::Value {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&String::from_utf8_lossy(&out.stdout))
        .unwrap_or_else(|e| panic!("{what}: its output: {e}"))
}
