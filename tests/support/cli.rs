//! Running the built `flangecal` binary from a test.

use std::process::{Command, Output};

/// Runs `flangecal` with `args` and returns what it printed and its exit status.
pub fn flangecal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(args)
        .output()
        .unwrap()
}
