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
