//! The crate's layers (docs/architecture.md): every module of `src/` may import only from
//! the layers below its own (modules of one layer are siblings and import neither each
//! other nor anything above: a partial order), and the files inside a folder only from the
//! files below theirs. docs/architecture.md's table of the layers is checked against
//! [`LAYERS`] too. This test reads the source tree, collects every `crate::...`, `$crate::...` and
//! `super::...` path of every file (comments and strings stripped), resolves it to a
//! top-level module (and, inside a folder, to a sibling file) and fails on an upward import
//! or a cycle, naming it.
//!
//! Top-level edges count all code, test modules included: a test module that reached up a
//! layer would tie the layers together all the same. Sibling edges inside a folder leave
//! out the `#[cfg(test)]` modules: a file's tests may build their fixtures with a sibling
//! above it (the row factorizations' tests compare against the generic kernel), which is a
//! dependency of the test, not of the code.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first, each a set of sibling modules. A module may import only from
/// the modules of the layers before its own.
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["progress", "threads"],
    &["model"],
    &["certify", "mechanics"],
    &["kernel", "measures", "emulator"],
    &["search"],
];

/// The layer of top-level module `top`, if it has one.
fn rank(top: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&top))
}

/// Inside these folders the files are layered too, lowest first. (The other folders are
/// checked for cycles only.)
const FOLDER_LAYERS: &[(&str, &[&str])] = &[
    (
        "model",
        &[
            "space",
            "regions",
            "geometry",
            "contact",
            "jacobian",
            "indices",
            "problem",
            "composite",
        ],
    ),
    ("certify", &["spectrum", "force_block"]),
    (
        "kernel",
        &[
            "order",
            "blocks",
            "sampled",
            "rows",
            "relative_bounds",
            "planar",
            "candidates",
        ],
    ),
    (
        "search",
        &[
            "topk",
            "cells",
            "intervals",
            "shared",
            "work",
            "policy",
            "pass1",
            "pass2",
            "terms",
            "driver",
            "shards",
        ],
    ),
    ("measures", &["wrench", "hull", "minkowski", "task"]),
];

/// One reference found in a file.
#[derive(Debug, Clone)]
struct Reference {
    /// The absolute module path referred to (`["search", "topk", "TopK"]`).
    path: Vec<String>,
    /// Whether it sits inside a `#[cfg(test)]` module.
    in_test: bool,
    line: usize,
}

/// A source file and its module path (`src/search/topk.rs` is `["search", "topk"]`).
struct Source {
    file: PathBuf,
    module: Vec<String>,
    text: String,
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn sources(dir: &Path, prefix: &[String], out: &mut Vec<Source>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    entries.sort();
    for path in entries {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        if path.is_dir() {
            let mut p = prefix.to_vec();
            p.push(name);
            sources(&path, &p, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let mut module = prefix.to_vec();
            if name != "mod" && !(prefix.is_empty() && name == "lib") {
                module.push(name);
            }
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            out.push(Source {
                file: path,
                module,
                text,
            });
        }
    }
}

/// The text with comments, string and character literals blanked (newlines kept).
fn strip(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (c.get(i + 1) == Some(&'"') || c.get(i + 1) == Some(&'#'))
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // A raw string r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &c[i..j.min(c.len())] {
                out.push(blank(ch));
            }
            i = j;
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' && (c.get(i + 1) == Some(&'\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal (not a lifetime).
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                out.push(' ');
                i += 1;
            }
            out.push(' ');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The paths a `prefix::` at `at` continues into: `a::b` or each item of `{a::b, c}`.
fn continuations(c: &[char], mut at: usize) -> Vec<Vec<String>> {
    let mut path = Vec::new();
    loop {
        while c.get(at).is_some_and(|ch| ch.is_whitespace()) {
            at += 1;
        }
        if c.get(at) == Some(&'{') {
            // A group: split at depth-0 commas, each part continues the path.
            let mut depth = 0;
            let mut start = at + 1;
            let mut parts = Vec::new();
            let mut j = at;
            while j < c.len() {
                match c[j] {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            parts.push(start);
                            break;
                        }
                    }
                    ',' if depth == 1 => {
                        parts.push(start);
                        start = j + 1;
                    }
                    _ => {}
                }
                j += 1;
            }
            let mut all = Vec::new();
            for p in parts {
                for rest in continuations(c, p) {
                    let mut full = path.clone();
                    full.extend(rest);
                    all.push(full);
                }
            }
            return all;
        }
        let start = at;
        while c.get(at).is_some_and(|&ch| is_ident(ch)) {
            at += 1;
        }
        if at == start {
            return vec![path];
        }
        path.push(c[start..at].iter().collect());
        if c.get(at) == Some(&':') && c.get(at + 1) == Some(&':') {
            at += 2;
        } else {
            return vec![path];
        }
    }
}

