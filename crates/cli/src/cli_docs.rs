//! `docs/cli.md` is generated from the command's clap definitions: this test writes it afresh
//! when `BASEPOS_BLESS=1` and otherwise fails when the file differs from `--help`.

use clap::CommandFactory;

use crate::Cli;

/// The long help of `cmd` and of each of its subcommands, each under its own heading.
fn document(cmd: &mut clap::Command, path: &str, out: &mut String) {
    let help = cmd.render_long_help().to_string();
    out.push_str(&format!(
        "\n## `{path}`\n\n```text\n{}\n```\n",
        help.trim_end()
    ));
    let names: Vec<String> = cmd
        .get_subcommands()
        .filter(|s| s.get_name() != "help")
        .map(|s| s.get_name().to_string())
        .collect();
    for name in names {
        if let Some(sub) = cmd.find_subcommand_mut(&name) {
            document(sub, &format!("{path} {name}"), out);
        }
    }
}

#[test]
fn cli_docs_are_generated_from_the_options() {
    let mut text = String::from(
        "# Command line\n\n\
         Generated from the clap definitions (`crates/cli/src`, `crates/commands/src/options.rs`)\n\
         by `BASEPOS_BLESS=1 cargo test --release -p basepos cli_docs`; do not edit by hand. It is\n\
         what `basepos COMMAND --help` prints.\n",
    );
    let mut cmd = Cli::command().term_width(100);
    cmd.build();
    document(&mut cmd, "basepos", &mut text);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/cli.md");
    if std::env::var_os("BASEPOS_BLESS").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let current = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        current == text,
        "docs/cli.md is out of date: run BASEPOS_BLESS=1 cargo test --release -p basepos cli_docs"
    );
}
