//! The layout holds: the core's folders are listed in lib.rs in the data's order and each
//! imports only from the ones listed above it; no two of them import each other; the
//! app's files form no circle; the core's top level and src/app/ hold few loose files.
//!
//! How it counts (ARCHITECTURE.md gives the figures): the non-test code of every .rs file
//! is read as text (test modules, `*tests*.rs` files and comments left out), and every
//! path that starts with `crate::` (in the app also `super::`) is an import of the module
//! it names first. A file that a parent declares with `mod` is part of that parent: its
//! `super::` paths into the parent are not counted (Rust's way of splitting one module
//! into files), and a `mod` declaration is not an import.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// A test file: `tests.rs`, `*_tests.rs`, `tests_*.rs` or anything under a `tests/` folder.
fn is_test_file(rel: &Path) -> bool {
    rel.components().any(|c| c.as_os_str() == "tests")
        || rel
            .file_stem()
            .and_then(|s| s.to_str())
            .is_some_and(|s| s == "tests" || s.ends_with("_tests") || s.starts_with("tests_"))
}

/// The source without comments, string literals and `#[cfg(test)]` modules.
fn code_of(src: &str) -> String {
    // Comments and strings out first (a brace in a comment must not count).
    let b = src.as_bytes();
    let mut s = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            s.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // A char literal such as '{'.
            s.push_str("' '");
            i += 3;
        } else if b[i] == b'\'' && b.get(i + 1) == Some(&b'\\') {
            i += 2;
            while i < b.len() && b[i] != b'\'' {
                i += 1;
            }
            i += 1;
            s.push_str("' '");
        } else {
            s.push(b[i] as char);
            i += 1;
        }
    }
    // Then every `#[cfg(test)]` item: a `mod name;` or a braced block.
    while let Some(at) = s.find("#[cfg(test)]") {
        let rest = &s[at..];
        let semi = rest.find(';');
        let brace = rest.find('{');
        let end = match (semi, brace) {
            (Some(a), Some(b)) if a < b => at + a + 1,
            (_, Some(b)) => {
                let mut depth = 0usize;
                let mut end = s.len();
                for (k, ch) in s[at + b..].char_indices() {
                    match ch {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = at + b + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            (Some(a), None) => at + a + 1,
            (None, None) => s.len(),
        };
        s.replace_range(at..end, "");
    }
    s
}

/// The first segments of every path that follows `prefix` (`crate::x`, `crate::{x, y::z}`).
fn imports_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut from = 0;
    while let Some(k) = code[from..].find(prefix) {
        let at = from + k;
        from = at + prefix.len();
        if at > 0 && (ident(code[..at].chars().last().unwrap()) || code[..at].ends_with(':')) {
            continue;
        }
        let rest = &code[from..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1usize;
            let mut item = String::new();
            let mut items = Vec::new();
            for ch in group.chars() {
                match ch {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => {
                        items.push(std::mem::take(&mut item));
                        continue;
                    }
                    _ => {}
                }
                if depth >= 1 {
                    item.push(ch);
                }
            }
            items.push(item);
            for it in items {
                let name: String = it.trim().chars().take_while(|c| ident(*c)).collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = rest.chars().take_while(|c| ident(*c)).collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// The core's modules in lib.rs's order.
fn lib_order(src: &Path) -> Vec<String> {
    let lib = fs::read_to_string(src.join("lib.rs")).unwrap();
    lib.lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';').to_string())
        .collect()
}

/// Which core module each `crate::` import lands in: the root's re-exports belong to
/// the module they come from.
fn core_imports() -> (Vec<String>, BTreeMap<String, BTreeSet<String>>) {
    let src = root().join("crates/ndfscope-core/src");
    let order = lib_order(&src);
    let mut files = Vec::new();
    rs_files(&src, &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap().to_path_buf();
        if is_test_file(&rel) || rel == Path::new("lib.rs") {
            continue;
        }
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        let unit = first.trim_end_matches(".rs").to_string();
        let code = code_of(&fs::read_to_string(&f).unwrap());
        for name in imports_after(&code, "crate::") {
            let target = match name.as_str() {
                "Error" | "Result" => "error".to_string(),
                n => n.to_string(),
            };
            assert!(
                order.contains(&target),
                "{}: crate::{name} is not a module lib.rs lists",
                rel.display()
            );
            if target != unit {
                edges.entry(unit.clone()).or_default().insert(target);
            }
        }
    }
    (order, edges)
}

#[test]
fn core_folders_import_only_from_folders_above_them() {
    let (order, edges) = core_imports();
    let pos = |m: &str| order.iter().position(|o| o == m).unwrap();
    let mut against = Vec::new();
    let mut pairs = Vec::new();
    for (from, tos) in &edges {
        for to in tos {
            if pos(to) > pos(from) {
                against.push(format!("{from} -> {to}"));
            }
            if from < to && edges.get(to).is_some_and(|t| t.contains(from)) {
                pairs.push(format!("{from} <-> {to}"));
            }
        }
    }
    assert!(
        order.len() >= 10,
        "lib.rs lists {} modules: {order:?}",
        order.len()
    );
    assert!(
        against.is_empty() && pairs.is_empty(),
        "imports against lib.rs's order ({order:?}): {against:?}; pairs importing each other: {pairs:?}"
    );
}

/// The importer must see imports: a made-up file with one of each form.
#[test]
fn the_import_counter_sees_every_form() {
    let src = r#"
        //! crate::doc_only is a comment
        use crate::a::B;
        use crate::{b, c::{D, E}};
        fn f() { let _ = crate::d::g(); let _ = "crate::in_string"; }
        #[cfg(test)]
        mod tests { use crate::e; }
    "#;
    let got = imports_after(&code_of(src), "crate::");
    assert_eq!(got, ["a", "b", "c", "d"]);
}

#[test]
fn loose_files_are_few() {
    let count = |dir: &Path| {
        fs::read_dir(dir)
            .unwrap()
            .filter(|e| {
                let p = e.as_ref().unwrap().path();
                p.is_file() && p.extension().is_some_and(|x| x == "rs")
            })
            .count()
    };
    let core = count(&root().join("crates/ndfscope-core/src"));
    let app = count(&root().join("src/app"));
    assert!(
        core <= 8,
        "the core's top level holds {core} .rs files (at most 8)"
    );
    assert!(app <= 6, "src/app/ holds {app} .rs files (at most 6)");
}

/// The app's module path of a file: src/app/panes/mod.rs is ["panes"], .../gpu.rs
/// ["panes", "gpu"].
fn app_module(rel: &Path) -> Vec<String> {
    let mut m: Vec<String> = rel
        .iter()
        .map(|c| c.to_str().unwrap().to_string())
        .collect();
    let last = m.pop().unwrap();
    if last != "mod.rs" {
        m.push(last.trim_end_matches(".rs").to_string());
    }
    m
}

/// The lowercase segments (modules) of every path that starts with `prefix` where a path
/// can start (not after an identifier or `::`).
fn module_paths_after(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find(prefix) {
        let start = from + k;
        from = start + prefix.len();
        let before = code[..start].chars().last();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        out.push(
            code[from..]
                .split("::")
                .map(|s| {
                    s.chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect::<String>()
                })
                .take_while(|s| s.chars().next().is_some_and(|c| c.is_ascii_lowercase()))
                .collect(),
        );
    }
    out
}

#[test]
fn the_app_files_form_no_circle() {
    let app = root().join("src/app");
    let mut files = Vec::new();
    rs_files(&app, &mut files);
    let mut modules: BTreeMap<Vec<String>, PathBuf> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&app).unwrap().to_path_buf();
        if !is_test_file(&rel) {
            modules.insert(app_module(&rel), rel);
        }
    }
    // The file a module path lands in: the longest known prefix.
    let resolve = |path: &[String]| -> Option<Vec<String>> {
        (0..=path.len())
            .rev()
            .map(|n| path[..n].to_vec())
            .find(|p| modules.contains_key(p))
    };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, rel) in &modules {
        let code = code_of(&fs::read_to_string(app.join(rel)).unwrap());
        let mut targets: Vec<(Vec<String>, bool)> = Vec::new();
        let parent: Vec<String> = m[..m.len().saturating_sub(1)].to_vec();
        for (prefix, base) in [("super::", parent.clone()), ("crate::app::", Vec::new())] {
            for mut segs in module_paths_after(&code, prefix) {
                let mut p = base.clone();
                // super::super:: climbs once more for each repetition.
                while segs.first().is_some_and(|s| s == "super") {
                    segs.remove(0);
                    p.pop();
                }
                p.extend(segs);
                targets.push((p, prefix == "super::"));
            }
        }
        // Relative paths into the modules this file declares (`mod jobs;` ... `jobs::x`).
        let declared: Vec<String> = code
            .lines()
            .filter_map(|l| {
                let l = l.trim();
                let l = l.strip_prefix("pub ").unwrap_or(l);
                let l = l.strip_prefix("pub(crate) ").unwrap_or(l);
                l.strip_prefix("mod ")?
                    .strip_suffix(';')
                    .map(str::to_string)
            })
            .collect();
        for child in &declared {
            for segs in module_paths_after(&code, &format!("{child}::")) {
                let mut p = m.clone();
                p.push(child.clone());
                p.extend(segs);
                targets.push((p, false));
            }
        }
        for (t, by_super) in targets {
            if let Some(to) = resolve(&t) {
                // super:: into the file that declares this one: the same module.
                if to != *m && !(by_super && to == parent) {
                    edges.entry(m.clone()).or_default().insert(to);
                }
            }
        }
    }
    // A circle is a strongly connected set of more than one file: look for any path back.
    let mut circles = Vec::new();
    for start in edges.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((at, path)) = stack.pop() {
            for next in edges.get(&at).into_iter().flatten() {
                if next == start {
                    circles.push(
                        path.iter()
                            .map(|p| p.join("/"))
                            .collect::<Vec<_>>()
                            .join(" -> "),
                    );
                } else if seen.insert(next.clone()) {
                    let mut p = path.clone();
                    p.push(next.clone());
                    stack.push((next.clone(), p));
                }
            }
        }
    }
    assert!(modules.len() > 20, "found only {} app files", modules.len());
    assert!(circles.is_empty(), "circles of app files: {circles:#?}");
}

