//! Why a flange scan gives no TCP ([`TcpError`], with what was counted or what was degenerate as
//! typed values), and the names of the edge methods that results and errors refer to.

use serde::{Deserialize, Serialize};

/// An edge method (one per file in [`super::edge`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeMethod {
    /// Ray pairs across the rim of a pixel lattice ([`super::edge::lattice`]).
    Lattice,
    /// The boundary of the face points ([`super::edge::boundary`]).
    Boundary,
    /// The published nearest-neighbour ring ([`super::edge::paper`]).
    Paper,
    /// The published outer flange circle ([`super::edge::outer`]).
    Outer,
}

impl EdgeMethod {
    /// Lower-case name, as in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            EdgeMethod::Lattice => "lattice",
            EdgeMethod::Boundary => "boundary",
            EdgeMethod::Paper => "paper",
            EdgeMethod::Outer => "outer",
        }
    }
}

impl std::fmt::Display for EdgeMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a scan gave no TCP at all (a measurement failure, exit code 1).
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum TcpError {
    /// Too few points to work with.
    #[error("too few points: {found}, at least {needed} needed")]
    TooFewPoints {
        /// Points there.
        found: usize,
        /// Points needed.
        needed: usize,
    },
    /// No plane was found.
    #[error("no plane found among {points} points (inlier threshold {threshold_mm} mm)")]
    NoPlane {
        /// Points searched.
        points: usize,
        /// The threshold used.
        threshold_mm: f64,
    },
    /// Planes were found but none has a hole like the centring hole.
    #[error("no plane with a hole like the centring hole; planes seen: {planes}")]
    NoHole {
        /// The planes and why each was rejected.
        planes: String,
    },
    /// Too few samples of the edge to locate it.
    #[error("the hole edge could not be located: only {found} {what} (the {method} method needs {needed})")]
    TooFewEdgeSamples {
        /// The edge method.
        method: EdgeMethod,
        /// What was counted.
        what: EdgeSamples,
        /// How many there were.
        found: usize,
        /// How many the method needs.
        needed: usize,
    },
    /// The outer method found no circle of the given radius.
    #[error("the hole edge could not be located: no outer circle of radius {radius_mm} ± {window_mm:.2} mm on the face's boundary")]
    NoOuterCircle {
        /// The radius searched for (mm).
        radius_mm: f64,
        /// The tolerance on it (mm).
        window_mm: f64,
    },
    /// The data are degenerate.
    #[error("degenerate data: {0}")]
    Degenerate(Degeneracy),
    /// A setting is out of its range (bad input, not a failed measurement).
    #[error(transparent)]
    Settings(#[from] super::settings::BadSetting),
}

impl TcpError {
    /// True for a measurement that ran and failed (exit code 1); false for settings out of
    /// range (bad input, exit code 2).
    pub fn is_measurement_failure(&self) -> bool {
        !matches!(self, TcpError::Settings(_))
    }
}

/// What an edge method counts before it fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EdgeSamples {
    /// Face points near the coarse hole's edge.
    #[error("face points near the hole edge")]
    FacePointsNearEdge,
    /// Innermost face points of the boundary bins.
    #[error("boundary samples around the hole")]
    BoundarySamples,
    /// Pairs of lattice neighbours across the rim.
    #[error("point pairs straddle the hole edge")]
    StraddlingPairs,
}

/// How the data are degenerate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Degeneracy {
    /// The cloud spans no area.
    #[error("the points span no area (all on one line or at one point)")]
    NoArea,
    /// The dominant plane's points coincide.
    #[error("the dominant plane's points coincide: no spacing")]
    NoSpacing,
    /// A plane's inliers are collinear.
    #[error("the points of a plane are collinear")]
    PlaneCollinear,
    /// The face points are collinear.
    #[error("the face points are collinear")]
    FaceCollinear,
    /// The paper's ring points are collinear.
    #[error("the {points} ring points are collinear")]
    RingCollinear {
        /// Ring points.
        points: usize,
    },
    /// An edge method's samples define no circle.
    #[error("the {0} do not define a circle")]
    NoCircle(CircleSamples),
}

/// Which samples a circle was fitted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CircleSamples {
    /// The boundary method's samples.
    #[error("boundary samples")]
    Boundary,
    /// The lattice method's pair midpoints.
    #[error("edge pairs")]
    Pairs,
    /// The lattice method's sector extremes.
    #[error("sector extremes")]
    SectorExtremes,
    /// The outer method's rim points.
    #[error("outer rim points")]
    OuterRim,
}
