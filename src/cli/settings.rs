//! `ssdo settings`: every setting with its default, accepted values and meaning.

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct SettingsArgs {
    /// Print the Markdown reference (docs/user/settings.md) instead of the plain listing.
    #[arg(long)]
    pub markdown: bool,
}

pub fn settings(args: &SettingsArgs) -> Result<()> {
    let text = if args.markdown { ssdo::settings::reference_markdown() } else { ssdo::settings::listing() };
    super::print_out(&text)
}
