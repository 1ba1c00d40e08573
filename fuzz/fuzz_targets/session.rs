//! Fuzzes the session manifest parser (TOML, or CSV when the first byte is odd): any text must
//! give a session or a typed error naming the file, never a panic.
#![no_main]
use flangecal::io::Session;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let name = if first % 2 == 1 { "fuzz.csv" } else { "fuzz.toml" };
    if let Err(e) = Session::parse(std::path::Path::new(name), text) {
        assert!(e.to_string().contains(name));
    }
});
