//! The `flangecal` binary: parses the command line, runs the library, and maps the outcome to the
//! exit codes of DESIGN.md: 0 success, 1 a measurement or check failed, 2 bad input or usage.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Panics inside a guarded third-party decoder become errors naming the file; print nothing
    // for those, and the usual report for any other panic (a bug worth reporting).
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !flangecal::io::in_guarded_decoder() {
            default_hook(info);
        }
    }));
    let cli = cli::Cli::parse(); // clap exits with 2 on usage errors
    match cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if let Some(hint) = cli::hint(&e) {
                eprintln!("hint: {hint}");
            }
            ExitCode::from(cli::exit_code(&e))
        }
    }
}

/// True when stdout was closed by the reader (`| head`): not an error of flangecal's.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.downcast_ref::<std::io::Error>()
        .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
}
