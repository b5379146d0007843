//! The documentation's links: every markdown link and image in README.md and docs/*.md
//! that points into the repository (a file, a file's `#anchor`, or an `#anchor` of the
//! same file) resolves, and README.md stays short (at most 320 lines).
//!
//! Links inside code spans and fenced code blocks are not links and are skipped, as are
//! `http(s):` and `mailto:` targets. An anchor must be the slug of a heading of the target
//! file under GitHub's rules: the heading's text lowercased, every character that is not a
//! letter, a digit, `-`, `_` or a space removed, spaces turned into `-`, and a repeated
//! slug given `-1`, `-2`, … in order. No GPU is needed.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// The most lines README.md may have.
const README_MAX_LINES: usize = 320;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every `.md` file under docs/, as paths relative to the repository root.
fn documents() -> Vec<PathBuf> {
    let mut out = vec![PathBuf::from("README.md")];
    let mut stack = vec![PathBuf::from("docs")];
    while let Some(dir) = stack.pop() {
        let entries =
            std::fs::read_dir(root().join(&dir)).unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()));
        for entry in entries {
            let entry = entry.unwrap();
            let rel = dir.join(entry.file_name());
            if entry.file_type().unwrap().is_dir() {
                stack.push(rel);
            } else if rel.extension().is_some_and(|e| e == "md") {
                out.push(rel);
            }
        }
    }
    out.sort();
    out
}

/// `text` with fenced code blocks and code spans blanked out (every other character
/// becomes a space; newlines stay, so positions and line numbers are kept).
fn strip_code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut fence = Fence::default();
    for line in text.split_inclusive('\n') {
        if fence.in_code(line) {
            out.push_str(&blank(line));
        } else {
            out.push_str(line);
        }
    }
    strip_code_spans(&out)
}

/// Tracks fenced code blocks (``` or ~~~, three or more, closed by at least as many of
/// the same character on a line of its own) line by line.
#[derive(Default)]
struct Fence(Option<(char, usize)>);

impl Fence {
    /// Whether `line` belongs to a fenced block, its opening and closing fences included.
    fn in_code(&mut self, line: &str) -> bool {
        let trimmed = line.trim_start();
        let marker = trimmed.chars().next().filter(|c| *c == '`' || *c == '~');
        let run = marker.map_or(0, |m| trimmed.chars().take_while(|c| *c == m).count());
        match (self.0, marker) {
            (None, Some(m)) if run >= 3 => {
                self.0 = Some((m, run));
                true
            }
            (Some((m, n)), Some(c)) if c == m && run >= n && trimmed[run..].trim().is_empty() => {
                self.0 = None;
                true
            }
            (open, _) => open.is_some(),
        }
    }
}

/// Every character of `s` but newlines as a space.
fn blank(s: &str) -> String {
    s.chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect()
}

/// Blanks out code spans: a run of n backticks up to the next run of exactly n (an
/// unmatched run stays as it is, as in CommonMark).
fn strip_code_spans(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '`' {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let n = chars[i..].iter().take_while(|c| **c == '`').count();
        let mut j = i + n;
        let mut close = None;
        while j < chars.len() {
            if chars[j] == '`' {
                let m = chars[j..].iter().take_while(|c| **c == '`').count();
                if m == n {
                    close = Some(j);
                    break;
                }
                j += m;
            } else {
                j += 1;
            }
        }
        match close {
            Some(j) => {
                let span: String = chars[i..j + n].iter().collect();
                out.push_str(&blank(&span));
                i = j + n;
            }
            None => {
                out.extend(&chars[i..i + n]);
                i += n;
            }
        }
    }
    out
}

/// A link found in a document: its target as written and the 1-based line it is on.
#[derive(Debug, PartialEq)]
struct Link {
    target: String,
    line: usize,
}

/// The targets of inline links and images (`[text](target)`, `![alt](target "title")`)
/// and of reference definitions (`[label]: target`) outside code.
fn links(text: &str) -> Vec<Link> {
    let text = strip_code(text);
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let line_of = |pos: usize| text[..pos].matches('\n').count() + 1;
    let mut i = 0;
    while let Some(off) = text[i..].find("](") {
        let start = i + off + 2;
        // The destination runs to the `)` that balances the `(` (a title after a space).
        let mut depth = 1;
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'(' => depth += 1,
                b')' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                b'\n' => break,
                _ => {}
            }
            end += 1;
        }
        let inner = text[start..end].trim();
        let target = if let Some(rest) = inner.strip_prefix('<') {
            rest.split('>').next().unwrap_or("")
        } else {
            inner.split_whitespace().next().unwrap_or("")
        };
        out.push(Link { target: target.to_string(), line: line_of(start) });
        i = end.max(start);
    }
    let mut pos = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if line.len() - trimmed.len() <= 3 && trimmed.starts_with('[') && !trimmed.starts_with("[^") {
            let close = trimmed.find(']').filter(|c| trimmed[c + 1..].starts_with(':'));
            if let Some(close) = close {
                let target = trimmed[close + 2..].split_whitespace().next().unwrap_or("");
                let target = target.trim_start_matches('<').trim_end_matches('>');
                out.push(Link { target: target.to_string(), line: line_of(pos) });
            }
        }
        pos += line.len();
    }
    out.sort_by_key(|l| l.line);
    out
}

