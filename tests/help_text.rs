//! `--help` reads as plain text: clap prints doc comments as written, so a rustdoc link in
//! one (a name in backticks inside square brackets) shows up as such. Every subcommand of
//! every binary, found through the help itself, is asked for its help, short and long.

use std::process::Command;

/// The help `program args… flag` prints (failing the test if it does not exit 0).
fn help(program: &str, args: &[String], flag: &str) -> String {
    let out = Command::new(program)
        .args(args)
        .arg(flag)
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{program} {args:?} {flag}: {}\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// The subcommands a help text lists under `Commands:` (clap's own `help` left out).
fn subcommands(text: &str) -> Vec<String> {
    text.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// Checks the help of `program` and of every subcommand below it; returns how many helps
/// were read.
fn check_all(program: &str) -> usize {
    let mut pending = vec![Vec::<String>::new()];
    let mut read = 0;
    while let Some(args) = pending.pop() {
        for flag in ["-h", "--help"] {
            let text = help(program, &args, flag);
            read += 1;
            let bad: Vec<&str> = text
                .lines()
                .filter(|l| l.contains("[`") || l.contains("`]"))
                .collect();
            assert!(
                bad.is_empty(),
                "{program} {} {flag} shows rustdoc link syntax:\n{}",
                args.join(" "),
                bad.join("\n")
            );
            if flag == "--help" {
                for sub in subcommands(&text) {
                    let mut deeper = args.clone();
                    deeper.push(sub);
                    pending.push(deeper);
                }
            }
        }
    }
    read
}

#[test]
fn no_help_shows_rustdoc_links() {
    // supervisor itself and its 8 subcommands (9 with `certs`), each with -h and --help.
    let supervisor = check_all(env!("CARGO_BIN_EXE_supervisor"));
    assert!(supervisor >= 18, "only {supervisor} helps read");
    for program in [
        env!("CARGO_BIN_EXE_world"),
        env!("CARGO_BIN_EXE_agent"),
        env!("CARGO_BIN_EXE_floor"),
    ] {
        check_all(program);
    }
    #[cfg(feature = "zenoh")]
    check_all(env!("CARGO_BIN_EXE_bridge"));
}
