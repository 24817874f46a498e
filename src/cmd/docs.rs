//! `headingd man` and `headingd completions <shell>`: the man pages (roff)
//! and shell completions, generated from the command definitions so they
//! never disagree with `--help`. The package ships copies made by these
//! commands (`docs/man/`, `docs/completions/`); a test keeps them current.

use clap::CommandFactory;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ManArgs {
    /// Write headingd.1 and one headingd-<subcommand>.1 per subcommand
    /// into this directory instead of printing headingd.1.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Every man page: `(file name, roff)`, headingd.1 first.
pub fn man_pages() -> Result<Vec<(String, Vec<u8>)>, String> {
    let cmd = super::Cli::command();
    let source = format!("headingd {}", env!("CARGO_PKG_VERSION"));
    let render = |c: clap::Command| {
        let mut out = Vec::new();
        clap_mangen::Man::new(c)
            .source(source.clone())
            .render(&mut out)
            .map_err(|e| format!("cannot render a man page: {e}"))?;
        Ok::<_, String>(out)
    };
    let mut pages = vec![("headingd.1".to_string(), render(cmd.clone())?)];
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        // clap takes a static name; the command prints and exits
        let name: &'static str = Box::leak(format!("headingd-{}", sub.get_name()).into_boxed_str());
        let page = sub
            .clone()
            .name(name)
            .bin_name(format!("headingd {}", sub.get_name()));
        pages.push((format!("{name}.1"), render(page)?));
    }
    Ok(pages)
}

pub fn man(a: ManArgs) -> Result<(), String> {
    let pages = man_pages()?;
    match a.dir {
        None => std::io::stdout()
            .write_all(&pages[0].1)
            .map_err(|e| format!("cannot write: {e}")),
        Some(dir) => {
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
            for (file, roff) in &pages {
                let p = dir.join(file);
                std::fs::write(&p, roff)
                    .map_err(|e| format!("{}: cannot write: {e}", p.display()))?;
            }
            Ok(())
        }
    }
}

pub fn completions(a: CompletionsArgs) -> Result<(), String> {
    let mut cmd = super::Cli::command();
    clap_complete::generate(a.shell, &mut cmd, "headingd", &mut std::io::stdout());
    Ok(())
}
