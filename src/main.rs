//! The `flangecal` binary: parses the command line, runs the library, and maps the outcome to the
//! exit codes of DESIGN.md: 0 success, 1 a measurement or check failed, 2 bad input or usage.

mod cli;

use clap::Parser;
use std::process::ExitCode;

/// Sets glibc's allocator for a short run over large buffers. By default it hands each buffer
/// of more than 128 KiB (up to 32 MiB as it adapts) to the kernel anew and gives it back when
/// freed, and each thread allocates from an arena of its own: the buffers of a run are new
/// memory to the kernel, zeroed page by page (a 300 k-point `tcp` took 12,000 page faults of
/// 4 KiB, a fifth of its CPU time). One arena for all threads, serving every size from its heap
/// and keeping what is freed, reuses that memory: 5,600 faults, the same results byte for byte
/// (docs/TUNING.md, "Speed history", session 44). Other platforms keep their allocator.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn tune_allocator() {
    // SAFETY: mallopt only sets the allocator's parameters, and it is called first in main,
    // before any other thread exists. A parameter it refuses (returning 0) keeps its default.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn tune_allocator() {}

fn main() -> ExitCode {
    tune_allocator();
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
