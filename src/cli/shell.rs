//! `affmetrics completions SHELL` and `affmetrics man [COMMAND]`: shell
//! completion scripts (clap_complete) and roff man pages (clap_mangen),
//! generated from the same definitions as `--help`, printed on stdout.

use clap::{Args, CommandFactory, ValueEnum};

use super::Cli;
use super::common::{CliError, usage};

/// The shells completions are written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShellArg {
    /// bash (source it, or drop it in bash-completion's folder).
    Bash,
    /// zsh (a `_affmetrics` file on `$fpath`).
    Zsh,
    /// fish (`~/.config/fish/completions/affmetrics.fish`).
    Fish,
    /// PowerShell (dot-source it from `$PROFILE`).
    Powershell,
    /// Elvish.
    Elvish,
}

/// Print a shell completion script on standard output.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics completions bash >> ~/.bash_completion\n  affmetrics completions zsh > ~/.zfunc/_affmetrics\n  affmetrics completions fish > ~/.config/fish/completions/affmetrics.fish"
)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: ShellArg,
}

/// Print a man page (roff) on standard output.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  affmetrics man > affmetrics.1 && man ./affmetrics.1\n  affmetrics man score > affmetrics-score.1"
)]
pub struct ManArgs {
    /// The subcommand whose page to print (default: the main page).
    pub command: Option<String>,
}

/// Writes the completion script.
pub fn completions(args: CompletionsArgs) -> Result<(), CliError> {
    use clap_complete::Shell;
    let shell = match args.shell {
        ShellArg::Bash => Shell::Bash,
        ShellArg::Zsh => Shell::Zsh,
        ShellArg::Fish => Shell::Fish,
        ShellArg::Powershell => Shell::PowerShell,
        ShellArg::Elvish => Shell::Elvish,
    };
    let mut cmd = Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "affmetrics", &mut out);
    print(out)
}

/// Writes the man page.
pub fn man(args: ManArgs) -> Result<(), CliError> {
    let mut cmd = Cli::command();
    cmd.build();
    let page = match &args.command {
        None => cmd,
        Some(name) => {
            let names: Vec<String> = cmd
                .get_subcommands()
                .map(|c| c.get_name().to_string())
                .collect();
            let sub = cmd.find_subcommand(name).cloned().ok_or_else(|| {
                usage(format!(
                    "man: no command {name:?}; the commands are {}",
                    names.join(", ")
                ))
            })?;
            let full = format!("affmetrics-{name}");
            sub.name(full.clone()).bin_name(full)
        }
    };
    let mut out = Vec::new();
    clap_mangen::Man::new(page)
        .render(&mut out)
        .map_err(|e| CliError::Data(e.into()))?;
    print(out)
}

/// Prints `bytes` through an output plan, as every command writes.
fn print(bytes: Vec<u8>) -> Result<(), CliError> {
    let mut plan = super::output::OutputPlan::new(&[], &[])?;
    plan.add(std::path::Path::new("-"), bytes)?;
    plan.finish(|| None)?;
    Ok(())
}
