//! scripts/gpu-claim.sh, the cost claim on a GPU: its --quick run on this build's binary
//! (NDFSCOPE_BIN, so no release build here) writes a report.json per run with the GPU
//! renderer's timings for every method, and a summary. On a Vulkan device (lavapipe in
//! CI); without one the GPU test fails, unless NDFSCOPE_SKIP_GPU=1 (then it is a counted
//! skip). The failure and help tests need no device.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

#[path = "support/gpu_context.rs"]
mod gpu_context;

/// The methods of every run (the script's default).
const METHODS: [&str; 6] = ["linear", "toksvig", "gaussian", "lean", "sh", "vmf"];

/// The runs of --quick: (folder, lookup, pixel filter).
const QUICK_RUNS: [(&str, &str, &str); 2] = [
    ("bricks256-hardware", "hardware", "box"),
    ("bricks256-ewa-gaussian", "ewa", "gaussian"),
];

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/gpu-claim.sh")
}

/// A fresh folder of this test's own under the target's temporary folder.
fn fresh_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gpu-claim-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("make the test's folder");
    d
}

fn run_script(bin: &Path, args: &[&str]) -> Output {
    Command::new("bash")
        .arg(script())
        .args(args)
        .env("NDFSCOPE_BIN", bin)
        .output()
        .expect("run bash scripts/gpu-claim.sh")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A positive, finite number at `v[key]`.
fn positive(v: &Value, key: &str, what: &str) -> f64 {
    let x = v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: {key} is not a number: {}", v[key]));
    assert!(x.is_finite() && x > 0.0, "{what}: {key} = {x}");
    x
}

/// A GPU timing block: {seconds, min_seconds, max_seconds, wall_seconds, runs, clock}.
fn check_time(t: &Value, what: &str) {
    let s = positive(t, "seconds", what);
    let lo = positive(t, "min_seconds", what);
    let hi = positive(t, "max_seconds", what);
    positive(t, "wall_seconds", what);
    assert!(
        lo <= s && s <= hi,
        "{what}: median {s} outside [{lo}, {hi}]"
    );
    let runs = t["runs"].as_u64().unwrap_or(0);
    assert!((3..=50).contains(&runs), "{what}: {runs} runs (3 to 50)");
    let clock = t["clock"].as_str().unwrap_or("");
    assert!(
        clock == "timestamps" || clock == "wall-clock",
        "{what}: clock {:?}",
        t["clock"]
    );
}

fn check_report(dir: &Path, run: &str, lookup: &str, filter: &str) -> Value {
    let path = dir.join(run).join("report.json");
    let body = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let r: Value = serde_json::from_str(&body)
        .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    assert_eq!(r["renderer"], "gpu", "{run}: renderer");
    assert_eq!(r["lookup"], lookup, "{run}: lookup");
    assert_eq!(r["pixel_filter"], filter, "{run}: pixel filter");
    assert_eq!(r["camera"]["aniso"], 16, "{run}: --aniso 16");
    assert!(r["clock"].is_string(), "{run}: clock");
    let g = &r["gpu"];
    assert!(
        g["adapter"].as_str().is_some_and(|s| !s.is_empty()),
        "{run}: gpu.adapter"
    );
    assert!(g["device_type"].is_string(), "{run}: gpu.device_type");
    assert!(g["driver"].is_string(), "{run}: gpu.driver");
    assert!(
        g["software_rasteriser_on_the_cpu"].is_boolean(),
        "{run}: gpu.software_rasteriser_on_the_cpu"
    );
    // Supersampling's curve and its GPU timings, point for point.
    let curve = r["supersampling"].as_array().expect("supersampling");
    let times = r["supersampling_gpu_times"]
        .as_array()
        .expect("supersampling_gpu_times");
    assert!(!curve.is_empty(), "{run}: an empty cost curve");
    assert_eq!(
        curve.len(),
        times.len(),
        "{run}: a GPU time per curve point"
    );
    for (p, t) in curve.iter().zip(times) {
        let what = format!("{run}: supersampling at {} spp", p["spp"]);
        positive(p, "rel_rmse", &what);
        positive(p, "seconds", &what);
        check_time(t, &what);
    }
    // Every method: its GPU pass's timing, its error, and (hardware) its departure from
    // the software rule, where the method filters through the sampler.
    let methods = r["methods"].as_object().expect("methods");
    let ids: Vec<&str> = methods.keys().map(String::as_str).collect();
    assert_eq!(ids, METHODS, "{run}: the methods");
    for (id, m) in methods {
        let what = format!("{run}: {id}");
        positive(m, "rel_rmse", &what);
        positive(m, "render_seconds", &what);
        check_time(&m["gpu"]["time"], &what);
        let rule = &m["gpu"]["rule_rel_rmse"];
        if lookup == "hardware" && id != "vmf" {
            positive(&m["gpu"], "rule_rel_rmse", &what);
        } else {
            assert!(
                rule.is_null(),
                "{what}: rule_rel_rmse {rule} (no rule pane)"
            );
        }
    }
    r
}

#[test]
fn the_quick_claim_writes_every_report_with_gpu_timings_and_a_summary() {
    if gpu_context::context().is_none() {
        return; // skipped, and recorded by gpu_context
    }
    let dir = fresh_dir("quick");
    let started = std::time::Instant::now();
    let o = run_script(
        Path::new(env!("CARGO_BIN_EXE_ndfscope")),
        &["--quick", "--out", dir.to_str().expect("a UTF-8 folder")],
    );
    let (out, err) = text(&o);
    println!(
        "gpu-claim.sh --quick: {:.1} s\n{out}",
        started.elapsed().as_secs_f64()
    );
    assert!(o.status.success(), "{}\n{out}\n{err}", o.status);

    // The adapter is named before the first run.
    let named = out.find("gpu-claim: adapter: ").expect("the adapter named");
    let first_run = out.find("\n== ").expect("a run");
    assert!(named < first_run, "the adapter comes first:\n{out}");

    let mut adapters = Vec::new();
    for (run, lookup, filter) in QUICK_RUNS {
        let r = check_report(&dir, run, lookup, filter);
        let software = r["gpu"]["software_rasteriser_on_the_cpu"] == true;
        if software {
            assert!(
                err.contains("SOFTWARE RASTERISER ON THE CPU"),
                "no loud warning for a software rasteriser:\n{err}"
            );
        }
        adapters.push(r["gpu"]["adapter"].as_str().unwrap_or("").to_string());
    }
    // --quick leaves the 2k brick out, and says so.
    for run in ["brick2k-hardware", "brick2k-ewa-gaussian"] {
        assert!(!dir.join(run).exists(), "--quick ran {run}");
    }
    assert!(out.contains("skipped the 2k brick"), "{out}");

    let summary = std::fs::read_to_string(dir.join("summary.md")).expect("summary.md");
    for (run, ..) in QUICK_RUNS {
        assert!(summary.contains(run), "summary.md names {run}:\n{summary}");
    }
    assert!(
        summary.contains(&adapters[0]),
        "summary.md names the adapter"
    );
    // With python3 the summary holds the tables; without, the reports' paths.
    if Command::new("python3").arg("--version").output().is_ok() {
        assert!(summary.contains("| method | rel_rmse |"), "{summary}");
        for id in METHODS {
            assert!(summary.contains(&format!("| {id} |")), "{id}:\n{summary}");
        }
    } else {
        assert!(summary.contains("report.json"), "{summary}");
    }
}

#[test]
fn a_failed_run_stops_the_script_and_is_named() {
    // A stand-in binary: the adapter probe writes a report naming a discrete GPU, every
    // run fails with status 7.
    let dir = fresh_dir("failure");
    let stub = dir.join("ndfscope-stub");
    std::fs::write(
        &stub,
        "#!/bin/sh\n\
         case \"$*\" in\n\
         *adapter-probe*)\n\
           for a; do d=$a; done\n\
           printf '{\"gpu\": {\"adapter\": \"Stub GPU\", \"device_type\": \"DiscreteGpu\", \
         \"driver\": \"stub\", \"software_rasteriser_on_the_cpu\": false}}' > \"$d/report.json\"\n\
           exit 0;;\n\
         *) echo 'stub: this run fails' >&2; exit 7;;\n\
         esac\n",
    )
    .expect("write the stub");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&stub, std::fs::Permissions::from_mode(0o755))
            .expect("chmod the stub");
    }
    let out_dir = dir.join("out");
    let o = run_script(
        &stub,
        &[
            "--quick",
            "--out",
            out_dir.to_str().expect("a UTF-8 folder"),
        ],
    );
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(7), "{out}\n{err}");
    assert!(out.contains("gpu-claim: adapter: Stub GPU"), "{out}");
    assert!(
        !err.contains("SOFTWARE RASTERISER"),
        "a discrete GPU is not warned about:\n{err}"
    );
    assert!(
        err.contains("run 'bricks256-hardware' failed (exit status 7)"),
        "the failed run is named:\n{err}"
    );
    assert!(
        !out_dir.join("bricks256-ewa-gaussian").exists(),
        "the script went on after a failed run"
    );
    assert!(!out_dir.join("summary.md").exists());
}

#[test]
fn the_help_names_the_flags() {
    let o = run_script(Path::new("/nonexistent"), &["--help"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    for flag in [
        "--quick",
        "--out DIR",
        "--bin PATH",
        "NDFSCOPE_BIN",
        "--methods",
        "--require-hardware",
    ] {
        assert!(out.contains(flag), "--help names {flag}:\n{out}");
    }
    let bad = run_script(Path::new("/nonexistent"), &["--no-such-flag"]);
    assert_eq!(bad.status.code(), Some(2), "a usage error exits 2");
}
