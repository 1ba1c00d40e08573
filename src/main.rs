//! The `flangecal` binary: parses the command line, runs the library, and maps the outcome to the
//! exit codes of DESIGN.md: 0 success, 1 a measurement or check failed, 2 bad input or usage.

mod cli;

use clap::Parser;
use std::process::ExitCode;

/// The binary's allocator. With the system's, a `tcp` run of a 300 k-point scan spent about a
/// fifth of its CPU time in the kernel's page faults (13,000 of 4 KiB). mimalloc takes its memory
/// from one reserved arena that the kernel backs with 2 MiB pages and reuses what is freed: 300
/// faults, the same results byte for byte, at a larger peak memory (about 100 MiB against 40).
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
