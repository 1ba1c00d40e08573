//! An edge beyond the bore: the near side's edge pixels lost where nothing in the cloud shows
//! them.
//!
//! Where a scanner mixes the pixels that straddle a depth jump (a footprint over the edge
//! averaged, an interpolated depth map), the pixels over the near side's edge, where the
//! scanner looks over it into the hole, return depths between the face and the hole's far wall
//! or bottom. A face-only export cuts those that lie deeper than its band, and where the hole
//! is deeper than the band by a few times the pixels' share over the hole (the ray-traced
//! simulator's 100 mm flanges, 6 mm deep, with 2 × 2 sub-rays averaged), it cuts every one:
//! that side's boundary then lies up to half a pixel out, the veil that [`super::veil`] takes
//! as evidence is not there, and the centre moves towards the scanner (28–65 µm at 0.18–0.42 mm
//! spacing, at 5–13 µm standard errors, every gate passed). The far side, where the scanner
//! looks down the wall, keeps its pixels.
//!
//! What is left to show it is the radius. With the nominal flange known the bore's radius lies
//! in its H7 zone, and a sharp rim's face ends at the bore; the boundary method's samples are
//! corrected for their sampling gap, so its radius is the bore's (the ray-traced sharp rims with
//! no pixel mixed: −0.06 to +0.15 spacings over the nominal, 5th to 95th percentile; every jump
//! pixel mixed, face-only: +0.09 to +0.37). A rounded or chamfered rim's face ends outside the
//! bore too, but its near side faces the scanner and shows its roll-off below the face band;
//! where that side shows nothing there ([`NO_ROLL_OFF_DENSITY`]), an edge beyond the bore by no
//! more than lost pixels explain ([`MAX_EXCESS_SPACINGS`]) is edge pixels lost. (The real
//! scans' rolled rims show as little below their near sides, but put the edge 1.04–2.3
//! spacings beyond the bore.) If one half lost all of it, the radius grew by half that half's
//! excess and the centre moved 2/π of it: so [`BeyondBore::centre_shift_mm`], 4/π of the
//! radius's excess, bounds what the centre owes to it along the view, and it goes into the
//! standard errors.
//! Only where the cloud holds points below the band somewhere ([`holds_below_band`]): an export
//! cut at the face band shows nothing below the near side whatever the rim.
//!
//! On 2,237 stored simulated scans (sessions 35–41's sets and sweeps, each with its nominal
//! flange) it changed 28 standard errors and nothing else; the scans more than 10 µm off at
//! |e|²/Σσ² above 9 went 20 → 16 (27.9 µm off at 15.9 → 0.08, 32.0 at 46 → 2.3, 42.9 and
//! 65.0 at 19.5 and 24.8 → 0.20 and 0.42). The most it widened a good scan's: 4.2 µm off,
//! 8.4 → 18.5 µm (docs/TUNING.md, session 42).

use super::veil::{below_band, MIN_POINTS};
use crate::geometry::Plane;
use nalgebra::Point3;

/// Below this density of points under the near half of the edge, within the first millimetre
/// below the face band ([`super::veil::near_side_density`], per edge pixel and millimetre of
/// depth held), that side shows neither a rim's roll-off nor a veil: a third of the least
/// density [`super::veil::MIN_PER_EDGE_PIXEL`] a veil is taken at. Rounded and chamfered rims
/// showed 0.6–1.9 median, a few sparse rounds less; the ray-traced sharp rims 0 to 0.006 median
/// (docs/TUNING.md, session 42).
pub const NO_ROLL_OFF_DENSITY: f64 = 0.1;

/// The radius counts as beyond the bore where it exceeds the top of the bore's H7 zone by more
/// than this many of its standard errors.
pub const RADIUS_SIGMAS: f64 = 2.0;

/// The most (in spacings) that lost edge pixels on the near side explain: they move that
/// half's boundary out by at most a spacing (to the next row of pixels), and the radius by half
/// that. An edge further beyond the bore ends a rim's roll-off, as the real scans' rolled rims
/// put theirs 1.04–2.3 spacings beyond, with as little below their near sides as 0.09–0.4 points
/// per edge pixel (the face-only scans it is taken on lay 0.01–0.44 beyond: docs/TUNING.md,
/// session 42).
pub const MAX_EXCESS_SPACINGS: f64 = 0.5;

