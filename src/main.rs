//! The `ndfscope` binary: the headless command line (see `ndfscope --help`).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let result = match &args.command {
        Some(cli::Command::Compare(a)) => cli::compare(a),
        Some(cli::Command::Render(a)) => cli::render_cmd(a),
        Some(cli::Command::Lobe(a)) => cli::lobe(a),
        Some(cli::Command::Bake(a)) => cli::bake(a),
        Some(cli::Command::Info(a)) => cli::info(a),
        None => {
            eprintln!(
                "ndfscope: the desktop app is not built into this version; use the command line: \
                 `ndfscope compare --map builtin:tiles --level 3 --out out` (see `ndfscope --help`)"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the chain of causes, joined.
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("ndfscope: error: {}", msg.join(": "));
            ExitCode::FAILURE
        }
    }
}
