//! The source's own rules, checked on the files: no file of `src/` over 500 lines, every
//! `unsafe` in `src/` with the reason it holds beside it (a `SAFETY` comment above an
//! `unsafe` block, a `# Safety` section on an `unsafe fn`), and `unsafe` outside the
//! Vulkan layer only where the window system needs it. No GPU.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, into: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, into);
        } else if path.extension().is_some_and(|e| e == "rs") {
            into.push(path);
        }
    }
}

fn sources() -> Vec<(String, String)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    files.sort();
    assert!(files.len() > 50, "found {} source files", files.len());
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.strip_prefix(&root).expect("under the root").display().to_string(), text)
        })
        .collect()
}

/// The `unsafe` keywords of `text` that are code (not in a comment or a string), by
/// line number, with the line.
fn unsafe_lines(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let code = l.split("//").next().unwrap_or("");
            code.contains("unsafe ") || code.contains("unsafe{")
        })
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .filter(|(_, l)| !l.contains("\"unsafe"))
        .map(|(i, l)| (i + 1, l))
        .collect()
}

#[test]
fn no_source_file_is_over_500_lines() {
    let long: Vec<String> = sources()
        .iter()
        .map(|(p, t)| (p, t.lines().count()))
        .filter(|(_, n)| *n > 500)
        .map(|(p, n)| format!("{p}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "split these files (a module's tests may go to a tests.rs beside it):\n{}",
        long.join("\n")
    );
}

#[test]
fn every_unsafe_says_why_it_holds() {
    let mut missing = Vec::new();
    for (path, text) in sources() {
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in unsafe_lines(&text) {
            // The comment or doc section sits within the few lines above (a SAFETY
            // comment, or the `# Safety` section of an unsafe fn's documentation).
            let above = &lines[n.saturating_sub(7)..n - 1];
            let says = above.iter().any(|l| l.contains("SAFETY:") || l.contains("# Safety"));
            if !says {
                missing.push(format!("{path}:{n}: {}", line.trim()));
            }
        }
    }
    assert!(missing.is_empty(), "unsafe without a SAFETY comment or # Safety section:\n{}", missing.join("\n"));
}

#[test]
fn unsafe_stays_in_the_vulkan_layer() {
    // The window system's surface and extension names come from raw pointers.
    let allowed = ["src/viewer/mod.rs"];
    let outside: Vec<String> = sources()
        .iter()
        .filter(|(p, _)| !p.starts_with("src/vk/") && !allowed.contains(&p.as_str()))
        .flat_map(|(p, t)| unsafe_lines(t).into_iter().map(move |(n, l)| format!("{p}:{n}: {}", l.trim())))
        .collect();
    assert!(outside.is_empty(), "record commands through vk::Recorder instead:\n{}", outside.join("\n"));
}

#[test]
fn the_unsafe_scan_finds_what_it_should() {
    let text = "fn a() {\n    // unsafe in a comment\n    let s = \"unsafe here\";\n    unsafe { f() };\n}\n";
    let found = unsafe_lines(text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].0, 4);
}

/// The module `src/render/X.rs` or `src/render/X/...` belongs to: `X`.
fn render_module(path: &str) -> Option<String> {
    let rest = path.strip_prefix("src/render/")?;
    let first = rest.split('/').next()?;
    Some(first.trim_end_matches(".rs").to_string())
}

/// The modules of `src/render/` a file's `use` declarations name (its own excluded):
/// `super::X` from a file directly under `src/render/`, `crate::render::X` from any.
fn render_imports(path: &str, text: &str) -> Vec<String> {
    let depth = path.strip_prefix("src/render/").map_or(0, |r| r.matches('/').count());
    let file_is_mod = path.ends_with("/mod.rs");
    // `super` from src/render/a.rs or src/render/a/mod.rs is src/render.
    let super_is_render = depth == 0 || (depth == 1 && file_is_mod);
    let mut out = Vec::new();
    let code: String = text.split("#[cfg(test)]").next().unwrap_or(text).to_string();
    for statement in code.split(';') {
        // Leading comments and attributes (`#[allow(...)]`) are not the statement.
        let lines: Vec<&str> = statement.lines().map(str::trim).collect();
        let first = lines.iter().position(|l| !(l.is_empty() || l.starts_with("//") || l.starts_with("#[")));
        let Some(first) = first else { continue };
        let joined = lines[first..].join(" ");
        let s = joined.as_str();
        let s = s.strip_prefix("pub ").or_else(|| s.strip_prefix("pub(crate) ")).unwrap_or(s);
        let Some(path) = s.strip_prefix("use ") else { continue };
        let path = path.trim();
        let target = if let Some(p) = path.strip_prefix("crate::render::") {
            Some(p)
        } else if super_is_render {
            path.strip_prefix("super::")
        } else {
            None
        };
        if let Some(t) = target {
            let name: String = t.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// No module of `src/render/` reaches itself through `use` declarations (a module and
/// everything under it counted as one): the graph, the passes' interface and the frame
/// are layers, each importing only the ones below it.
#[test]
fn the_render_modules_import_one_another_without_a_circle() {
    use std::collections::{BTreeMap, BTreeSet};
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, text) in sources() {
        let Some(from) = render_module(&path) else { continue };
        if from == "mod" {
            continue;
        }
        for to in render_imports(&path, &text) {
            if to != from {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    assert!(edges.get("frame").is_some_and(|e| e.contains("graph")), "the scan reads the imports: {edges:?}");
    // Depth-first from every module: a path back to it is a circle.
    fn reach(
        edges: &BTreeMap<String, BTreeSet<String>>,
        start: &str,
        at: &str,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        for next in edges.get(at).into_iter().flatten() {
            if next == start {
                let mut circle = path.clone();
                circle.push(next.clone());
                return Some(circle);
            }
            if !path.contains(next) {
                path.push(next.clone());
                if let Some(c) = reach(edges, start, next, path) {
                    return Some(c);
                }
                path.pop();
            }
        }
        None
    }
    for start in edges.keys() {
        let mut path = vec![start.clone()];
        if let Some(circle) = reach(&edges, start, start, &mut path) {
            panic!("src/render/ imports in a circle: {}", circle.join(" -> "));
        }
    }
}

#[test]
fn the_import_scan_reads_super_and_crate_paths() {
    let text =
        "use super::graph::{A, B};\npub use crate::render::pass::Pass;\nuse crate::vk::Device;\nuse std::sync::Arc;\n\
                // a comment\n#[allow(unused_imports)]\nuse super::frame::X;";
    assert_eq!(render_imports("src/render/frame.rs", text), vec!["graph", "pass", "frame"]);
    // From a file two levels down, `super` is its own directory, not src/render.
    assert_eq!(
        render_imports("src/render/passes/ssdo.rs", "use super::Pass;\nuse crate::render::graph::X;"),
        vec!["graph"]
    );
    assert_eq!(render_module("src/render/passes/ssdo.rs").as_deref(), Some("passes"));
}

/// A pass is named by the constant its own file declares: the frame's builders
/// (`src/render/plan.rs`, `src/render/plan/`) construct no `PassName`, so a pass they
/// leave out or add is one that exists. Every pass file declares its name.
#[test]
fn the_frame_names_passes_by_the_constants_of_their_files() {
    let sources = sources();
    let builders: Vec<&(String, String)> =
        sources.iter().filter(|(p, _)| p == "src/render/plan.rs" || p.starts_with("src/render/plan/")).collect();
    assert!(builders.len() >= 5, "{} builder files", builders.len());
    for (path, text) in builders {
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(!code.contains("PassName("), "{path}:{}: a pass name made in the builder: {line}", n + 1);
            assert!(!code.contains("leave_out(\""), "{path}:{}: a pass left out by a string: {line}", n + 1);
        }
    }
    let passes: Vec<&(String, String)> =
        sources.iter().filter(|(p, _)| p.starts_with("src/render/passes/") && !p.ends_with("/mod.rs")).collect();
    for (path, text) in passes {
        let adds = text.contains(".pass(") || text.contains(".pass_part(");
        assert!(!adds || text.contains("PassName(\""), "{path} adds a pass but declares no PassName");
        assert!(!text.contains(".pass(\""), "{path}: a pass named by a string");
    }
}
