//! The `ssdo` command: render headless, view in a window, list the frame's passes,
//! benchmark, measure error against a reference. Each subcommand is a module of
//! `cli/`; nothing here is Vulkan-specific.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        // `ssdo passes | head`: the reader has what it wanted; exit as Unix tools do.
        Err(e) if cli::is_closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
