//! The `ndfscope` binary: the desktop app when run without a subcommand, else the
//! headless command line (see `ndfscope --help`). Built for wasm32 it is the web build
//! (scripts/web.sh): the app in a page's canvas, without the command line.

mod app;
#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    use clap::Parser;
    use std::process::ExitCode;
    let args = cli::Cli::parse();
    let result = match &args.command {
        Some(cli::Command::Compare(a)) => cli::compare(a),
        Some(cli::Command::Render(a)) => cli::render_cmd(a),
        Some(cli::Command::Lobe(a)) => cli::lobe(a),
        Some(cli::Command::Bake(a)) => cli::bake(a),
        Some(cli::Command::Export(a)) => cli::export(a),
        Some(cli::Command::Info(a)) => cli::info(a),
        None => {
            return match app::run(args.map.clone()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(msg) => {
                    eprintln!("ndfscope: {msg}");
                    ExitCode::from(2)
                }
            };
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

/// The web build: the app starts in the page's canvas (its id `ndfscope`).
#[cfg(target_arch = "wasm32")]
fn main() {
    app::run_web();
}
