//! The documentation holds together: every relative link and image of README.md,
//! CONTRIBUTING.md, ARCHITECTURE.md and docs/*.md points at a file of the repository,
//! every `#anchor` into a Markdown page names one of its headings (GitHub's slugs), and
//! every picture in docs/ is used.
//!
//! Pure std: a small reader of the Markdown these pages use. Fenced code blocks and
//! inline code spans are not prose, so links inside them are not links. Targets with a
//! scheme (`https:`, `mailto:` ...) are not checked; a link out of the repository (to
//! `../shared/...`, say) is a failure: write such paths as plain text in backticks.

use std::collections::{BTreeSet, HashMap};
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The pages every check reads; these three must exist, and docs/*.md are added.
const ROOT_PAGES: [&str; 3] = ["README.md", "CONTRIBUTING.md", "ARCHITECTURE.md"];

/// At least this many image references across the pages (the count when the README was
/// split into docs/).
const MIN_IMAGE_REFERENCES: usize = 13;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The pages that exist, and a failure line for each required one that does not.
fn pages() -> (Vec<PathBuf>, Vec<String>) {
    let root = root();
    let mut found = Vec::new();
    let mut missing = Vec::new();
    for name in ROOT_PAGES {
        let p = root.join(name);
        if p.is_file() {
            found.push(p);
        } else {
            missing.push(format!(
                "{name}: missing (it is one of the pages this test reads)"
            ));
        }
    }
    let mut docs: Vec<PathBuf> = fs::read_dir(root.join("docs"))
        .expect("docs/ is readable")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md") && p.is_file())
        .collect();
    docs.sort();
    found.extend(docs);
    (found, missing)
}

/// `path` relative to the repository root, for messages.
fn shown(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// One link or image of a page.
#[derive(Debug)]
struct Link {
    line: usize,
    target: String,
    image: bool,
}

/// The text with fenced code blocks and inline code spans blanked out (every character
/// but the line breaks turned into a space), so that positions and line numbers stay.
fn prose(text: &str) -> Vec<char> {
    let mut out: Vec<char> = Vec::with_capacity(text.len());
    // Fenced blocks, line by line: ``` or ~~~ (three or more) opens, the same character
    // at least as many times on a line of its own closes.
    let mut fence: Option<(char, usize)> = None;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        let run = |c: char| t.chars().take_while(|&x| x == c).count();
        let blank = match fence {
            None => {
                let (c, n) = if run('`') >= 3 {
                    ('`', run('`'))
                } else {
                    ('~', run('~'))
                };
                if n >= 3 {
                    fence = Some((c, n));
                    true
                } else {
                    false
                }
            }
            Some((c, n)) => {
                let rest = t.trim_end();
                if run(c) >= n && rest.chars().all(|x| x == c) {
                    fence = None;
                }
                true
            }
        };
        if blank {
            out.extend(line.chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
        } else {
            out.extend(line.chars());
        }
    }
    // Inline code: a run of N backticks up to the next run of exactly N, within one
    // paragraph (a span may cross a line break, not a blank line). A run with no match is
    // literal text.
    let mut i = 0;
    while i < out.len() {
        if out[i] != '`' {
            i += 1;
            continue;
        }
        let n = out[i..].iter().take_while(|&&c| c == '`').count();
        let mut j = i + n;
        let mut close = None;
        while j < out.len() {
            if out[j] == '\n' {
                let mut k = j + 1;
                while k < out.len() && (out[k] == ' ' || out[k] == '\t') {
                    k += 1;
                }
                if k >= out.len() || out[k] == '\n' {
                    break;
                }
            }
            if out[j] == '`' {
                let m = out[j..].iter().take_while(|&&c| c == '`').count();
                if m == n {
                    close = Some(j + m);
                    break;
                }
                j += m;
                continue;
            }
            j += 1;
        }
        match close {
            Some(end) => {
                for c in &mut out[i..end] {
                    if *c != '\n' {
                        *c = ' ';
                    }
                }
                i = end;
            }
            None => i += n,
        }
    }
    out
}

/// Every inline link `[..](target)`, image `![..](target)` and reference definition
/// `[label]: target` of a page.
fn links(text: &str) -> Vec<Link> {
    let chars = prose(text);
    let line_of = |pos: usize| 1 + chars[..pos].iter().filter(|&&c| c == '\n').count();
    let mut found = Vec::new();
    for p in 0..chars.len().saturating_sub(1) {
        if chars[p] != ']' || chars[p + 1] != '(' || (p > 0 && chars[p - 1] == '\\') {
            continue;
        }
        // The matching '[', within the paragraph.
        let mut depth = 0usize;
        let mut start = None;
        let mut j = p;
        while j > 0 {
            j -= 1;
            match chars[j] {
                ']' => depth += 1,
                '[' if depth == 0 => {
                    start = Some(j);
                    break;
                }
                '[' => depth -= 1,
                '\n' => {
                    let before = chars[..j].iter().rev().take_while(|&&c| c != '\n');
                    if before.clone().all(|c| c.is_whitespace()) {
                        break;
                    }
                }
                _ => {}
            }
        }
        let Some(start) = start else { continue };
        let image = start > 0 && chars[start - 1] == '!';
        // The destination: <...>, or up to white space or the unbalanced ')'.
        let mut k = p + 2;
        while k < chars.len() && (chars[k] == ' ' || chars[k] == '\n') {
            k += 1;
        }
        let mut target = String::new();
        if k < chars.len() && chars[k] == '<' {
            k += 1;
            while k < chars.len() && chars[k] != '>' && chars[k] != '\n' {
                target.push(chars[k]);
                k += 1;
            }
        } else {
            let mut parens = 0usize;
            while k < chars.len() && !chars[k].is_whitespace() {
                match chars[k] {
                    '(' => parens += 1,
                    ')' if parens == 0 => break,
                    ')' => parens -= 1,
                    _ => {}
                }
                target.push(chars[k]);
                k += 1;
            }
        }
        found.push(Link {
            line: line_of(p),
            target,
            image,
        });
    }
    // Reference definitions, one a line: "[label]: target" (not footnotes "[^x]:").
    let text: String = chars.iter().collect();
    for (n, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if line.len() - t.len() > 3 || !t.starts_with('[') || t.starts_with("[^") {
            continue;
        }
        // The label: no brackets inside, ']' then ':' at once.
        let Some(end) = t.find(']') else { continue };
        if t[1..end].contains('[') || !t[end..].starts_with("]:") {
            continue;
        }
        let target = t[end + 2..].split_whitespace().next().unwrap_or("");
        let target = target.trim_start_matches('<').trim_end_matches('>');
        if !target.is_empty() {
            found.push(Link {
                line: n + 1,
                target: target.to_string(),
                image: false,
            });
        }
    }
    found
}

/// GitHub's anchor of a heading: lower case, spaces to '-', every character but letters,
/// digits, '-' and '_' dropped.
fn slug(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a page's headings (ATX headings outside code), GitHub's way: the text
/// as rendered (code spans' backticks and links' targets gone), repeated slugs numbered.
fn anchors(text: &str) -> BTreeSet<String> {
    let chars = prose(text);
    let blanked: String = chars.iter().collect();
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for (line, shown_line) in text.lines().zip(blanked.lines()) {
        // Code is blanked in `shown_line`: a '#' there starts a heading outside a fence.
        let t = shown_line.trim_start();
        if shown_line.len() - t.len() > 3 || !t.starts_with('#') {
            continue;
        }
        let hashes = t.chars().take_while(|&c| c == '#').count();
        let after = &t[hashes..];
        if hashes > 6 || !(after.is_empty() || after.starts_with(' ') || after.starts_with('\t')) {
            continue;
        }
        // The heading's own text, code spans included (their backticks are dropped below).
        let mut raw = line.trim_start()[hashes..].trim();
        // A closing run of '#' counts only after a space (or as the whole text).
        let without = raw.trim_end_matches('#');
        if without.is_empty() || without.ends_with(' ') || without.ends_with('\t') {
            raw = without.trim_end();
        }
        let rendered = link_texts(raw).replace('`', "");
        let base = slug(&rendered);
        let n = seen.entry(base.clone()).or_insert(0);
        let anchor = if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        };
        *n += 1;
        out.insert(anchor);
    }
    out
}

/// `[text](target)` turned into `text`, as a heading renders.
fn link_texts(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](") else {
            break;
        };
        let Some(close) = rest[open + mid..].find(')') else {
            break;
        };
        out.push_str(&rest[..open]);
        out.push_str(rest[open + 1..open + mid].trim_start_matches('!'));
        rest = &rest[open + mid + close + 1..];
    }
    out.push_str(rest);
    out
}

/// A target's %XX escapes decoded.
fn percent_decoded(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push(h * 16 + l);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `https:`, `mailto:` and the like: a scheme, letters first, before the first ':'.
fn has_scheme(target: &str) -> bool {
    target.split_once(':').is_some_and(|(s, _)| {
        s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "+.-".contains(c))
    })
}

/// `base/target` with `.` and `..` resolved lexically.
fn resolve(base: &Path, target: &str) -> PathBuf {
    let joined = if let Some(abs) = target.strip_prefix('/') {
        root().join(abs)
    } else {
        base.join(target)
    };
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// A link of a page, resolved.
struct Resolved {
    page: PathBuf,
    link: Link,
    /// The file or folder it points at; None for an anchor into its own page.
    file: Option<PathBuf>,
    anchor: Option<String>,
}

/// Every page's links, skipping targets with a scheme, and the failure lines of the
/// pages that are missing.
fn resolved_links() -> (Vec<Resolved>, Vec<String>) {
    let (pages, missing) = pages();
    let mut out = Vec::new();
    for page in pages {
        let text = fs::read_to_string(&page).expect("page is UTF-8");
        for link in links(&text) {
            let t = link.target.trim();
            if t.is_empty() || has_scheme(t) {
                continue;
            }
            let (path, anchor) = match t.split_once('#') {
                Some((p, a)) => (p, Some(percent_decoded(a))),
                None => (t, None),
            };
            let path = path.split_once('?').map_or(path, |(p, _)| p);
            let file = if path.is_empty() {
                None
            } else {
                Some(resolve(
                    page.parent().expect("page folder"),
                    &percent_decoded(path),
                ))
            };
            out.push(Resolved {
                page: page.clone(),
                link,
                file,
                anchor,
            });
        }
    }
    (out, missing)
}

#[test]
fn relative_links_and_images_resolve() {
    let root = root();
    let (links, mut failures) = resolved_links();
    let mut anchor_cache: HashMap<PathBuf, BTreeSet<String>> = HashMap::new();
    for Resolved {
        page,
        link,
        file,
        anchor,
    } in &links
    {
        let at = format!("{}:{}: {}", shown(page), link.line, link.target);
        let target_file = match file {
            Some(f) => {
                if !f.starts_with(&root) {
                    failures.push(format!(
                        "{at} (outside the repository: write it as plain text in backticks)"
                    ));
                    continue;
                }
                if !f.exists() {
                    failures.push(format!("{at} (no such file: {})", shown(f)));
                    continue;
                }
                f.clone()
            }
            None => page.clone(),
        };
        let Some(anchor) = anchor else { continue };
        if target_file.extension().is_none_or(|e| e != "md") || !target_file.is_file() {
            continue;
        }
        let known = anchor_cache
            .entry(target_file.clone())
            .or_insert_with(|| anchors(&fs::read_to_string(&target_file).expect("page is UTF-8")));
        if !known.contains(&anchor.to_lowercase()) {
            failures.push(format!(
                "{at} (no heading with the anchor #{anchor} in {})",
                shown(&target_file)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} broken link(s) in the documentation:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

#[test]
fn every_doc_image_is_used_and_at_least_thirteen() {
    let root = root();
    // A missing page is the other test's failure; this one counts what is there.
    let (links, _missing) = resolved_links();
    let mut failures = Vec::new();
    let referenced: BTreeSet<PathBuf> = links.iter().filter_map(|r| r.file.clone()).collect();
    let images = links.iter().filter(|r| r.link.image).count();
    let mut pngs: Vec<PathBuf> = fs::read_dir(root.join("docs"))
        .expect("docs/ is readable")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
        .collect();
    pngs.sort();
    for png in &pngs {
        if !referenced.contains(png) {
            failures.push(format!("{}: used by no page", shown(png)));
        }
    }
    if images < MIN_IMAGE_REFERENCES {
        failures.push(format!(
            "{images} image references across the pages, fewer than {MIN_IMAGE_REFERENCES}"
        ));
    }
    assert!(
        failures.is_empty(),
        "the documentation's pictures:\n  {}",
        failures.join("\n  ")
    );
}

#[test]
fn the_reader_finds_links_and_skips_code() {
    let text = "See [a](one.md) and ![pic\nacross lines](img.png).\n\
                `[not](code.md)` and ``[nor](this.md)``\n\n\
                ```\n[fenced](no.md)\n```\n\
                [![inner](i.png)](outer.md) [x](<sp ace.md> \"title\") [r]: ref.md\n\
                [def]: defined.md\n";
    let got: Vec<(usize, String, bool)> = links(text)
        .into_iter()
        .map(|l| (l.line, l.target, l.image))
        .collect();
    assert_eq!(
        got,
        vec![
            (1, "one.md".to_string(), false),
            (2, "img.png".to_string(), true),
            (8, "i.png".to_string(), true),
            (8, "outer.md".to_string(), false),
            (8, "sp ace.md".to_string(), false),
            (9, "defined.md".to_string(), false),
        ]
    );
    let a = anchors(
        "# Title\n## `report.json`\n## Colour, light & more\n## Colour, light & more\n```\n# not\n```\n",
    );
    let want: BTreeSet<String> = [
        "title",
        "reportjson",
        "colour-light--more",
        "colour-light--more-1",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    assert_eq!(a, want);
    assert_eq!(
        slug("Lookups, pixel filters and the cost curve on the GPU"),
        "lookups-pixel-filters-and-the-cost-curve-on-the-gpu"
    );
    assert_eq!(
        slug("Choices where MATH.md leaves one open"),
        "choices-where-mathmd-leaves-one-open"
    );
}

/// The first line of a methods table's place in a page; the table ends at [`TABLE_END`].
const TABLE_BEGIN: &str =
    "<!-- methods table: made by `ndfscope info --list --markdown`; tests/docs.rs checks it -->";
const TABLE_END: &str = "<!-- end of methods table -->";

/// Methods that exist only in test builds (behind the core's `test-method` feature, on
/// in this binary): their rows are not in the pages.
const TEST_ONLY: [&str; 1] = ["probe"];

/// The pages' methods tables are what `ndfscope info --list --markdown` makes from METHODS
/// and VIS_METHODS. To mend a page: `cargo run --release -- info --list --markdown` and
/// paste between the two marker lines.
#[test]
fn the_methods_tables_are_made_from_the_lists() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ndfscope"))
        .args(["info", "--list", "--markdown"])
        .output()
        .expect("run ndfscope");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let made: String = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter(|l| {
            !TEST_ONLY
                .iter()
                .any(|id| l.starts_with(&format!("| `{id}` ")))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(
        made.contains("| `linear` |") && made.contains("| `esm` |"),
        "{made}"
    );
    let mut failures = Vec::new();
    for page in ["README.md", "docs/guide.md"] {
        let text = fs::read_to_string(root().join(page)).unwrap();
        let Some(begin) = text.find(TABLE_BEGIN) else {
            failures.push(format!("{page}: no line {TABLE_BEGIN}"));
            continue;
        };
        let body = &text[begin + TABLE_BEGIN.len()..];
        let Some(end) = body.find(TABLE_END) else {
            failures.push(format!("{page}: no line {TABLE_END}"));
            continue;
        };
        let table = body[..end].trim_matches('\n');
        if table != made.trim_matches('\n') {
            failures.push(format!(
                "{page}: the methods table differs from `ndfscope info --list --markdown`; \
                 it makes:\n{made}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