/// An edge found beyond the bore with nothing on the near side to show why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeyondBore {
    /// How far the edge's radius lies beyond the top of the bore's H7 zone, less
    /// [`RADIUS_SIGMAS`] of its standard error (mm).
    pub excess_mm: f64,
    /// The near side's density below the face band (points per edge pixel).
    pub near_density: f64,
}

impl BeyondBore {
    /// How far the centre would have moved towards the scanner had the near half alone lost
    /// its edge pixels (mm, along the in-plane view direction): 4/π of the radius's excess.
    pub fn centre_shift_mm(&self) -> f64 {
        2.0 * std::f64::consts::FRAC_2_PI * self.excess_mm
    }
}

/// The edge of radius `radius_mm` (± `radius_std_mm`) against the bore `(nominal radius, IT7 of
/// its diameter)` (mm), with `near_density` points below the face band under its near half (per
/// edge pixel) at the face's point spacing `spacing_mm`: Some where the edge lies beyond the
/// bore by no more than lost pixels explain and that side shows nothing else to explain it (see
/// the module docs).
pub fn beyond_bore(
    (radius_mm, radius_std_mm): (f64, f64),
    (bore_mm, tolerance_mm): (f64, f64),
    (near_density, spacing_mm): (f64, f64),
) -> Option<BeyondBore> {
    let excess_mm = radius_mm - (bore_mm + 0.5 * tolerance_mm) - RADIUS_SIGMAS * radius_std_mm;
    (near_density < NO_ROLL_OFF_DENSITY
        && excess_mm > 0.0
        && excess_mm <= MAX_EXCESS_SPACINGS * spacing_mm)
        .then_some(BeyondBore {
            excess_mm,
            near_density,
        })
}

/// Whether the cloud `points` holds at least [`super::veil::MIN_POINTS`] points within the first
/// millimetre below the face band `band` (mm) under the face plane `plane`, anywhere (the walls
/// of the holes, the outer rim): only then does a near side bare of them say anything.
pub fn holds_below_band(points: &[Point3<f64>], plane: &Plane, band: f64) -> bool {
    points
        .iter()
        .filter(|p| below_band(-plane.signed_distance(p), band))
        .nth(MIN_POINTS - 1)
        .is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edge_beyond_the_bore_with_a_bare_near_side_bounds_the_centre_by_four_over_pi() {
        // A 63 mm bore (IT7 0.030 mm): its zone's top radius is 31.515 mm.
        let found = beyond_bore((31.6, 0.01), (31.5, 0.03), (0.0, 0.4)).expect("beyond the bore");
        assert!((found.excess_mm - (31.6 - 31.515 - 0.02)).abs() < 1e-12);
        // The near half 2δ out grows the radius by δ and moves the centre 4δ/π.
        assert!(
            (found.centre_shift_mm() - 4.0 / std::f64::consts::PI * found.excess_mm).abs() < 1e-12
        );
    }

    #[test]
    fn an_edge_within_its_bores_zone_a_near_side_that_rolls_off_or_a_rims_width_is_not_taken() {
        let bore = (31.5, 0.03);
        // Within the zone's top plus two standard errors.
        assert_eq!(beyond_bore((31.53, 0.01), bore, (0.0, 0.4)), None);
        // Beyond it, but the near side shows a roll-off (or a veil) below the band.
        assert_eq!(beyond_bore((31.6, 0.01), bore, (0.5, 0.4)), None);
        // At the limit density the side is not bare.
        assert_eq!(
            beyond_bore((31.6, 0.01), bore, (NO_ROLL_OFF_DENSITY, 0.4)),
            None
        );
        assert!(beyond_bore((31.6, 0.01), bore, (0.99 * NO_ROLL_OFF_DENSITY, 0.4)).is_some());
        // Further beyond than half a spacing is a rim's width, not lost pixels: at 0.4 mm
        // spacing an excess of 0.195 mm is taken, one of 0.205 mm is not.
        assert!(beyond_bore((31.73, 0.01), bore, (0.0, 0.4)).is_some());
        assert_eq!(beyond_bore((31.74, 0.01), bore, (0.0, 0.4)), None);
    }
}
