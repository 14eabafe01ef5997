//! Where scene files come from: the disk, or the assets embedded in the binary for the
//! built-in scene (so that `ssdo` runs from any directory).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The name the built-in scene file goes by in messages.
pub const BUILTIN_SCENE_NAME: &str = "builtin:default.toml";

const EMBEDDED: &[(&str, &[u8])] = &[
    ("default.toml", include_bytes!("../../assets/default.toml")),
    ("cornell_box/cornell_box.obj", include_bytes!("../../assets/cornell_box/cornell_box.obj")),
    ("cornell_box/cornell_box.mtl", include_bytes!("../../assets/cornell_box/cornell_box.mtl")),
    ("stanford_bunny/stanford-bunny.obj", include_bytes!("../../assets/stanford_bunny/stanford-bunny.obj")),
];

/// A source of files.
#[derive(Clone, Copy, Debug)]
pub enum Files {
    /// The file system; relative paths resolve against the scene file's folder.
    Disk,
    /// The assets compiled into the binary.
    Builtin,
}

impl Files {
    /// Reads `path` whole.
    pub fn read(&self, path: &Path) -> Result<Vec<u8>> {
        match self {
            Files::Disk => std::fs::read(path).map_err(|error| Error::Io { path: path.to_path_buf(), error }),
            Files::Builtin => {
                let key = normalise(path);
                EMBEDDED
                    .iter()
                    .find(|(name, _)| *name == key)
                    .map(|(_, bytes)| bytes.to_vec())
                    .ok_or_else(|| Error::input(path, None, "no such file among the built-in assets"))
            }
        }
    }

    /// Resolves `relative` against the folder of `base` (a scene, OBJ or MTL file).
    pub fn resolve(&self, base: &Path, relative: &str) -> PathBuf {
        let rel = Path::new(relative);
        if rel.is_absolute() {
            return rel.to_path_buf();
        }
        match base.parent() {
            Some(dir) => dir.join(rel),
            None => rel.to_path_buf(),
        }
    }
}

/// Turns "builtin:default.toml/../x" style paths into the key of an embedded asset.
fn normalise(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let text = text.strip_prefix("builtin:").unwrap_or(&text);
    let mut parts: Vec<&str> = Vec::new();
    for part in text.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    parts.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_paths_resolve() {
        let base = Path::new(BUILTIN_SCENE_NAME);
        let p = Files::Builtin.resolve(base, "cornell_box/cornell_box.obj");
        assert!(Files::Builtin.read(&p).is_ok(), "{}", p.display());
        let mtl = Files::Builtin.resolve(&p, "cornell_box.mtl");
        assert!(Files::Builtin.read(&mtl).is_ok(), "{}", mtl.display());
        assert!(Files::Builtin.read(Path::new("builtin:nope.obj")).is_err());
    }
}