/// GitHub's anchor of a heading's text: lowercase; letters, digits, `-`, `_` and spaces
/// kept, everything else removed; spaces become `-`.
fn slug(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == '-' || *c == '_' || *c == ' ')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The text of a heading as rendered: `[text](url)` as text (so its URL does not count).
fn heading_text(raw: &str) -> String {
    let mut out = String::new();
    let mut rest = raw;
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](") else { break };
        let Some(close) = rest[open + mid..].find(')') else { break };
        out.push_str(&rest[..open]);
        out.push_str(&rest[open + 1..open + mid]);
        rest = &rest[open + mid + close + 1..];
    }
    out.push_str(rest);
    out
}

/// The anchors of a document's ATX headings (`#` … `######`, outside fenced code), in
/// order, with GitHub's `-1`, `-2`, … for repeats.
fn anchors(text: &str) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::new();
    // Fences only: a heading's own code spans are part of its text.
    let mut fence = Fence::default();
    for line in text.lines() {
        if fence.in_code(line) {
            continue;
        }
        let trimmed = line.trim_start();
        if line.len() - trimmed.len() > 3 {
            continue;
        }
        let level = trimmed.chars().take_while(|c| *c == '#').count();
        if !(1..=6).contains(&level) {
            continue;
        }
        let rest = &trimmed[level..];
        if !(rest.is_empty() || rest.starts_with(' ') || rest.starts_with('\t')) {
            continue;
        }
        // A closing run of `#` preceded by a space is not part of the text.
        let mut content = rest.trim();
        let without = content.trim_end_matches('#');
        if without.is_empty() || without.ends_with(' ') {
            content = without.trim_end();
        }
        let base = slug(&heading_text(content));
        let mut candidate = base.clone();
        let count = seen.entry(base.clone()).or_insert(0);
        while out.contains(&candidate) {
            *count += 1;
            candidate = format!("{base}-{count}");
        }
        out.push(candidate);
    }
    out
}

/// `%XX` escapes decoded (as a browser does before matching a file or an anchor).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `path` with `.` and `..` resolved lexically; `None` when it climbs out of the root.
fn normalize(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::Normal(p) => out.push(p),
            Component::RootDir | Component::Prefix(_) => {}
        }
    }
    Some(out)
}

/// Why a link of document `doc` (relative to `root`) does not resolve, or `None` when it
/// does (or is external). `read` gives a markdown file's text by its relative path.
fn check_link(
    doc: &Path,
    target: &str,
    exists: &dyn Fn(&Path) -> bool,
    read: &dyn Fn(&Path) -> Option<String>,
) -> Option<String> {
    let lower = target.to_ascii_lowercase();
    if lower.starts_with("http://") || lower.starts_with("https://") || lower.starts_with("mailto:") {
        return None;
    }
    if target.is_empty() {
        return Some("the link has no target".into());
    }
    if target.contains("://") {
        return Some("a URL scheme other than http(s) or mailto".into());
    }
    let (path_part, anchor) = match target.split_once('#') {
        Some((p, a)) => (p, Some(percent_decode(a))),
        None => (target, None),
    };
    let path_part = percent_decode(path_part.split('?').next().unwrap_or(""));
    let file = if path_part.is_empty() {
        doc.to_path_buf()
    } else {
        // `/x` is the repository's root on GitHub; anything else is relative to `doc`.
        let joined = match path_part.strip_prefix('/') {
            Some(abs) => PathBuf::from(abs),
            None => doc.parent().unwrap_or(Path::new("")).join(&path_part),
        };
        match normalize(&joined) {
            Some(p) => p,
            None => return Some(format!("`{path_part}` points outside the repository")),
        }
    };
    if !path_part.is_empty() && !exists(&file) {
        return Some(format!("{} does not exist", file.display()));
    }
    let anchor = anchor?;
    if file.extension().is_none_or(|e| e != "md") {
        return Some(format!(
            "anchor #{anchor} into {}, which is not a markdown file (no headings to match)",
            file.display()
        ));
    }
    let Some(text) = read(&file) else {
        return Some(format!("{} cannot be read", file.display()));
    };
    let found = anchors(&text);
    if found.contains(&anchor) {
        return None;
    }
    let near: Vec<&String> =
        found.iter().filter(|a| a.contains(&anchor) || anchor.contains(a.as_str())).take(3).collect();
    let hint = if near.is_empty() { String::new() } else { format!(" (similar: {near:?})") };
    Some(format!("{} has no heading with anchor #{anchor}{hint}", file.display()))
}