/// Every `crate::`, `$crate::` and `super::` reference of one file, resolved.
fn references(src: &Source) -> Vec<Reference> {
    let text = strip(&src.text);
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    // Inline modules open at these brace depths: (depth, is a test module).
    let mut inline: Vec<(usize, bool)> = Vec::new();
    let mut depth = 0usize;
    let mut line = 1;
    let mut cfg_test_pending = false;
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
        }
        let boundary = i == 0 || !(is_ident(c[i - 1]) || c[i - 1] == ':');
        if starts(&c, i, "#[cfg(test)]") {
            cfg_test_pending = true;
        }
        if boundary && starts(&c, i, "mod ") {
            // `mod name {` opens an inline module; `mod name;` declares a file.
            let mut j = i + 4;
            while c
                .get(j)
                .is_some_and(|&ch| is_ident(ch) || ch.is_whitespace())
            {
                j += 1;
            }
            if c.get(j) == Some(&'{') {
                let test = cfg_test_pending || inline.last().is_some_and(|m| m.1);
                inline.push((depth, test));
            }
            cfg_test_pending = false;
        }
        if ch == ';' || ch == '{' {
            // The attribute was on some other item.
            cfg_test_pending = false;
        }
        if ch == '{' {
            depth += 1;
        } else if ch == '}' {
            depth -= 1;
            if inline.last().is_some_and(|m| m.0 == depth) {
                inline.pop();
            }
        }
        let in_test = inline.last().is_some_and(|m| m.1);
        if boundary && (starts(&c, i, "crate::") || starts(&c, i, "$crate::")) {
            let skip = if ch == '$' { 8 } else { 7 };
            for path in continuations(&c, i + skip) {
                out.push(Reference {
                    path,
                    in_test,
                    line,
                });
            }
            i += skip;
            continue;
        }
        if boundary && starts(&c, i, "super::") {
            // `super` climbs from the innermost module: an inline module's `super` is the
            // file's own module.
            let mut base = src.module.clone();
            base.extend(std::iter::repeat_n(String::from("<inline>"), inline.len()));
            let mut j = i;
            while starts(&c, j, "super::") {
                base.pop();
                j += 7;
            }
            for rest in continuations(&c, j) {
                let mut path: Vec<String> =
                    base.iter().filter(|s| *s != "<inline>").cloned().collect();
                if base.iter().any(|s| s == "<inline>") {
                    // Still inside the file's inline modules: a reference to the file itself.
                    path = src.module.clone();
                }
                path.extend(rest);
                out.push(Reference {
                    path,
                    in_test,
                    line,
                });
            }
            i = j;
            continue;
        }
        i += 1;
    }
    out
}

fn starts(c: &[char], at: usize, s: &str) -> bool {
    s.chars()
        .enumerate()
        .all(|(k, ch)| c.get(at + k) == Some(&ch))
}

/// The crate root's re-exports (`pub use model::{geometry, ...}`, `pub use composite::Bounds`):
/// root name -> the top-level module it comes from.
fn root_names(lib: &Source) -> BTreeMap<String, String> {
    let text = strip(&lib.text);
    let c: Vec<char> = text.chars().collect();
    let mut names = BTreeMap::new();
    let mut uses = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if starts(&c, i, "pub use ") {
            uses.extend(continuations(&c, i + 8));
        }
        i += 1;
    }
    // Repeat so that aliases of aliases resolve (`composite` -> `model`, `Bounds` -> ...).
    for _ in 0..4 {
        for path in &uses {
            let (Some(first), Some(last)) = (path.first(), path.last()) else {
                continue;
            };
            let top = if rank(first).is_some() {
                Some(first.clone())
            } else {
                names.get(first).cloned()
            };
            if let Some(top) = top {
                names.insert(last.clone(), top);
            }
        }
    }
    names
}

