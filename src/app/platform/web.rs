//! The web build's entry (scripts/web.sh, docs/web.md): the app in the page's canvas of
//! id `ndfscope`, through eframe's web runner. What differs from the desktop stays behind
//! `cfg(target_arch = "wasm32")` where it is, with its reason.

pub use super::dialog::Pick;
use ndfscope_core::map::memory;
use std::path::PathBuf;
use std::sync::Mutex;
use wasm_bindgen::JsCast;

/// Files read (picked or dropped) and held in memory, to be opened by the next frame:
/// the picker is asked by one of the app's buttons, and its answer comes back frames
/// later, with what it was asked for.
static OPENED: Mutex<Vec<(Pick, PathBuf)>> = Mutex::new(Vec::new());
/// The app's context, to wake it when a file has been read.
static CTX: Mutex<Option<egui::Context>> = Mutex::new(None);

/// The files read for `kind` since the last call, oldest first.
pub fn take_opened(kind: Pick) -> Vec<PathBuf> {
    let mut all = OPENED.lock().unwrap_or_else(|e| e.into_inner());
    let (these, rest): (Vec<_>, Vec<_>) = all.drain(..).partition(|(k, _)| *k == kind);
    *all = rest;
    these.into_iter().map(|(_, p)| p).collect()
}

fn hold_and_open(kind: Pick, path: PathBuf, bytes: Vec<u8>) {
    memory::put(path.clone(), bytes);
    OPENED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push((kind, path));
    if let Some(c) = CTX.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
        c.request_repaint();
    }
}

fn console_error(what: &str) {
    web_sys::console::error_1(&format!("ndfscope: {what}").into());
}

/// A dropped file: its bytes read, held as `/dropped/NAME` and opened as the map.
pub fn receive(f: egui::DroppedFileHandle) {
    wasm_bindgen_futures::spawn_local(async move {
        let path = PathBuf::from("/dropped").join(f.path());
        match f.bytes_async().await {
            Ok(b) => hold_and_open(Pick::Map, path, b),
            Err(e) => console_error(&format!("cannot read the dropped {}: {e}", path.display())),
        }
    });
}

/// The browser's file picker for `kind`; the chosen file is held as `/picked/NAME` and
/// handed to whoever takes `kind` ([`take_opened`]) once read.
pub fn pick(kind: Pick) {
    let (what, extensions) = kind.filter();
    wasm_bindgen_futures::spawn_local(async move {
        let picked = rfd::AsyncFileDialog::new()
            .add_filter(what, extensions)
            .pick_file()
            .await;
        if let Some(h) = picked {
            let path = PathBuf::from("/picked").join(h.file_name());
            hold_and_open(kind, path, h.read().await);
        }
    });
}

/// What the web build says where the desktop writes a file: a page has no file system.
pub const NO_WRITES: &str =
    "saving needs the desktop app: a web page cannot write files (docs/web.md)";

/// What the web build says for a glTF mesh: a .gltf names its buffers and textures as
/// files beside it, which a page cannot read.
pub const NO_MESHES: &str = "glTF meshes need the desktop app: a web page cannot read the files a .gltf names \
     (the sphere, cylinder and torus are here)";

/// A page keeps no files between visits: restored settings whose map names a file that
/// is not held (picked or dropped in an earlier visit) open the default map instead, with
/// a note saying so for the status line.
pub fn restored(
    mut s: crate::app::settings::Settings,
) -> (crate::app::settings::Settings, Option<String>) {
    let gone: Vec<_> = s
        .map
        .input_files()
        .into_iter()
        .filter(|f| !memory::holds(f))
        .collect();
    let Some(first) = gone.first() else {
        return (s, None);
    };
    let note = format!(
        "the browser keeps no files between visits: {} is not here, the default map is shown",
        first.display()
    );
    s.map = crate::app::settings::default_map().0;
    (s, Some(note))
}

/// The lesson step shown at the last report.
static LESSON: Mutex<Option<usize>> = Mutex::new(None);

/// Writes the lesson step to the page's console when it changed since the last call
/// (`ndfscope: lesson step N of M: TITLE`, or `ndfscope: lesson closed`).
pub fn report_lesson(step: Option<usize>, titles: &[&str]) {
    let mut was = LESSON.lock().unwrap_or_else(|e| e.into_inner());
    if *was == step {
        return;
    }
    *was = step;
    let line = match step {
        Some(i) => format!(
            "ndfscope: lesson step {} of {}: {}",
            i + 1,
            titles.len(),
            titles.get(i).copied().unwrap_or("")
        ),
        None => "ndfscope: lesson closed".to_string(),
    };
    web_sys::console::info_1(&line.into());
}

/// The windows open at the last report.
static OPEN_WINDOWS: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());

/// Writes each window that opened or closed since the last call to the page's console
/// (`ndfscope: window NAME opened`), for whoever drives the page (tests/web.rs).
pub fn report_windows(windows: &[(&'static str, bool)]) {
    let mut was = OPEN_WINDOWS.lock().unwrap_or_else(|e| e.into_inner());
    for &(name, open) in windows {
        if open != was.contains(&name) {
            let what = if open { "opened" } else { "closed" };
            web_sys::console::info_1(&format!("ndfscope: window {name} {what}").into());
            if open {
                was.push(name);
            } else {
                was.retain(|n| *n != name);
            }
        }
    }
}

/// Start the app (`make`, given eframe's creation context) in the page's canvas; a
/// failure is written to the browser's console. `make` comes from app/mod.rs, so that
/// this file does not name the app (tests/layout.rs: no circles among the app's files).
/// `held`: the shipped files the app opens by path (a page has no file system), held in
/// memory under those paths.
pub fn start(
    make: fn(&eframe::CreationContext<'_>) -> Box<dyn eframe::App>,
    held: &[(&str, &'static [u8])],
) {
    for &(path, bytes) in held {
        memory::put(path, bytes);
    }
    wasm_bindgen_futures::spawn_local(async move {
        let fail = |what: String| console_error(&what);
        let Some(canvas) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("ndfscope"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            return fail("the page has no canvas of id 'ndfscope'".into());
        };
        let options = eframe::WebOptions {
            wgpu_options: crate::app::panes::gpu::wgpu_options(),
            ..Default::default()
        };
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    *CTX.lock().unwrap_or_else(|e| e.into_inner()) = Some(cc.egui_ctx.clone());
                    Ok(make(cc))
                }),
            )
            .await;
        if let Err(e) = started {
            fail(format!("cannot start: {e:?}"));
        }
    });
}
