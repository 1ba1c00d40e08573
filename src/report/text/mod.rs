//! Plain-text summaries of the results, as the commands print them (one file per result). Each
//! returns the whole text, lines ending in `\n`, so the binary only prints it.

mod calibration;
mod demo;
mod handeye;
mod info;
mod ring;
mod study;
mod tcp;

pub use calibration::calibration_text;
pub use demo::demo_text;
pub use handeye::handeye_text;
pub use info::info_text;
pub use ring::{ring_text, ring_verdict};
pub use study::study_text;
pub use tcp::tcp_text;

/// `seconds` for a person: "40 s", "12 min", "17 h".
pub fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.0} h", seconds / 3600.0)
    }
}

/// Three numbers "a, b, c" with `digits` decimals.
fn triple(v: &[f64; 3], sep: &str, digits: usize) -> String {
    format!("{:.d$}{sep}{:.d$}{sep}{:.d$}", v[0], v[1], v[2], d = digits)
}

/// `lines`, each ended by a newline.
fn join(lines: Vec<String>) -> String {
    lines.into_iter().map(|l| l + "\n").collect()
}

/// The rows of a 4 × 4 transform (rotation 6 decimals, translation in mm 4), indented.
fn matrix_lines(m: &[[f64; 4]; 4]) -> Vec<String> {
    m.iter()
        .map(|row| {
            format!(
                "  {:12.6} {:12.6} {:12.6} {:12.4}",
                row[0], row[1], row[2], row[3]
            )
        })
        .collect()
}
