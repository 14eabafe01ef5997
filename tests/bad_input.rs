//! Bad input: every case in tests/bad_input/ is one file. Each `.toml` scene and each
//! `.args` command line must fail with a clear message (its first line says what the
//! message contains: file and line where possible), a non-zero exit, no panic, and no
//! output file left behind.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn cases() -> Vec<PathBuf> {
    let dir = common::asset("tests/bad_input");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("toml") | Some("args")))
        .collect();
    v.sort();
    v
}

fn expectation(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let first = String::from_utf8_lossy(&bytes).lines().next().unwrap_or_default().to_string();
    first
        .strip_prefix("# expect: ")
        .unwrap_or_else(|| panic!("{}: first line must be '# expect: ...'", path.display()))
        .to_string()
}

#[test]
fn every_bad_input_fails_cleanly() {
    common::setup();
    let cases = cases();
    assert!(cases.len() >= 20, "{} cases", cases.len());
    for case in cases {
        let out_dir = std::env::temp_dir().join(format!(
            "ssdo-bad-{}-{}",
            std::process::id(),
            case.file_stem().unwrap().to_string_lossy()
        ));
        let _ = std::fs::remove_dir_all(&out_dir);
        std::fs::create_dir_all(&out_dir).unwrap();
        let out = out_dir.join("out.png");
        let mut args: Vec<String> = vec!["render".into()];
        if case.extension().unwrap() == "toml" {
            args.extend([
                case.to_string_lossy().to_string(),
                "-o".into(),
                out.to_string_lossy().to_string(),
                "--size".into(),
                "64x36".into(),
            ]);
        } else {
            let text = std::fs::read_to_string(&case).unwrap();
            let line: Vec<String> = text.lines().nth(1).unwrap().split_whitespace().map(String::from).collect();
            if !line.contains(&"-o".to_string()) {
                args.extend(["-o".into(), out.to_string_lossy().to_string()]);
            }
            if !line.contains(&"--size".to_string()) {
                args.extend(["--size".into(), "64x36".into()]);
            }
            args.extend(line);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_ssdo")).args(&args).env("SSDO_VALIDATION", "1").output().unwrap();
        let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let expect = expectation(&case);
        println!("{name}: {}", text.trim());
        assert!(!o.status.success(), "{name}: should fail:\n{text}");
        assert_eq!(o.status.code(), Some(1), "{name}: exit code (2 would be a flag the parser rejected)\n{text}");
        assert!(!text.contains("panicked"), "{name}: panicked:\n{text}");
        assert!(text.contains("error: "), "{name}: no error line:\n{text}");
        assert!(text.contains(&expect), "{name}: the message should contain \"{expect}\":\n{text}");
        let left: Vec<_> = std::fs::read_dir(&out_dir).unwrap().collect();
        assert!(left.is_empty(), "{name}: left files behind: {left:?}");
        let _ = std::fs::remove_dir_all(&out_dir);
    }
}
