//! Fuzzes the calibration.json reader as `export` and `study` use it: parse, check the
//! transform is rigid, take the used pairs; any text must give a document or a typed error
//! naming the file, never a panic.
#![no_main]
use flangecal::schema::{parse, CalibrationDoc};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::path::Path::new("fuzz.json");
    match parse::<CalibrationDoc>(path, text) {
        Ok(doc) => {
            let _ = doc.rigid_rows(path);
            let _ = doc.used_pairs(path);
        }
        Err(e) => assert!(e.to_string().contains("fuzz.json")),
    }
});
