//! The `ssdo` command line: one module per subcommand, and the arguments they share.

/// `println!` that returns the write's error instead of panicking: on a closed pipe
/// (`ssdo passes | head -3`) the command stops and `main` exits quietly.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

/// `print!` that returns the write's error instead of panicking (see `outln!`).
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout(), $($arg)*)?
    }};
}

pub mod args;
pub mod bench;
pub mod eval;
pub mod passes;
pub mod render;
pub mod settings;
pub mod view;

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};

use self::args::FrameArgs;
use self::bench::BenchArgs;
use self::eval::EvalArgs;
use self::passes::PassesArgs;
use self::render::RenderArgs;
use self::settings::SettingsArgs;
use self::view::ViewArgs;

#[derive(Parser)]
#[command(
    name = "ssdo",
    version,
    about = "Screen-Space Directional Occlusion on Vulkan",
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// With no command: the scene to view (or, without a display, to render).
    pub scene: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Open the viewer (the default when there is a display).
    View(ViewArgs),
    /// Render a scene headless to a PNG (and optionally an EXR).
    Render(RenderArgs),
    /// Measure GPU time per pass and per frame, and memory; sweep settings.
    Bench(BenchArgs),
    /// List the frame as it will run: passes, their inputs and outputs, images.
    Passes(PassesArgs),
    /// Measure image error against a path-traced reference, and GPU time, over a sweep.
    Eval(EvalArgs),
    /// List every setting (`--set`, `--sweep`, `[settings]`): default, values, meaning.
    Settings(SettingsArgs),
}

pub fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Render(args)) => render::render(&args),
        Some(Command::Bench(args)) => bench::bench(&args),
        Some(Command::Passes(args)) => passes::passes(&args),
        Some(Command::Eval(args)) => eval::eval(&args),
        Some(Command::Settings(args)) => settings::settings(&args),
        Some(Command::View(args)) => {
            if !ssdo::viewer::display_available() {
                bail!("no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); use `ssdo render`");
            }
            view::view(&args)
        }
        None if ssdo::viewer::display_available() => view::view(&ViewArgs {
            frame: FrameArgs { scene: cli.scene, ..Default::default() },
            size: "1280x720".into(),
            screenshot_dir: PathBuf::from("."),
            ..Default::default()
        }),
        None => {
            let args = RenderArgs {
                frame: FrameArgs { scene: cli.scene, ..Default::default() },
                out: PathBuf::from("ssdo.png"),
                size: "1280x720".into(),
                output: None,
                exr: None,
                list_outputs: false,
                warmup: 1,
            };
            outln!("no display to open the viewer on: rendering the scene headless to ssdo.png instead");
            render::render(&args)
        }
    }
}

/// Writes `text` to standard output (see `outln!` for a closed pipe).
pub fn print_out(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(())
}

/// Whether `error` is a write to a pipe whose reader has gone: the output was cut short
/// on purpose (`| head`), which is no failure to report.
pub fn is_closed_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .any(|cause| cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe))
}
