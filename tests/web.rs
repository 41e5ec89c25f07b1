//! The web build in a real browser (docs/web.md). `scripts/web.sh` builds the site, a
//! small server here serves it on 127.0.0.1, and headless Chromium, driven through the
//! DevTools protocol by tests/js/web_check.mjs (puppeteer-core), loads it at 1280x800:
//! screenshots every half second for 10 s after the load event, a click on a pane, every
//! window's shortcut, the first lesson, a file dropped on the canvas, a file chosen in
//! the picker, and the page's local storage. The tests below judge that one run (made
//! once, by whichever test comes first): what the page showed, as pixels, and what its
//! console said.
//!
//! Skipped, never passed, only where the web toolchain is absent (Debian's rustc-web,
//! cargo-web, rust-web-src and lld-16, wasm-bindgen-cli, chromium, node with
//! tests/js/node_modules): `.ci/run` installs it, so CI runs them.

use image::{GenericImageView, RgbaImage};
use ndfscope_core::skip::skip;
use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

#[allow(dead_code)]
#[path = "support/run.rs"]
mod run;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Why the web toolchain is not all here, if it is not.
fn missing_toolchain() -> Option<String> {
    // The build's own tools scripts/web.sh checks (its exit status 3), once it holds
    // the build's lock: .ci/run installs wasm-bindgen-cli under that lock.
    if !Path::new("/usr/bin/chromium").exists() {
        return Some("/usr/bin/chromium is missing (apt-get install chromium)".into());
    }
    let has = |cmd: &str| {
        Command::new(cmd)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !has("node") {
        return Some("node is missing (apt-get install nodejs npm)".into());
    }
    if !root()
        .join("tests/js/node_modules/puppeteer-core/package.json")
        .exists()
    {
        return Some(
            "tests/js/node_modules/puppeteer-core is missing: npm ci --prefix tests/js".into(),
        );
    }
    None
}

/// Serve `dir` on 127.0.0.1 (a port of the system's choosing) from a thread; the URL.
fn serve(dir: PathBuf) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1");
    let url = format!("http://{}/", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || answer(stream, &dir));
        }
    });
    url
}

/// One GET request: the file under `dir`, with the type a browser needs (application/wasm
/// for streaming compilation), or 404.
fn answer(mut stream: TcpStream, dir: &Path) {
    let mut line = String::new();
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    if reader.read_line(&mut line).is_err() {
        return;
    }
    // The rest of the request's head.
    let mut h = String::new();
    while reader.read_line(&mut h).is_ok_and(|n| n > 2) {
        h.clear();
    }
    let path = line.split_whitespace().nth(1).unwrap_or("/");
    let path = path
        .split('?')
        .next()
        .unwrap_or("/")
        .trim_start_matches('/');
    let path = if path.is_empty() { "index.html" } else { path };
    let file = dir.join(path);
    let body = (!path.contains(".."))
        .then(|| std::fs::read(&file).ok())
        .flatten();
    let kind = match file.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html",
        Some("js") => "text/javascript",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    };
    let _ = match body {
        Some(b) => stream
            .write_all(
                format!(
                    "HTTP/1.1 200 OK\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    b.len()
                )
                .as_bytes(),
            )
            .and_then(|_| stream.write_all(&b)),
        None => stream.write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"),
    };
}

/// A small normal map, `n` x `n` texels, 8-bit PNG (the files dropped on the page and
/// chosen in its picker): a height field of 16 sine waves in directions and phases drawn
/// from `seed`, whole periods across so that it tiles, its normals from the exact slopes.
fn waves_png(path: &Path, n: u32, seed: u64) {
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f32 / (1u64 << 53) as f32
    };
    let tau = std::f32::consts::TAU;
    let waves: Vec<(f32, f32, f32, f32)> = (0..16)
        .map(|_| {
            let (kx, ky) = ((next() * 12.0).round() - 6.0, (next() * 12.0).round() - 6.0);
            (kx, ky, next() * tau, 0.004 + 0.008 * next())
        })
        .collect();
    let img = RgbaImage::from_fn(n, n, |x, y| {
        let (u, v) = (x as f32 / n as f32, y as f32 / n as f32);
        let (mut sx, mut sy) = (0.0, 0.0);
        for &(kx, ky, phase, a) in &waves {
            let c = a * tau * (tau * (kx * u + ky * v) + phase).cos();
            sx += c * kx;
            sy += c * ky;
        }
        let l = (sx * sx + sy * sy + 1.0).sqrt();
        let c = |t: f32| ((t / l * 0.5 + 0.5) * 255.0).round() as u8;
        image::Rgba([c(-sx), c(-sy), c(1.0), 255])
    });
    img.save(path).expect("write a map for the page");
}

