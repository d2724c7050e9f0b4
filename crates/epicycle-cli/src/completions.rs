//! `epicycle completions SHELL` and `epicycle man`: shell completions and the man page,
//! generated from the same clap definitions as the parser, so they cannot drift from it.
//!
//! Install them, e.g.:
//! `epicycle completions bash > ~/.local/share/bash-completion/completions/epicycle`,
//! `epicycle completions zsh > "${fpath[1]}/_epicycle"`,
//! `epicycle completions fish > ~/.config/fish/completions/epicycle.fish`,
//! `epicycle man > ~/.local/share/man/man1/epicycle.1`.

use crate::exit::{self, Exit};
use clap::{Args, CommandFactory, ValueEnum};
use std::io::Write;

/// The shells completions are generated for.
#[derive(Clone, Copy, ValueEnum)]
pub enum Shell {
    /// Bash (bash-completion).
    Bash,
    /// Zsh (compsys).
    Zsh,
    /// Fish.
    Fish,
}

/// Arguments of `epicycle completions`.
#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    shell: Shell,
}

/// Writes the completion script of `args.shell` to stdout.
pub fn completions(args: CompletionsArgs) -> Exit {
    let mut cmd = crate::Cli::command();
    let shell = match args.shell {
        Shell::Bash => clap_complete::Shell::Bash,
        Shell::Zsh => clap_complete::Shell::Zsh,
        Shell::Fish => clap_complete::Shell::Fish,
    };
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut cmd, "epicycle", &mut out);
    write_stdout(&out)
}

/// Writes the man page (roff, section 1) to stdout: the top-level page, then one section per
/// subcommand with its options, so that `man epicycle` shows everything on one page.
pub fn man() -> Exit {
    let cmd = crate::Cli::command();
    let mut out = Vec::new();
    if let Err(e) = render_man(&cmd, &mut out) {
        eprintln!("error: could not render the man page: {e}");
        return exit::INTERNAL_ERROR;
    }
    write_stdout(&out)
}

fn render_man(cmd: &clap::Command, out: &mut Vec<u8>) -> std::io::Result<()> {
    let man = clap_mangen::Man::new(cmd.clone());
    man.render_title(out)?;
    man.render_name_section(out)?;
    man.render_synopsis_section(out)?;
    man.render_description_section(out)?;
    man.render_subcommands_section(out)?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        // Each subcommand under a heading of its own (roff .SH): what it does, its synopsis and
        // its options, their own .SH lines dropped.
        let name = format!("epicycle {}", sub.get_name());
        writeln!(out, ".SH \"{}\"", name.to_uppercase())?;
        let page = clap_mangen::Man::new(sub.clone().bin_name(name));
        let mut parts = [Vec::new(), Vec::new(), Vec::new()];
        page.render_description_section(&mut parts[0])?;
        page.render_synopsis_section(&mut parts[1])?;
        page.render_options_section(&mut parts[2])?;
        for part in &parts {
            writeln!(out, ".PP")?;
            let text = String::from_utf8_lossy(part);
            for line in text.lines().filter(|l| !l.starts_with(".SH ")) {
                writeln!(out, "{line}")?;
            }
        }
    }
    man.render_version_section(out)?;
    Ok(())
}

fn write_stdout(bytes: &[u8]) -> Exit {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|()| stdout.flush()) {
        Ok(()) => exit::OK,
        // A closed pipe (`epicycle man | head`) is not an error of ours.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => exit::OK,
        Err(e) => {
            eprintln!("error: could not write to stdout: {e}");
            exit::INTERNAL_ERROR
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn visible_subcommands() -> Vec<String> {
        crate::Cli::command()
            .get_subcommands()
            .filter(|s| !s.is_hide_set())
            .map(|s| s.get_name().to_string())
            .collect()
    }

    #[test]
    fn the_man_page_has_a_section_per_subcommand_with_its_options() {
        let mut out = Vec::new();
        render_man(&crate::Cli::command(), &mut out).unwrap();
        let page = String::from_utf8(out).unwrap();
        for name in visible_subcommands() {
            let heading = format!(".SH \"EPICYCLE {}\"", name.to_uppercase());
            assert!(page.contains(&heading), "no section {heading}");
        }
        // An option of `solve`, with its documentation, in the page.
        assert!(
            page.contains("time\\-limit"),
            "solve's --time-limit is missing"
        );
        assert!(page.starts_with(".ie") && page.contains(".TH epicycle 1"));
    }

    #[test]
    fn completions_name_every_subcommand() {
        for shell in [
            clap_complete::Shell::Bash,
            clap_complete::Shell::Zsh,
            clap_complete::Shell::Fish,
        ] {
            let mut out = Vec::new();
            clap_complete::generate(shell, &mut crate::Cli::command(), "epicycle", &mut out);
            let script = String::from_utf8(out).unwrap();
            for name in visible_subcommands() {
                assert!(script.contains(&name), "{shell}: no {name}");
            }
        }
    }

    #[test]
    fn the_version_names_the_commit() {
        // A git checkout gives "commit <hash>"; the fallback says it is unknown.
        let v = env!("EPICYCLE_VERSION");
        assert!(v.starts_with(env!("CARGO_PKG_VERSION")), "{v}");
        assert!(v.contains("(commit "), "{v}");
    }
}
