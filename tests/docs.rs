//! The documentation: the settings reference is what the code generates, every link
//! resolves, the README stays short, and no tracked text speaks of how or when the
//! project was made (that history is `git log`'s). No GPU.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The repository's tracked files (`git ls-files`), as paths relative to its root.
fn tracked_files() -> Vec<PathBuf> {
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output()
        .expect("git ls-files: the docs test reads the tracked files through git");
    assert!(out.status.success(), "git ls-files failed: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
        .split(|b| *b == 0)
        .filter(|p| !p.is_empty())
        .map(|p| PathBuf::from(String::from_utf8_lossy(p).as_ref()))
        .collect()
}

/// Every Markdown file of the documentation: the README, CONTRIBUTING and docs/.
fn markdown_files() -> Vec<PathBuf> {
    tracked_files()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .filter(|p| p.starts_with("docs") || p.parent() == Some(Path::new("")) || p.starts_with("assets"))
        .collect()
}

#[test]
fn the_settings_reference_is_what_the_code_generates() {
    let path = root().join("docs/user/settings.md");
    let written = std::fs::read_to_string(&path).expect("docs/user/settings.md");
    let generated = ssdo::settings::reference_markdown();
    assert!(
        written == generated,
        "docs/user/settings.md differs from the settings table in src/settings/table.rs: run \
         `cargo run --release -- settings --markdown > docs/user/settings.md`"
    );
    // Every setting is in it, with its default.
    let defaults = ssdo::Settings::default();
    for d in ssdo::settings::KNOWN {
        let row = format!("| `{}` | {} | `{}` |", d.key, d.values, defaults.get(d.key).unwrap());
        assert!(written.contains(&row), "settings.md has no row {row}");
    }
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The lines of a Markdown text outside its fenced code blocks.
fn prose_lines(text: &str) -> Vec<&str> {
    let mut in_code = false;
    text.lines()
        .filter(|line| {
            let fence = line.trim_start().starts_with("```");
            in_code ^= fence;
            !fence && !in_code
        })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> BTreeSet<String> {
    prose_lines(text)
        .into_iter()
        .filter(|line| line.starts_with('#'))
        .map(|line| anchor(line.trim_start_matches('#').replace('`', "").as_str()))
        .collect()
}

/// The targets of a Markdown file's links and images (`[text](target)`), outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose_lines(text) {
        // Inline code spans may hold `](` as text: leave them out.
        let mut plain = String::new();
        for (i, part) in line.split('`').enumerate() {
            if i % 2 == 0 {
                plain.push_str(part);
            }
        }
        let mut rest = plain.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let end = after.find(')').unwrap_or(after.len());
            out.push(after[..end].split_whitespace().next().unwrap_or("").to_string());
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_link_in_the_docs_resolves() {
    let files = markdown_files();
    assert!(files.iter().any(|f| f == Path::new("README.md")), "README.md is tracked");
    let mut broken = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        for target in link_targets(&text) {
            if target.is_empty()
                || target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            let (path, fragment) = match target.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (target.as_str(), None),
            };
            let resolved =
                if path.is_empty() { file.clone() } else { file.parent().unwrap_or(Path::new("")).join(path) };
            let full = root().join(&resolved);
            if !full.exists() {
                broken.push(format!("{}: {target} (no file {})", file.display(), resolved.display()));
                continue;
            }
            if let Some(fragment) = fragment {
                if full.extension().is_some_and(|e| e == "md") {
                    let other = std::fs::read_to_string(&full).unwrap();
                    if !anchors(&other).contains(fragment) {
                        broken.push(format!(
                            "{}: {target} (no heading #{fragment} in {})",
                            file.display(),
                            resolved.display()
                        ));
                    }
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_readme_is_short_and_opens_with_the_two_commands() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines.len() <= 250, "README.md has {} lines; at most 250 (the rest belongs in docs/)", lines.len());
    let first_screen = lines[..lines.len().min(40)].join("\n");
    assert!(
        first_screen.contains("./scripts/run") && first_screen.contains("./scripts/test"),
        "the two commands are in the README's first 40 lines"
    );
}

/// The words this check looks for, spelled in halves so that this file passes it (and
/// the plain `git grep` of them) itself.
const STINT: &str = concat!("sess", "ion");
const ROUNDWORD: &str = concat!("rou", "nd");
const ISSUEWORD: &str = concat!("iss", "ue");

/// Words that tell how or when the project was made rather than what it is.
fn history_words(line: &str) -> Option<&'static str> {
    let lower = line.to_lowercase();
    let words: Vec<&str> = lower.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).collect();
    if words.iter().any(|w| w.strip_suffix('s').unwrap_or(w) == STINT) {
        return Some(STINT);
    }
    for pair in words.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.strip_suffix('s').unwrap_or(a) == ISSUEWORD && b.chars().all(|c| c.is_ascii_digit()) {
            return Some("numbered task");
        }
        if b == ROUNDWORD && ["this", "last", "previous", "earlier", "next"].contains(&a) {
            return Some("ordinal stretch");
        }
        if a == ROUNDWORD && b == "before" {
            return Some("stretch before");
        }
    }
    if lower.contains(&format!("({ISSUEWORD}:")) || lower.contains(&format!("({ISSUEWORD}s:")) {
        return Some("task tag");
    }
    None
}

/// Third-party data and licence texts, whose words are not ours.
fn is_third_party(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name.contains("LICENSE")
        || name.contains("LICENCE")
        || name == "Cargo.lock"
        || path.starts_with("assets/stanford_bunny")
        || name.ends_with(".obj")
        || name.ends_with(".mtl")
}

#[test]
fn no_tracked_text_speaks_of_how_it_was_made() {
    let mut found = Vec::new();
    for file in tracked_files() {
        if is_third_party(&file) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(root().join(&file)) else { continue }; // binary
        for (i, line) in text.lines().enumerate() {
            if let Some(word) = history_words(line) {
                found.push(format!("{}:{}: {word}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "history belongs in git log, not in the tracked text:\n{}", found.join("\n"));
}

#[test]
fn the_history_check_finds_what_it_should() {
    assert_eq!(history_words(&format!("measured in an earlier {STINT}")), Some(STINT));
    assert_eq!(history_words(&format!("two {STINT}s ago")), Some(STINT));
    assert_eq!(history_words(&format!("the fix of {ISSUEWORD} {}", 6 * 2)), Some("numbered task"));
    assert_eq!(history_words(&format!("tried this {ROUNDWORD} and not kept")), Some("ordinal stretch"));
    assert_eq!(history_words(&format!("//! Bad input ({ISSUEWORD}: robustness)")), Some("task tag"));
    assert_eq!(history_words("timed in alternated rounds, who goes first alternating"), None);
    assert_eq!(history_words(&format!("{STINT}less obs{STINT}s")), None);
}

#[test]
fn the_link_check_reads_links_and_anchors() {
    let text =
        "# A title\nsee [x](a.md#the-part) and ![i](img/p.png), not `[y](z)`\n```\n[q](r)\n```\n## The part: `code`\n";
    assert_eq!(link_targets(text), ["a.md#the-part", "img/p.png"]);
    assert!(anchors(text).contains("the-part-code") && anchors(text).contains("a-title"));
    assert_eq!(anchor("What each feature costs (1280×720)"), "what-each-feature-costs-1280720");
}