/// The page's run, made once: the report and the folder of its screenshots.
struct Run {
    report: Value,
    dir: PathBuf,
}

/// Why there is no run: the toolchain is absent (the tests skip), or the build or the
/// page failed (the tests fail, each with the same message).
enum NoRun {
    Absent(String),
    Failed(String),
}

fn the_run() -> Result<&'static Run, &'static NoRun> {
    static RUN: OnceLock<Result<Run, NoRun>> = OnceLock::new();
    RUN.get_or_init(|| {
        if let Some(why) = missing_toolchain() {
            return Err(NoRun::Absent(why));
        }
        make_run()
    })
    .as_ref()
}

/// The build the test drives: `web-check` (the same code as the site to serve, less
/// optimised: it builds in about half the time, which keeps CI within its time), or the
/// profile `NDFSCOPE_WEB_PROFILE` names (`web`, the site to serve).
fn profile() -> String {
    std::env::var("NDFSCOPE_WEB_PROFILE").unwrap_or_else(|_| "web-check".into())
}

fn make_run() -> Result<Run, NoRun> {
    let failed = NoRun::Failed;
    let profile = profile();
    let build = Command::new("bash")
        .arg(root().join("scripts/web.sh"))
        .args(["--profile", &profile])
        .output()
        .map_err(|e| failed(format!("cannot run scripts/web.sh: {e}")))?;
    let log = String::from_utf8_lossy(&build.stderr);
    if build.status.code() == Some(3) {
        return Err(NoRun::Absent(log.trim().to_string()));
    }
    if !build.status.success() {
        return Err(failed(format!(
            "scripts/web.sh failed: {}",
            &log[log.len().saturating_sub(4000)..]
        )));
    }
    eprintln!("{}", String::from_utf8_lossy(&build.stdout).trim());
    let site = root().join(match profile.as_str() {
        "web" => "target/web/site".to_string(),
        p => format!("target/web/site-{p}"),
    });
    let url = serve(site.clone());
    let dir = run::tmp("web", "chromium");
    let drop_file = dir.join("bumps.png");
    waves_png(&drop_file, 64, 1);
    let pick = dir.join("waves.png");
    waves_png(&pick, 96, 2);
    let out = Command::new("node")
        .arg(root().join("tests/js/web_check.mjs"))
        .args([url.as_str(), dir.to_str().unwrap()])
        .arg(&drop_file)
        .arg(&pick)
        .output()
        .map_err(|e| failed(format!("cannot run node: {e}")))?;
    if !out.status.success() {
        return Err(failed(format!(
            "tests/js/web_check.mjs failed: {}",
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    let text = std::fs::read_to_string(dir.join("report.json"))
        .map_err(|e| failed(format!("the page's report: {e}")))?;
    let report: Value =
        serde_json::from_str(&text).map_err(|e| failed(format!("the report: {e}")))?;
    if let Some(e) = report.get("driverError") {
        return Err(failed(format!(
            "driving the page failed: {e} (shots in {})",
            dir.display()
        )));
    }
    eprintln!("site served at {url}; screenshots in {}", dir.display());
    Ok(Run { report, dir })
}

macro_rules! run_or_skip {
    () => {
        match the_run() {
            Ok(r) => r,
            Err(NoRun::Absent(why)) => return skip(why),
            Err(NoRun::Failed(why)) => panic!("{why}"),
        }
    };
}

/// Blocks of 16x16 pixels that look like a picture rather than the UI: at least 16
/// colours, none covering 35% of the block. The UI's text and widgets sit on flat
/// backgrounds: in the side panel and the toolbar at 1280x800 the commonest colour of a
/// block covers at least 41% of it (measured on the page's screenshots); a black sky
/// has one colour.
fn textured_blocks(img: &image::DynamicImage, x0: u32, y0: u32, x1: u32, y1: u32) -> usize {
    let mut n = 0;
    for by in (y0..y1.min(img.height()).saturating_sub(15)).step_by(16) {
        for bx in (x0..x1.min(img.width()).saturating_sub(15)).step_by(16) {
            let mut counts = std::collections::HashMap::new();
            for y in by..by + 16 {
                for x in bx..bx + 16 {
                    let p = img.get_pixel(x, y).0;
                    *counts.entry([p[0], p[1], p[2]]).or_insert(0usize) += 1;
                }
            }
            let mode = counts.values().copied().max().unwrap_or(0);
            if counts.len() >= 16 && (mode as f64) < 0.35 * 256.0 {
                n += 1;
            }
        }
    }
    n
}

/// The pane area (right of the side panel, between the toolbar and the status bar) as
/// four cells, two by two, each holding a pane at 1280x800: (x0, y0, x1, y1).
fn pane_cells() -> [(u32, u32, u32, u32); 4] {
    let (x0, x1, y0, y1) = (300, 1280, 60, 780);
    let (xm, ym) = ((x0 + x1) / 2, (y0 + y1) / 2);
    [
        (x0, y0, xm, ym),
        (xm, y0, x1, ym),
        (x0, ym, xm, y1),
        (xm, ym, x1, y1),
    ]
}

/// The fewest picture blocks in a cell of the pane area.
fn panes_drawn(img: &image::DynamicImage) -> usize {
    pane_cells()
        .iter()
        .map(|&(x0, y0, x1, y1)| textured_blocks(img, x0, y0, x1, y1))
        .min()
        .unwrap()
}

/// A cell holds a pane when at least this many blocks are pictures: 40 blocks of 16x16
/// pixels are a tenth of a 400x300 pane's area (the brick map in perspective fills its
/// lower half; the sky above is black). The side panel, all UI, has none.
const PANE_BLOCKS: usize = 40;

fn open(path: &str) -> image::DynamicImage {
    image::open(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn steps(r: &Run) -> &Vec<Value> {
    r.report["steps"].as_array().expect("steps")
}

fn step<'a>(r: &'a Run, name: &str) -> &'a Value {
    steps(r)
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no step {name}"))
}

/// The step `name`, checked: its action raised no error, and the console said `text`
/// after it (`what` names it in the failure).
fn step_said<'a>(r: &'a Run, name: &str, text: &str, what: &str) -> &'a Value {
    let s = step(r, name);
    assert!(s["error"].is_null(), "{s}");
    assert!(
        s["seen"].as_str().is_some_and(|t| t.contains(text)),
        "the console did not say {what}: {s}"
    );
    s
}

/// The pixels that differ between two screenshots in (x0, y0)..(x1, y1).
fn changed(
    a: &image::DynamicImage,
    b: &image::DynamicImage,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
) -> usize {
    (x0..x1)
        .flat_map(|x| (y0..y1).map(move |y| (x, y)))
        .filter(|&(x, y)| a.get_pixel(x, y) != b.get_pixel(x, y))
        .count()
}

#[test]
fn the_panes_are_drawn_within_10_s_of_the_load_event() {
    let r = run_or_skip!();
    let shots = r.report["shots"].as_array().expect("shots");
    let drawn: Vec<(f64, usize)> = shots
        .iter()
        .map(|s| {
            let blocks = panes_drawn(&open(s["path"].as_str().unwrap()));
            (s["after_load"].as_f64().unwrap(), blocks)
        })
        .collect();
    eprintln!("seconds after the load event, fewest picture blocks in a pane's cell: {drawn:?}");
    let first = drawn.iter().find(|(_, b)| *b >= PANE_BLOCKS);
    let (t, _) = first.unwrap_or_else(|| {
        panic!(
            "no screenshot within 10 s shows four drawn panes (see {})",
            r.dir.display()
        )
    });
    assert!(*t <= 10.5, "the panes first drawn at {t} s");
    // The criterion tells the UI from pictures: the side panel holds none.
    let last = open(shots.last().unwrap()["path"].as_str().unwrap());
    assert_eq!(
        textured_blocks(&last, 0, 50, 290, 770),
        0,
        "the side panel looks like a picture"
    );
    // Still drawn at the end (not a flash of a first frame).
    assert!(drawn.last().unwrap().1 >= PANE_BLOCKS);
    let frames: Vec<f64> = r.report["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    let mut dt: Vec<f64> = frames.windows(2).map(|w| w[1] - w[0]).collect();
    dt.sort_by(f64::total_cmp);
    if !dt.is_empty() {
        eprintln!(
            "first view at {t} s after the load event; frame interval while the reference \
             converges: median {:.0} ms, max {:.0} ms over {} frames",
            dt[dt.len() / 2],
            dt[dt.len() - 1],
            dt.len()
        );
    }
}

#[test]
fn the_console_holds_no_error() {
    let r = run_or_skip!();
    let errors: Vec<&Value> = r.report["console"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| {
            m["type"] == "error"
                || (m["type"] == "warn"
                    && m["text"].as_str().unwrap_or("").starts_with("ndfscope:"))
        })
        .collect();
    assert!(errors.is_empty(), "the console's errors: {errors:?}");
    let page = r.report["pageErrors"].as_array().unwrap();
    assert!(page.is_empty(), "the page's uncaught errors: {page:?}");
    let failed = r.report["failed"].as_array().unwrap();
    assert!(failed.is_empty(), "failed requests: {failed:?}");
    // The app did speak (so an empty list is not a page that never ran).
    let said = r.report["console"].as_array().unwrap().iter().any(|m| {
        m["text"]
            .as_str()
            .is_some_and(|t| t.contains("adsk_bricks_10_normal_256.exr"))
    });
    assert!(
        said,
        "the console never named the default map: {:?}",
        r.report["console"]
    );
}

#[test]
fn a_click_on_a_pane_opens_the_inspector() {
    let r = run_or_skip!();
    let s = step_said(
        r,
        "click a pane",
        "window inspector opened",
        "the inspector opened",
    );
    // And it is there to see: the right of the window changed from the last first-view
    // shot (the inspector docks on the right).
    let before = open(
        r.report["shots"].as_array().unwrap().last().unwrap()["path"]
            .as_str()
            .unwrap(),
    );
    let after = open(s["shot"].as_str().unwrap());
    let changed = changed(&before, &after, (980, 100, 1280, 700));
    assert!(
        changed > 300 * 600 / 4,
        "only {changed} pixels changed where the inspector opens"
    );
}

#[test]
fn every_window_opens_and_closes_from_its_shortcut() {
    let r = run_or_skip!();
    let mut opened = 0;
    for s in steps(r) {
        let name = s["name"].as_str().unwrap();
        let Some(window) = name.strip_prefix("open ").or(name.strip_prefix("close ")) else {
            continue;
        };
        let verb = if name.starts_with("open") {
            "opened"
        } else {
            "closed"
        };
        step_said(r, name, &format!("window {window} {verb}"), name);
        opened += (verb == "opened") as usize;
    }
    assert_eq!(
        opened, 8,
        "plot, cost curve, shadows, parallax, colour, environment, shimmer, help"
    );
}

/// The step's console line names `file` as the map shown (the status line's summary,
/// not a refusal), and the four panes show it: in each cell of the pane area at least a
/// twentieth of the pixels differ from the screenshot before (the brick map, or the map
/// opened before; the black sky above the horizon stays black, and linear MIP's pane is
/// mostly dark: 7 to 9% of its cell changed in the runs here, where a pane's label alone
/// is a few hundred pixels).
fn opened(r: &Run, step_name: &str, file: &str) {
    let i = steps(r)
        .iter()
        .position(|s| s["name"] == step_name)
        .unwrap_or_else(|| panic!("no step {step_name}"));
    let s = &steps(r)[i];
    assert!(s["error"].is_null(), "{s}");
    let seen = s["seen"]
        .as_str()
        .unwrap_or_else(|| panic!("the console never named {file}: {s}"));
    assert!(
        seen.contains(file) && seen.contains("texels") && !seen.contains("cannot"),
        "{seen}"
    );
    let before = open(steps(r)[i - 1]["shot"].as_str().unwrap());
    let after = open(s["shot"].as_str().unwrap());
    for (x0, y0, x1, y1) in pane_cells() {
        let changed = changed(&before, &after, (x0, y0, x1, y1));
        let all = ((x1 - x0) * (y1 - y0)) as usize;
        assert!(
            changed * 20 >= all,
            "the pane in ({x0}, {y0})..({x1}, {y1}) did not change on opening {file}: \
             {changed} of {all} pixels"
        );
    }
}

#[test]
fn a_file_dropped_on_the_page_opens() {
    let r = run_or_skip!();
    opened(r, "drop bumps.png", "bumps.png");
}

#[test]
fn the_file_picker_opens_the_chosen_map() {
    let r = run_or_skip!();
    opened(r, "pick waves.png", "waves.png");
}

#[test]
fn the_settings_are_kept_in_local_storage() {
    let r = run_or_skip!();
    let stored = r.report["storage"]["app"]
        .as_str()
        .unwrap_or_else(|| panic!("no settings in local storage: {}", r.report["storage"]));
    // Saved when the canvas lost focus, after the picked map was shown: it names it.
    assert!(
        stored.contains("/picked/waves.png"),
        "the stored settings do not name the last map: {stored}"
    );
}

#[test]
fn the_first_lesson_opens_from_the_menu() {
    let r = run_or_skip!();
    step_said(
        r,
        "lesson 1 from the menu",
        "lesson step 1 of",
        "the first lesson step is shown",
    );
}
