//! Fuzzes the pairs CSV parser of `study`: any text must give pairs of finite numbers or a
//! typed error naming the file and line, never a panic.
#![no_main]
use flangecal::io::parse_pairs;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match parse_pairs(std::path::Path::new("fuzz.csv"), text) {
        Ok(pairs) => assert!(pairs
            .iter()
            .all(|p| p.scanner.iter().chain(p.robot.iter()).all(|v| v.is_finite()))),
        Err(e) => assert!(e.to_string().contains("fuzz.csv")),
    }
});
