//! The library's one error type.

use std::path::PathBuf;

/// Every failure the library reports. Messages name the pass, file and line where known.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A Vulkan call returned an error code.
    #[error("Vulkan: {call} failed: {result:?}")]
    Vk { call: &'static str, result: ash::vk::Result },
    /// The Vulkan loader could not be opened.
    #[error("Vulkan loader: {0} (is libvulkan1 installed? on Debian: apt-get install libvulkan1 mesa-vulkan-drivers)")]
    Loader(String),
    /// No physical device can run the renderer.
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),
    /// GPU memory could not be allocated.
    #[error("GPU memory for {what}: {source}")]
    Alloc {
        what: String,
        #[source]
        source: gpu_allocator::AllocationError,
    },
    /// A request is larger than the device allows.
    #[error("{0}")]
    Limit(String),
    /// A scene, OBJ, MTL or texture file is wrong. `line` is 1-based where known.
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Input { path: PathBuf, line: Option<usize>, message: String },
    /// A setting, flag or output name is wrong.
    #[error("{0}")]
    Settings(String),
    /// A file could not be read or written (or another program's pipe: `ssdo bench
    /// --against-binary`).
    // The I/O error is part of the message and not a `source`: the binary prints the
    // chain of sources after the message (`{:#}`), which said it twice.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    /// The validation layer reported errors (only when validation is on).
    #[error("Vulkan validation reported {count} error(s); first: {first}")]
    Validation { count: usize, first: String },
}

impl Error {
    /// An input error at a file and optional line.
    pub fn input(path: impl Into<PathBuf>, line: Option<usize>, message: impl Into<String>) -> Self {
        Error::Input { path: path.into(), line, message: message.into() }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Attaches the name of the Vulkan call to an `ash` result.
pub(crate) trait VkContext<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, ash::vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vk { call, result })
    }
}
