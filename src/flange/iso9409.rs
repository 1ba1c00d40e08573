//! Nominal geometry of ISO 9409-1 (form A) robot flanges, in millimetres, in the flange frame
//! `F`: origin at the centre of the face, z along the face normal pointing away from the robot.
//!
//! Pitch circle, outer diameter, centring-hole (recess) diameter and depth and the bolt pattern
//! follow the ISO 9409-1 table as commonly published (e.g. the 50 mm pitch flange of UR and
//! Yaskawa cobots: outer Ø 63, centring Ø 31.5 H7, 3.5 mm deep, 4 × M6). The 100 and 125 mm rows
//! continue the standard's R10 series (centring ≈ 0.63 × pitch, outer ≈ 1.25 × pitch). Hole
//! depths, the pin hole and the chamfer are typical values for simulation, not normative.

use std::fmt;

/// One flange size of ISO 9409-1.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeSpec {
    /// Designation, e.g. `ISO 9409-1-50-4-M6`.
    pub designation: String,
    /// Pitch circle diameter of the bolt holes, d1 (mm).
    pub pitch_circle_mm: f64,
    /// Outer diameter of the flange face (mm).
    pub outer_diameter_mm: f64,
    /// Diameter of the centring hole (recess), d2 H7 (mm); its edge circle is what the TCP
    /// pipeline fits.
    pub centring_diameter_mm: f64,
    /// Depth of the centring hole below the face (mm).
    pub centring_depth_mm: f64,
    /// Number of threaded bolt holes on the pitch circle.
    pub bolt_count: usize,
    /// Nominal thread diameter of the bolt holes (mm): M6 → 6.
    pub bolt_diameter_mm: f64,
    /// Depth of the bolt holes (mm).
    pub bolt_depth_mm: f64,
    /// Diameter of the pin (indexing) hole on the pitch circle (mm).
    pub pin_diameter_mm: f64,
    /// Depth of the pin hole (mm).
    pub pin_depth_mm: f64,
}

/// (pitch, outer, centring, centring depth, bolts, thread, pin)
const TABLE: [(f64, f64, f64, f64, usize, f64, f64); 7] = [
    (31.5, 40.0, 20.0, 2.5, 4, 5.0, 5.0),
    (40.0, 50.0, 25.0, 3.0, 4, 6.0, 6.0),
    (50.0, 63.0, 31.5, 3.5, 4, 6.0, 6.0),
    (63.0, 80.0, 40.0, 4.0, 6, 6.0, 6.0),
    (80.0, 100.0, 50.0, 5.0, 6, 8.0, 8.0),
    (100.0, 125.0, 63.0, 6.0, 6, 8.0, 8.0),
    (125.0, 160.0, 80.0, 6.0, 6, 10.0, 10.0),
];

/// ISO 261 coarse thread pitches (mm) of the table's bolt threads: (nominal diameter, pitch).
const COARSE_PITCH: [(f64, f64); 4] = [(5.0, 0.8), (6.0, 1.0), (8.0, 1.25), (10.0, 1.5)];

/// The form of a designation, for errors.
const DESIGNATION_FORM: &str = "expected ISO 9409-1-<pitch>[-<bolts>[-M<thread>]] with pitch one of 31.5, 40, 50, 63, 80, 100, 125 (e.g. \"ISO 9409-1-50-4-M6\")";

/// A designation that names no size of the table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown flange '{given}': {expected}")]
pub struct UnknownFlange {
    /// What was given.
    pub given: String,
    /// What was expected: the designation's form, or (for a known pitch with another bolt
    /// count or thread) the size the table has.
    pub expected: String,
}

impl FlangeSpec {
    /// Every size of the table, smallest first.
    pub fn all() -> Vec<FlangeSpec> {
        TABLE.iter().map(|row| Self::from_row(*row)).collect()
    }

    fn from_row(
        (pitch, outer, centring, depth, bolts, thread, pin): (f64, f64, f64, f64, usize, f64, f64),
    ) -> Self {
        FlangeSpec {
            designation: format!("ISO 9409-1-{pitch}-{bolts}-M{thread}"),
            pitch_circle_mm: pitch,
            outer_diameter_mm: outer,
            centring_diameter_mm: centring,
            centring_depth_mm: depth,
            bolt_count: bolts,
            bolt_diameter_mm: thread,
            bolt_depth_mm: 1.5 * thread,
            pin_diameter_mm: pin,
            pin_depth_mm: 1.5 * pin,
        }
    }

    /// Looks a flange up by designation: `ISO 9409-1-50-4-M6`, `ISO 9409-1-50-4`,
    /// `ISO 9409-1-50` or just `50`. A bolt count or thread that contradicts the table is an
    /// error rather than silently ignored.
    pub fn from_designation(text: &str) -> Result<FlangeSpec, UnknownFlange> {
        let err = || UnknownFlange {
            given: text.to_string(),
            expected: DESIGNATION_FORM.into(),
        };
        let t = text.trim();
        let rest = t
            .strip_prefix("ISO 9409-1-")
            .or_else(|| t.strip_prefix("ISO9409-1-"))
            .or_else(|| t.strip_prefix("9409-1-"))
            .unwrap_or(t);
        let mut parts = rest.split('-');
        let pitch: f64 = parts.next().and_then(|p| p.parse().ok()).ok_or_else(err)?;
        let row = TABLE.iter().find(|r| r.0 == pitch).ok_or_else(err)?;
        let spec = Self::from_row(*row);
        let other_size = || UnknownFlange {
            given: text.to_string(),
            expected: format!(
                "pitch {pitch} mm has {} bolt holes of M{} ({})",
                spec.bolt_count, spec.bolt_diameter_mm, spec.designation
            ),
        };
        if let Some(bolts) = parts.next() {
            if bolts.parse::<usize>().ok() != Some(spec.bolt_count) {
                return Err(other_size());
            }
        }
        if let Some(thread) = parts.next() {
            let d: Option<f64> = thread.strip_prefix('M').and_then(|d| d.parse().ok());
            if d != Some(spec.bolt_diameter_mm) {
                return Err(other_size());
            }
        }
        if parts.next().is_some() {
            return Err(err());
        }
        Ok(spec)
    }

