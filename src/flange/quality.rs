//! The quality gate of one TCP measurement: every check that failed is named, so a person
//! knows what to fix (rescan, clean, or change the setting).
//!
//! The limits follow the scan: the fewest edge points from the circumference in point spacings,
//! the largest circle-fit RMS from what the edge method's sampling and the scan's noise explain,
//! the flatness from the noise. Fixed numbers remain only as overrides and for what is
//! geometric (the coverage of the circle, the view angle).

use serde::{Deserialize, Serialize};

/// Limits of the gate; `None` derives the limit from the scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QualityLimits {
    /// Fewest edge points; default: a quarter of the samples the edge method takes on a whole,
    /// sharp edge (a rounded rim gives the lattice method fewer pairs; the coverage check is what
    /// finds a missing sector).
    pub min_ring_points: Option<usize>,
    /// Smallest angular coverage of the edge (deg). Default 300.
    pub min_coverage_deg: f64,
    /// Largest RMS of the circle fit (mm); default: 0.6 spacing plus twice the lateral noise the
    /// edge method leaves in its samples.
    pub max_fit_rms_mm: Option<f64>,
    /// Largest angle between the face normal and the direction to the scanner (deg). Default 60.
    pub max_view_angle_deg: f64,
    /// Largest departure of the face from its plane (RMS of a quadric fit), as a multiple of
    /// the scan's noise σ. Default 0.5.
    pub max_flatness_noise: f64,
    /// Largest difference between the fitted and the nominal radius, when known (mm). Default
    /// 0.1; the face's edge may also lie up to a rounded or chamfered rim's width (1 mm) outside
    /// the bore.
    pub radius_tolerance_mm: f64,
}

impl Default for QualityLimits {
    fn default() -> Self {
        QualityLimits {
            min_ring_points: None,
            min_coverage_deg: 300.0,
            max_fit_rms_mm: None,
            max_view_angle_deg: 60.0,
            max_flatness_noise: 0.5,
            radius_tolerance_mm: 0.1,
        }
    }
}

/// How far outside the bore the face's boundary may end on a rounded or chamfered rim (mm):
/// the roll-off the real exports show reaches about 1 mm.
pub const MAX_RIM_MM: f64 = 1.0;

/// One check of the gate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// The edge spans enough point spacings to resolve a circle.
    Resolution,
    /// The fitted edge is the hole that was found.
    Consistency,
    /// Enough edge samples.
    RingPoints,
    /// Enough of the circle seen.
    Coverage,
    /// The samples fit a circle.
    FitRms,
    /// The face is not too oblique.
    ViewAngle,
    /// The face is flat.
    Flatness,
    /// The radius agrees with the nominal flange's.
    Radius,
}

impl Check {
    /// The check's name, as in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Check::Resolution => "resolution",
            Check::Consistency => "consistency",
            Check::RingPoints => "ring_points",
            Check::Coverage => "coverage",
            Check::FitRms => "fit_rms",
            Check::ViewAngle => "view_angle",
            Check::Flatness => "flatness",
            Check::Radius => "radius",
        }
    }
}

impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Quality {
    /// The failed checks' names, comma-separated.
    pub fn failed_names(&self) -> String {
        self.failed
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The gate's verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// True when every check passed.
    pub ok: bool,
    /// The failed checks (in JSON by name: `resolution`, `consistency`, `ring_points`,
    /// `coverage`, `fit_rms`, `view_angle`, `flatness`, `radius`).
    pub failed: Vec<Check>,
    /// One sentence per failed check with the figures.
    pub reasons: Vec<String>,
}

/// The limits as applied to one scan (mm and deg), reported with the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AppliedLimits {
    /// Fewest edge points.
    pub min_ring_points: usize,
    /// Largest circle-fit RMS (mm).
    pub max_fit_rms_mm: f64,
    /// Smallest coverage (deg).
    pub min_coverage_deg: f64,
    /// Width of the coverage bins (deg).
    pub coverage_bin_deg: f64,
    /// Largest flatness departure (mm).
    pub max_flatness_mm: f64,
    /// Largest view angle (deg).
    pub max_view_angle_deg: f64,
}

/// The edge must span at least this many point spacings: fewer cannot resolve a circle (the
/// coverage bins would be wider than 15° and a few samples would make the whole edge).
pub const MIN_CIRCUMFERENCE_SPACINGS: f64 = 100.0;

/// The figures the gate looks at.
#[derive(Debug, Clone)]
pub struct Figures {
    /// The coarse hole the edge was searched around: its radius (mm) and the distance from its
    /// centre to the fitted one (mm). The coarse hole is good to about a grid cell (two
    /// spacings); an edge fitted far from it is not that hole's.
    pub coarse_radius_mm: f64,
    /// Distance between the coarse and the fitted centre (mm).
    pub coarse_shift_mm: f64,
    /// Points on the edge.
    pub ring_points: usize,
    /// Edge points the method takes on a whole, clean circle.
    pub expected_ring_points: usize,
    /// Angular coverage (deg).
    pub coverage_deg: f64,
    /// Width of the coverage bins (deg).
    pub coverage_bin_deg: f64,
    /// RMS of the circle fit (mm).
    pub fit_rms_mm: f64,
    /// What the edge method's samples scatter by on a clean edge (mm): the default fit-RMS
    /// limit is 0.6 spacing plus twice this.
    pub lateral_noise_mm: f64,
    /// Point spacing (mm).
    pub spacing_mm: f64,
    /// The scan's noise σ (mm).
    pub noise_mm: f64,
    /// Departure of the face from its plane: RMS of a quadric fit's difference from it (mm).
    pub flatness_mm: f64,
    /// Angle between the face normal and the direction to the scanner (deg).
    pub view_angle_deg: f64,
    /// Fitted radius (mm).
    pub radius_mm: f64,
    /// Nominal radius (mm), if known.
    pub nominal_radius_mm: Option<f64>,
}