#[test]
fn every_link_in_readme_and_docs_resolves() {
    let root = root();
    let exists = |p: &Path| root.join(p).exists();
    let read = |p: &Path| std::fs::read_to_string(root.join(p)).ok();
    let docs = documents();
    assert!(docs.len() > 1, "found no docs/*.md beside README.md");
    let mut failures = Vec::new();
    let mut checked = 0;
    for doc in &docs {
        let text = read(doc).unwrap_or_else(|| panic!("cannot read {}", doc.display()));
        for link in links(&text) {
            checked += 1;
            if let Some(why) = check_link(doc, &link.target, &exists, &read) {
                failures.push(format!("{}:{}: link `{}`: {why}", doc.display(), link.line, link.target));
            }
        }
    }
    assert!(checked > 0, "no links found at all: the extractor is broken");
    assert!(failures.is_empty(), "{} of {checked} links do not resolve:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn readme_is_short() {
    let text = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let lines = text.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines, more than {README_MAX_LINES}: move detail into docs/ and link to it"
    );
}

#[test]
fn slugs_follow_githubs_rules() {
    assert_eq!(slug("Quick start"), "quick-start");
    assert_eq!(slug("`iisph bench --frame-output`"), "iisph-bench---frame-output");
    assert_eq!(slug("2026-12-16: mirrors that carry x_j"), "2026-12-16-mirrors-that-carry-x_j");
    assert_eq!(
        slug("Resolution study: the time step must shrink with dx"),
        "resolution-study-the-time-step-must-shrink-with-dx"
    );
    assert_eq!(
        slug("The disorder remedy (`--remedy`, default `remesh`)"),
        "the-disorder-remedy---remedy-default-remesh"
    );
    assert_eq!(slug("Neighbour search — grid & hash"), "neighbour-search--grid--hash");
    assert_eq!(slug("Écoulement à 10⁶ particules"), "écoulement-à-10⁶-particules");
    assert_eq!(anchors("# A\n## A\n### A\n"), ["a", "a-1", "a-2"]);
    assert_eq!(
        anchors("# Title #\n```sh\n# not a heading\n```\n#not either\n## [Linked](x.md) text\n"),
        ["title", "linked-text"]
    );
}

#[test]
fn links_in_code_are_skipped_and_broken_links_are_caught() {
    let doc = "See [a](b.md#x) and ![img](../assets/p.png \"title\").\n`[no](code.md)` and\n```\n[no](fence.md)\n```\n[ref]: c.md\n[two\nlines](d.md)\n";
    let targets: Vec<(String, usize)> = links(doc).into_iter().map(|l| (l.target, l.line)).collect();
    assert_eq!(
        targets,
        [
            ("b.md#x".to_string(), 1),
            ("../assets/p.png".to_string(), 1),
            ("c.md".to_string(), 6),
            ("d.md".to_string(), 8)
        ]
    );

    let files: HashMap<&str, &str> =
        [("docs/a.md", "# A\n## Part two\n"), ("docs/b.md", "# B\n"), ("assets/p.png", "")].into_iter().collect();
    let exists = |p: &Path| files.contains_key(p.to_str().unwrap());
    let read = |p: &Path| files.get(p.to_str().unwrap()).map(|s| s.to_string());
    let doc = Path::new("docs/b.md");
    let check = |t: &str| check_link(doc, t, &exists, &read);
    assert_eq!(check("a.md#part-two"), None);
    assert_eq!(check("a.md"), None);
    assert_eq!(check("#b"), None);
    assert_eq!(check("../assets/p.png"), None);
    assert_eq!(check("https://example.org/x#y"), None);
    assert_eq!(check("/docs/a.md#a"), None);
    assert!(check("a.md#part-three").unwrap().contains("no heading with anchor #part-three"));
    assert!(check("missing.md").unwrap().contains("docs/missing.md does not exist"));
    assert!(check("#nope").unwrap().contains("docs/b.md has no heading"));
    assert!(check("assets/p.png").unwrap().contains("does not exist"), "relative to the linking file");
    assert!(check("../../x.md").unwrap().contains("outside the repository"));
    assert!(check("../assets/p.png#top").unwrap().contains("not a markdown file"));
}