/// Where a method or visibility id may be written in non-test code besides its own file and
/// the two lists: (a path ending, the string, why).
const OTHER_PLACES: [(&str, &str, &str); 1] = [(
    "crates/ndfscope-core/src/render/camera.rs",
    "gaussian",
    "the Gaussian pixel filter's name (--pixel-filter gaussian), not the method",
)];

/// The string literals of non-test code (comments and test modules left out).
fn string_literals(src: &str) -> Vec<(usize, String)> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line = 1;
    while i < b.len() {
        match b[i] {
            b'\n' => line += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    if b[i] == b'\n' {
                        line += 1;
                    }
                    i += 1;
                }
                out.push((line, src[start..i].to_string()));
            }
            b'\'' if b.get(i + 2) == Some(&b'\'') => i += 2,
            _ => {}
        }
        i += 1;
    }
    out
}

/// The source with its `#[cfg(test)]` items cut out (their lines kept empty, so line
/// numbers hold).
fn without_tests(src: &str) -> String {
    let mut s = src.to_string();
    let mut from = 0;
    while let Some(k) = s[from..].find("#[cfg(test)]") {
        let at = from + k;
        let rest = &s[at..];
        let end = match (rest.find(';'), rest.find('{')) {
            (Some(a), Some(b)) if a < b => at + a + 1,
            (_, Some(b)) => {
                let mut depth = 0usize;
                let mut end = s.len();
                let mut in_str = false;
                let bytes = s.as_bytes();
                let mut j = at + b;
                while j < bytes.len() {
                    let c = bytes[j];
                    if in_str {
                        if c == b'\\' {
                            j += 1;
                        } else if c == b'"' {
                            in_str = false;
                        }
                    } else if c == b'"' {
                        in_str = true;
                    } else if c == b'{' {
                        depth += 1;
                    } else if c == b'}' {
                        depth -= 1;
                        if depth == 0 {
                            end = j + 1;
                            break;
                        }
                    }
                    j += 1;
                }
                end
            }
            (Some(a), None) => at + a + 1,
            (None, None) => s.len(),
        };
        let blank: String = s[at..end].chars().filter(|c| *c == '\n').collect();
        s.replace_range(at..end, &blank);
        from = at + blank.len();
    }
    s
}