/// `value ≤ limit`, false when either is NaN (a figure that could not be computed fails).
fn at_most(value: f64, limit: f64) -> bool {
    value <= limit
}

impl QualityLimits {
    /// The limits for a scan with these figures.
    pub fn applied(&self, f: &Figures) -> AppliedLimits {
        AppliedLimits {
            min_ring_points: self
                .min_ring_points
                .unwrap_or((0.25 * f.expected_ring_points as f64).ceil() as usize),
            max_fit_rms_mm: self
                .max_fit_rms_mm
                .unwrap_or(0.6 * f.spacing_mm + 2.0 * f.lateral_noise_mm),
            min_coverage_deg: self.min_coverage_deg,
            coverage_bin_deg: f.coverage_bin_deg,
            max_flatness_mm: self.max_flatness_noise * f.noise_mm,
            max_view_angle_deg: self.max_view_angle_deg,
        }
    }

    /// Applies the gate.
    pub fn judge(&self, f: &Figures) -> (Quality, AppliedLimits) {
        let limits = self.applied(f);
        let mut failed = Vec::new();
        let mut reasons = Vec::new();
        let mut fail = |check: Check, why: String| {
            failed.push(check);
            reasons.push(why);
        };
        let circumference = std::f64::consts::TAU * f.radius_mm / f.spacing_mm;
        if !at_most(MIN_CIRCUMFERENCE_SPACINGS, circumference) {
            fail(Check::Resolution, format!("the edge spans only {circumference:.0} point spacings of {:.3} mm, fewer than {MIN_CIRCUMFERENCE_SPACINGS:.0}: the scan is too coarse to measure a circle of radius {:.3} mm", f.spacing_mm, f.radius_mm));
        }
        let off = (f.radius_mm - f.coarse_radius_mm)
            .abs()
            .max(f.coarse_shift_mm);
        if !at_most(off, 4.0 * f.spacing_mm) {
            fail(Check::Consistency, format!("the fitted edge (radius {:.3} mm, {:.3} mm from the hole's coarse centre) is not the hole that was found (radius {:.3} mm): more than 4 spacings apart", f.radius_mm, f.coarse_shift_mm, f.coarse_radius_mm));
        }
        if f.ring_points < limits.min_ring_points {
            fail(
                Check::RingPoints,
                format!(
                    "{} edge points, fewer than the {} needed (a quarter of the {} a whole, sharp edge gives)",
                    f.ring_points, limits.min_ring_points, f.expected_ring_points
                ),
            );
        }
        if f.coverage_deg < limits.min_coverage_deg {
            fail(Check::Coverage, format!("the edge is seen over {:.0}° of its circle, less than {:.0}° (occluded or cut off?)", f.coverage_deg, limits.min_coverage_deg));
        }
        if !at_most(f.fit_rms_mm, limits.max_fit_rms_mm) {
            fail(
                Check::FitRms,
                format!(
                    "circle fit RMS {:.4} mm exceeds {:.4} mm (0.6 × the {:.3} mm spacing + 2 × the samples' {:.4} mm lateral noise): the edge is not a clean circle",
                    f.fit_rms_mm, limits.max_fit_rms_mm, f.spacing_mm, f.lateral_noise_mm
                ),
            );
        }
        if f.view_angle_deg > limits.max_view_angle_deg {
            fail(Check::ViewAngle, format!("the face is seen {:.1}° from straight on, more than {:.0}°: too oblique to measure its edge", f.view_angle_deg, limits.max_view_angle_deg));
        }
        if !at_most(f.flatness_mm, limits.max_flatness_mm) {
            fail(Check::Flatness, format!("the face departs from its plane by {:.4} mm RMS (a quadric fit), more than {} × the scan's {:.4} mm noise: it is not flat", f.flatness_mm, self.max_flatness_noise, f.noise_mm));
        }
        if let Some(n) = f.nominal_radius_mm {
            let d = f.radius_mm - n;
            if d < -self.radius_tolerance_mm || d > self.radius_tolerance_mm + MAX_RIM_MM {
                fail(
                    Check::Radius,
                    format!(
                        "radius {:.4} mm differs from the nominal {:.4} mm by {:+.4} mm, outside −{} to +{} mm",
                        f.radius_mm, n, d, self.radius_tolerance_mm, self.radius_tolerance_mm + MAX_RIM_MM
                    ),
                );
            }
        }
        (
            Quality {
                ok: failed.is_empty(),
                failed,
                reasons,
            },
            limits,
        )
    }
}