    /// Diameter of the bore a tapped bolt hole shows (mm): the thread's minor diameter, about
    /// its tap drill's, the nominal diameter less the ISO 261 coarse pitch (M5 4.2, M6 5.0, M8
    /// 6.75, M10 8.5); for another thread 0.83 of the nominal. A hole drilled to the nominal
    /// diameter (or countersunk to it) shows more.
    pub fn bolt_bore_diameter_mm(&self) -> f64 {
        let d = self.bolt_diameter_mm;
        let coarse_pitch = COARSE_PITCH
            .iter()
            .find(|(thread, _)| *thread == d)
            .map_or(0.17 * d, |(_, pitch)| *pitch);
        d - coarse_pitch
    }

    /// Radius of the centring-hole edge (mm).
    pub fn centring_radius_mm(&self) -> f64 {
        self.centring_diameter_mm / 2.0
    }

    /// The width of the centring hole's H7 tolerance zone (mm): IT7 of its diameter (ISO
    /// 286-1), so that the bore's diameter lies between the nominal and this much above it.
    pub fn centring_tolerance_mm(&self) -> f64 {
        it7_mm(self.centring_diameter_mm)
    }

    /// Angles (rad, about the flange z axis from its x axis) of the bolt holes: evenly spaced,
    /// the first at half a spacing from x so the pin hole can sit on x.
    pub fn bolt_angles_rad(&self) -> Vec<f64> {
        let step = std::f64::consts::TAU / self.bolt_count as f64;
        (0..self.bolt_count)
            .map(|k| (k as f64 + 0.5) * step)
            .collect()
    }

    /// Angle of the pin hole (rad): on the pitch circle at the x axis, between two bolt holes.
    pub fn pin_angle_rad(&self) -> f64 {
        0.0
    }
}

impl fmt::Display for FlangeSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.designation)
    }
}

/// ISO 286-1's standard tolerance IT7 (mm) of a diameter `d` (mm): per size range up to
/// 500 mm (above it, the last range's).
fn it7_mm(d: f64) -> f64 {
    const IT7_UM: [(f64, f64); 13] = [
        (3.0, 10.0),
        (6.0, 12.0),
        (10.0, 15.0),
        (18.0, 18.0),
        (30.0, 21.0),
        (50.0, 25.0),
        (80.0, 30.0),
        (120.0, 35.0),
        (180.0, 40.0),
        (250.0, 46.0),
        (315.0, 52.0),
        (400.0, 57.0),
        (500.0, 63.0),
    ];
    IT7_UM
        .iter()
        .find(|(upto, _)| d <= *upto)
        .map_or(63.0, |(_, um)| *um)
        / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn designations_parse_and_contradictions_fail() {
        let f = FlangeSpec::from_designation("ISO 9409-1-50-4-M6").unwrap();
        assert_eq!(
            (f.outer_diameter_mm, f.centring_diameter_mm, f.bolt_count),
            (63.0, 31.5, 4)
        );
        assert_eq!(FlangeSpec::from_designation("50").unwrap(), f);
        assert_eq!(
            FlangeSpec::from_designation("ISO 9409-1-31.5")
                .unwrap()
                .centring_diameter_mm,
            20.0
        );
        let e = FlangeSpec::from_designation("ISO 9409-1-63-4-M6").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown flange 'ISO 9409-1-63-4-M6': pitch 63 mm has 6 bolt holes of M6 (ISO 9409-1-63-6-M6)"
        );
        assert!(FlangeSpec::from_designation("ISO 9409-1-50-6").is_err());
        assert!(FlangeSpec::from_designation("ISO 9409-1-50-4-M8").is_err());
        assert!(FlangeSpec::from_designation("ISO 9409-1-55").is_err());
        assert_eq!(FlangeSpec::all().len(), 7);
    }

    #[test]
    fn the_centring_holes_h7_zone_is_iso_286s_it7() {
        // ISO 286-1, table 1: IT7 over 18 up to 30 mm 21 µm, over 30 up to 50 mm 25 µm, over
        // 50 up to 80 mm 30 µm, over 80 up to 120 mm 35 µm (a range's upper limit included).
        let it7 = |pitch: &str| {
            FlangeSpec::from_designation(pitch)
                .unwrap()
                .centring_tolerance_mm()
        };
        for (pitch, um) in [("31.5", 21.0), ("50", 25.0), ("80", 25.0), ("100", 30.0)] {
            assert!(
                (it7(pitch) - um / 1000.0).abs() < 1e-12,
                "{pitch}: {}",
                it7(pitch)
            );
        }
        assert!((it7_mm(120.0) - 0.035).abs() < 1e-12);
        assert!((it7_mm(120.5) - 0.040).abs() < 1e-12);
        assert!((it7_mm(900.0) - 0.063).abs() < 1e-12);
    }

    #[test]
    fn holes_fit_between_the_centring_hole_and_the_rim() {
        for f in FlangeSpec::all() {
            let r_pitch = f.pitch_circle_mm / 2.0;
            let r_hole = f.bolt_diameter_mm.max(f.pin_diameter_mm) / 2.0;
            assert!(r_pitch - r_hole > f.centring_radius_mm(), "{f}");
            assert!(r_pitch + r_hole < f.outer_diameter_mm / 2.0, "{f}");
        }
    }
}