#[test]
fn method_and_visibility_ids_are_written_only_in_their_own_files() {
    // (The NDF methods, the visibility methods and the parallax methods.)
    use ndfscope_core::methods::METHODS;
    use ndfscope_core::shadows::vis::VIS_METHODS;
    let mut files = Vec::new();
    for dir in ["src", "crates", "examples"] {
        rs_files(&root().join(dir), &mut files);
    }
    let files: Vec<(PathBuf, String)> = files
        .into_iter()
        .filter(|f| {
            let rel = f.strip_prefix(root()).unwrap();
            !is_test_file(rel) && !rel.starts_with("crates/ndfscope-core/src/shadows/vis/tests")
        })
        .map(|f| {
            let text = fs::read_to_string(&f).unwrap();
            (f, text)
        })
        .collect();
    // Each id and the file that declares it: a method's file is its `source`; a visibility
    // method's is the file that writes `id: "..."`.
    let mut own: Vec<(&str, PathBuf)> = Vec::new();
    for e in METHODS {
        let f = files.iter().find(|(_, t)| t == e.info.source);
        own.push((
            e.info.id,
            f.expect("a method's source is one of the files").0.clone(),
        ));
    }
    for m in VIS_METHODS {
        let decl = format!("id: \"{}\"", m.id);
        let f = files.iter().find(|(_, t)| t.contains(&decl));
        own.push((
            m.id,
            f.expect("a visibility method declares its id").0.clone(),
        ));
    }
    // The parallax family declares every method in one file, its list. Its "none" is
    // also the other families' word for nothing (no geometric AA rule, no compression,
    // no colour carrier): left out here, the five others are checked.
    let parallax = root().join("crates/ndfscope-core/src/parallax/methods.rs");
    for m in ndfscope_core::parallax::methods::PARALLAX_METHODS {
        if m.id != "none" {
            own.push((m.id, parallax.clone()));
        }
    }
    let lists = [
        root().join("crates/ndfscope-core/src/methods/mod.rs"),
        root().join("crates/ndfscope-core/src/shadows/vis/mod.rs"),
        parallax.clone(),
    ];
    let mut found = Vec::new();
    for (f, text) in &files {
        let rel = f.strip_prefix(root()).unwrap().display().to_string();
        for (line, s) in string_literals(&without_tests(text)) {
            for (id, file) in &own {
                if s != *id || file == f || lists.contains(f) {
                    continue;
                }
                let allowed = OTHER_PLACES
                    .iter()
                    .any(|(p, i, _)| rel.ends_with(p) && i == id);
                if !allowed {
                    found.push(format!("{rel}:{line}: \"{id}\""));
                }
            }
        }
    }
    assert!(OTHER_PLACES.len() <= 5);
    assert!(own.len() >= 25, "{} ids", own.len());
    assert!(
        found.is_empty(),
        "ids written outside their own files (name the method through its entry, or add the \
         place to OTHER_PLACES with a reason): {found:#?}"
    );
}