/// Finds a cycle in a directed graph, as the list of its nodes.
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|s| s == m).unwrap_or(0);
                    let mut c = stack[at..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Every violation of the layer rules in the tree at `src`, one message each.
fn violations(src: &Path) -> Vec<String> {
    let mut files = Vec::new();
    sources(src, &[], &mut files);
    let Some(lib) = files.iter().find(|s| s.module.is_empty()) else {
        return vec![format!("no lib.rs in {}", src.display())];
    };
    let roots = root_names(lib);
    let mut problems = Vec::new();
    for s in &files {
        if let Some(top) = s.module.first() {
            if rank(top).is_none() {
                problems.push(format!(
                    "{}: module `{top}` is in no layer of tests/layers.rs's LAYERS",
                    s.file.display()
                ));
            }
        }
    }
    let folder_files = |folder: &str| -> BTreeSet<String> {
        files
            .iter()
            .filter(|s| s.module.len() == 2 && s.module[0] == folder)
            .map(|s| s.module[1].clone())
            .collect()
    };
    let mut top_graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut folder_graphs: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for s in files.iter().filter(|s| !s.module.is_empty()) {
        let here = &s.module[0];
        for r in references(s) {
            let Some(first) = r.path.first() else {
                continue;
            };
            let target = if rank(first).is_some() {
                first.clone()
            } else if let Some(t) = roots.get(first) {
                t.clone()
            } else {
                problems.push(format!(
                    "{}:{}: `crate::{}` names no layer (add it to LAYERS or import it from its module)",
                    s.file.display(),
                    r.line,
                    r.path.join("::")
                ));
                continue;
            };
            if &target != here {
                top_graph
                    .entry(here.clone())
                    .or_default()
                    .insert(target.clone());
                if let (Some(a), Some(b)) = (rank(here), rank(&target)) {
                    if b >= a {
                        let kind = if b > a { "upward" } else { "sibling" };
                        problems.push(format!(
                            "{}:{}: {kind} import: `{here}` (layer {a}) uses `crate::{}` of `{target}` (layer {b}); LAYERS is {LAYERS:?}",
                            s.file.display(),
                            r.line,
                            r.path.join("::")
                        ));
                    }
                }
                continue;
            }
            // Inside one folder: file -> sibling file (test modules left out, see above).
            if r.in_test || s.module.len() != 2 || r.path.len() < 2 || r.path[0] != *here {
                continue;
            }
            let (me, other) = (&s.module[1], &r.path[1]);
            if me != other && folder_files(here).contains(other) {
                folder_graphs
                    .entry(here.clone())
                    .or_default()
                    .entry(me.clone())
                    .or_default()
                    .insert(other.clone());
                if let Some((_, order)) = FOLDER_LAYERS.iter().find(|(f, _)| f == here) {
                    let pos = |f: &str| order.iter().position(|o| *o == f);
                    match (pos(me), pos(other)) {
                        (Some(a), Some(b)) if b > a => problems.push(format!(
                            "{}:{}: upward import inside `{here}/`: `{me}` uses `{}` of `{other}`; the order is {order:?}",
                            s.file.display(),
                            r.line,
                            r.path.join("::")
                        )),
                        (None, _) | (_, None) => problems.push(format!(
                            "{}: `{here}/` files {me}, {other}: add them to FOLDER_LAYERS",
                            s.file.display()
                        )),
                        _ => {}
                    }
                }
            }
        }
    }
    if let Some(c) = cycle(&top_graph) {
        problems.push(format!("import cycle between layers: {}", c.join(" -> ")));
    }
    for (folder, g) in &folder_graphs {
        if let Some(c) = cycle(g) {
            problems.push(format!(
                "import cycle inside `{folder}/`: {}",
                c.join(" -> ")
            ));
        }
    }
    problems
}

#[test]
fn layers_import_only_downwards_and_without_cycles() {
    let problems = violations(&src_dir());
    assert!(
        problems.is_empty(),
        "layer violations:\n{}",
        problems.join("\n")
    );
}

/// The layers of docs/architecture.md's table "The core's layers": `(layer, module)` rows
/// `| 3 | `kernel/` | ... |`, in the table's order.
fn documented_layers() -> Vec<(usize, String)> {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/architecture.md");
    let text = std::fs::read_to_string(&doc)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", doc.display()));
    let mut rows = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.starts_with("## ") {
            inside = line == "## The core's layers";
            continue;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if !inside || cells.len() < 4 {
            continue;
        }
        let (Ok(layer), Some(module)) = (
            cells[1].parse::<usize>(),
            cells[2].trim_matches('`').split(['/', '.']).next(),
        ) else {
            continue;
        };
        rows.push((layer, module.to_string()));
    }
    rows
}

#[test]
fn the_documented_layers_are_the_checked_ones() {
    let checked: Vec<(usize, String)> = LAYERS
        .iter()
        .enumerate()
        .flat_map(|(i, l)| l.iter().map(move |m| (i, m.to_string())))
        .collect();
    assert_eq!(
        documented_layers(),
        checked,
        "docs/architecture.md's table of the core's layers (rows `| layer | `module/` | ...`) \
         must list tests/layers.rs's LAYERS, in order"
    );
}

#[test]
fn the_checker_sees_references() {
    // The checker itself: references are found in all their forms, and an upward one fails.
    let src = Source {
        file: PathBuf::from("src/model/geometry.rs"),
        module: vec!["model".into(), "geometry".into()],
        text: String::from(
            "// crate::search::x in a comment\nuse crate::{error::Result, kernel::{a, b}};\nlet s = \"crate::emulator\";\nmod tests { use super::*; use crate::search::y; }\nuse super::contact::C;\n",
        ),
    };
    let refs: Vec<String> = references(&src)
        .iter()
        .map(|r| {
            format!(
                "{}{}",
                r.path.join("::"),
                if r.in_test { " (test)" } else { "" }
            )
        })
        .collect();
    assert_eq!(
        refs,
        [
            "error::Result",
            "kernel::a",
            "kernel::b",
            "model::geometry",
            "search::y",
            "model::contact::C"
        ]
    );
}

#[test]
fn a_planted_upward_import_fails() {
    // A miniature tree with one upward import across layers and one inside a folder: the
    // checker must name both and the cycles they close.
    let root = std::env::temp_dir().join(format!("graspcore-layers-{}", std::process::id()));
    let files = [
        (
            "lib.rs",
            "pub mod emulator;\npub mod kernel;\npub mod model;\npub mod search;\n",
        ),
        ("model/mod.rs", "pub mod geometry;\n"),
        ("model/geometry.rs", "use crate::search::Plan;\n"),
        (
            "search/mod.rs",
            "mod cells;\nmod pass2;\npub use pass2::Plan;\n",
        ),
        (
            "search/cells.rs",
            "use crate::model::geometry::Point;\nuse super::pass2::Plan;\n",
        ),
        ("search/pass2.rs", "use crate::search::cells::Cell;\n"),
        ("kernel/mod.rs", "use crate::emulator::Hand;\n"),
        ("emulator/mod.rs", "pub struct Hand;\n"),
    ];
    for (path, text) in files {
        let file = root.join(path);
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        }
        std::fs::write(&file, text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    }
    let problems = violations(&root);
    let _ = std::fs::remove_dir_all(&root);
    let all = problems.join("\n");
    assert!(
        all.contains("upward import: `model` (layer 2) uses `crate::search::Plan`"),
        "{all}"
    );
    assert!(
        all.contains("upward import inside `search/`: `cells` uses `search::pass2::Plan`"),
        "{all}"
    );
    assert!(
        all.contains("sibling import: `kernel` (layer 4) uses `crate::emulator::Hand`"),
        "{all}"
    );
    assert!(
        all.contains("import cycle between layers: model -> search -> model"),
        "{all}"
    );
    assert!(
        all.contains("import cycle inside `search/`: cells -> pass2 -> cells"),
        "{all}"
    );
}
