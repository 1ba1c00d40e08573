//! The simulated scene: parts built from analytic patches (an ISO 9409-1 flange with its wrist,
//! a setting ring on its table, clutter) placed in the scanner frame `S`.

use super::surface::{Cutout, Label, Outline, Surface};
use crate::flange::FlangeSpec;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// A rigid object: patches in its own frame and the pose that maps that frame into `S`.
#[derive(Debug, Clone)]
pub struct Object {
    /// Patches and what each one is.
    pub patches: Vec<(Surface, Label)>,
    /// Object frame → scanner frame.
    pub pose: Isometry3<f64>,
    /// Radius (mm) of a sphere about the object origin that holds every patch.
    pub bound_radius_mm: f64,
    /// Whether the scan window is sized to this object (the part), or it is only background.
    pub target: bool,
}

/// Everything the virtual scanner can see.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// The objects.
    pub objects: Vec<Object>,
}

/// How a flange is modelled beyond its ISO 9409-1 table entry.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeModel {
    /// Nominal geometry.
    pub spec: FlangeSpec,
    /// 45° chamfer at the centring-hole edge, width in mm (0: a sharp edge).
    pub chamfer_mm: f64,
    /// Rounded (filleted) centring-hole edge of this radius in mm (0: none), modelled by six
    /// cone segments of the quarter circle; not with a chamfer.
    pub round_mm: f64,
    /// Extra cut-outs in the face: (count, diameter, pitch radius) in mm, 3 mm deep, evenly
    /// spaced and turned half a step from the bolt holes (pockets, a narrow land).
    pub extra_holes: Option<(usize, f64, f64)>,
    /// Radial slots cut into the face, 3 mm deep.
    pub slots: Option<Slots>,
    /// Whether the robot wrist is modelled behind the flange.
    pub wrist: bool,
    /// Distance of the wrist shoulder behind the face (mm; ISO-style wrists: 10–15).
    pub shoulder_depth_mm: f64,
    /// How much larger the wrist radius is than the flange's (mm).
    pub wrist_extra_radius_mm: f64,
    /// A cable of this radius (mm) lying across the face, or none.
    pub cable_radius_mm: Option<f64>,
    /// A plate in front of the face that hides this sector (rad from the flange x axis).
    pub occluded_sector_rad: Option<(f64, f64)>,
}

/// Radial slots cut into a flange face: `count` slots `width_mm` wide with round ends, each
/// reaching from `from_mm` to `to_mm` from the flange axis, evenly spaced and turned half a
/// step from the bolt holes (as [`FlangeModel::extra_holes`] are), 3 mm deep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Slots {
    /// How many.
    pub count: usize,
    /// Width (mm).
    pub width_mm: f64,
    /// Distance of the inner end from the axis (mm).
    pub from_mm: f64,
    /// Distance of the outer end from the axis (mm).
    pub to_mm: f64,
}

/// Depth of the simulated pockets and slots (mm).
const CUTOUT_DEPTH_MM: f64 = 3.0;

/// The fields of "N:A:B…": a whole count N and `lengths` finite numbers after it; None where the
/// form differs.
fn count_and_lengths(s: &str, lengths: usize) -> Option<(usize, Vec<f64>)> {
    let fields: Vec<&str> = s.split(':').map(str::trim).collect();
    let (count, rest) = fields.split_first()?;
    if rest.len() != lengths {
        return None;
    }
    let count = count.parse::<usize>().ok()?;
    let rest = rest
        .iter()
        .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()?;
    Some((count, rest))
}

impl Slots {
    /// Parses "N:W:R1:R2" (count ≥ 1, width > 0, 0 ≤ R1, R2 − R1 ≥ W, in mm).
    pub fn parse(s: &str) -> Result<Slots, String> {
        let bad = || {
            format!(
                "expected N:W:R1:R2 (count, width mm, inner and outer end's distance from the axis mm, \
                 R2 − R1 at least W), found '{s}'"
            )
        };
        let (count, lengths) = count_and_lengths(s, 3).ok_or_else(bad)?;
        match lengths[..] {
            [width_mm, from_mm, to_mm]
                if count >= 1
                    && width_mm > 0.0
                    && from_mm >= 0.0
                    && to_mm - from_mm >= width_mm =>
            {
                Ok(Slots {
                    count,
                    width_mm,
                    from_mm,
                    to_mm,
                })
            }
            _ => Err(bad()),
        }
    }

    /// The slots' outlines on the face, the first at `first` rad from the flange x axis
    /// plus half a step.
    fn cutouts(&self, first: f64) -> Vec<Cutout> {
        let r = self.width_mm / 2.0;
        (0..self.count)
            .map(|k| {
                let a = first + (k as f64 + 0.5) * std::f64::consts::TAU / self.count as f64;
                let at = |d: f64| (d * a.cos(), d * a.sin());
                Cutout {
                    a: at(self.from_mm + r),
                    b: at(self.to_mm - r),
                    r,
                }
            })
            .collect()
    }
}

impl FlangeModel {
    /// Parses extra cut-outs "N:D:R" (count ≥ 1, diameter and pitch radius in mm, positive) for
    /// [`FlangeModel::extra_holes`].
    pub fn parse_holes(s: &str) -> Result<(usize, f64, f64), String> {
        let bad = || format!("expected N:D:R (count, diameter mm, pitch radius mm), found '{s}'");
        let (n, lengths) = count_and_lengths(s, 2).ok_or_else(bad)?;
        match lengths[..] {
            [d, r] if n >= 1 && d > 0.0 && r > 0.0 => Ok((n, d, r)),
            _ => Err(bad()),
        }
    }

    /// Parses a face sector "FROM:TO" in degrees into radians, for
    /// [`FlangeModel::occluded_sector_rad`].
    pub fn parse_sector(s: &str) -> Result<(f64, f64), String> {
        let (a, b) = s
            .split_once(':')
            .ok_or_else(|| format!("expected FROM:TO in degrees, found '{s}'"))?;
        let p = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("expected a number of degrees, found '{v}'"))
        };
        Ok((p(a)?.to_radians(), p(b)?.to_radians()))
    }

    /// The plain flange: sharp hole edge, wrist behind, no clutter.
    pub fn new(spec: FlangeSpec) -> Self {
        FlangeModel {
            spec,
            chamfer_mm: 0.0,
            round_mm: 0.0,
            extra_holes: None,
            slots: None,
            wrist: true,
            shoulder_depth_mm: 12.0,
            wrist_extra_radius_mm: 6.0,
            cable_radius_mm: None,
            occluded_sector_rad: None,
        }
    }

    /// Radius of the true centring-hole edge circle (mm): where the face meets the hole (or the
    /// chamfer, when there is one, since that is the edge a scanner sees on the face).
    pub fn edge_radius_mm(&self) -> f64 {
        self.spec.centring_radius_mm() + self.chamfer_mm + self.round_mm
    }

    /// The flange (and its wrist, cable, occluder) as an object posed by `pose` (F → S).
    pub fn object(&self, pose: Isometry3<f64>) -> Object {
        let s = &self.spec;
        let r_c = s.centring_radius_mm();
        let r_out = s.outer_diameter_mm / 2.0;
        // The face ends where the chamfer or the rounding begins.
        let c = self.chamfer_mm + self.round_mm;
        let r_pitch = s.pitch_circle_mm / 2.0;
        let mut small: Vec<(f64, f64, f64, f64)> = s
            .bolt_angles_rad()
            .into_iter()
            .map(|a| {
                (
                    r_pitch * a.cos(),
                    r_pitch * a.sin(),
                    s.bolt_diameter_mm / 2.0,
                    s.bolt_depth_mm,
                )
            })
            .collect();
        let pa = s.pin_angle_rad();
        small.push((
            r_pitch * pa.cos(),
            r_pitch * pa.sin(),
            s.pin_diameter_mm / 2.0,
            s.pin_depth_mm,
        ));
        if let Some((n, d, r)) = self.extra_holes {
            let first = s.bolt_angles_rad().first().copied().unwrap_or(0.0);
            for k in 0..n {
                let a = first + (k as f64 + 0.5) * std::f64::consts::TAU / n.max(1) as f64;
                small.push((r * a.cos(), r * a.sin(), d / 2.0, CUTOUT_DEPTH_MM));
            }
        }
        let slots = self.slots.map_or_else(Vec::new, |sl| {
            sl.cutouts(s.bolt_angles_rad().first().copied().unwrap_or(0.0))
        });
        let mut patches = vec![
            (
                Surface::Planar {
                    z: 0.0,
                    outline: Outline::Annulus {
                        r_min: r_c + c,
                        r_max: r_out,
                    },
                    holes: small
                        .iter()
                        .map(|&(x, y, r, _)| Cutout::circle(x, y, r))
                        .chain(slots.iter().copied())
                        .collect(),
                    sector: None,
                },
                Label::Face,
            ),
            (
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: r_c,
                    z_min: -s.centring_depth_mm,
                    z_max: -c,
                },
                Label::HoleWall,
            ),
            (
                Surface::Planar {
                    z: -s.centring_depth_mm,
                    outline: Outline::Circle {
                        cx: 0.0,
                        cy: 0.0,
                        r: r_c,
                    },
                    holes: vec![],
                    sector: None,
                },
                Label::HoleBottom,
            ),
            (
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: r_out,
                    z_min: -self.shoulder_depth_mm,
                    z_max: 0.0,
                },
                Label::Rim,
            ),
        ];
        if self.round_mm > 0.0 {
            // The quarter circle from (r_c + ρ, 0) down to (r_c, −ρ) about (r_c + ρ, −ρ).
            let rho = self.round_mm;
            let at = |phi: f64| (r_c + rho - rho * phi.sin(), -rho + rho * phi.cos());
            for k in 0..6 {
                let (a, b) = (
                    (k as f64) * std::f64::consts::FRAC_PI_2 / 6.0,
                    (k as f64 + 1.0) * std::f64::consts::FRAC_PI_2 / 6.0,
                );
                let ((r_high, z_high), (r_low, z_low)) = (at(a), at(b));
                patches.push((
                    Surface::Cone {
                        r_low,
                        z_low,
                        r_high,
                        z_high,
                    },
                    Label::Chamfer,
                ));
            }
        } else if c > 0.0 {
            patches.push((
                Surface::Cone {
                    r_low: r_c,
                    z_low: -c,
                    r_high: r_c + c,
                    z_high: 0.0,
                },
                Label::Chamfer,
            ));
        }
        for slot in &slots {
            patches.push((
                Surface::SlotWall {
                    slot: *slot,
                    z_min: -CUTOUT_DEPTH_MM,
                    z_max: 0.0,
                },
                Label::SmallHole,
            ));
            patches.push((
                Surface::Planar {
                    z: -CUTOUT_DEPTH_MM,
                    outline: Outline::Cutout(*slot),
                    holes: vec![],
                    sector: None,
                },
                Label::SmallHole,
            ));
        }
        for &(x, y, r, depth) in &small {
            patches.push((
                Surface::Tube {
                    cx: x,
                    cy: y,
                    r,
                    z_min: -depth,
                    z_max: 0.0,
                },
                Label::SmallHole,
            ));
            patches.push((
                Surface::Planar {
                    z: -depth,
                    outline: Outline::Circle { cx: x, cy: y, r },
                    holes: vec![],
                    sector: None,
                },
                Label::SmallHole,
            ));
        }
        let r_wrist = r_out + self.wrist_extra_radius_mm;
        let wrist_length = 80.0;
        if self.wrist {
            patches.push((
                Surface::Planar {
                    z: -self.shoulder_depth_mm,
                    outline: Outline::Annulus {
                        r_min: r_out,
                        r_max: r_wrist,
                    },
                    holes: vec![],
                    sector: None,
                },
                Label::Shoulder,
            ));
            patches.push((
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: r_wrist,
                    z_min: -self.shoulder_depth_mm - wrist_length,
                    z_max: -self.shoulder_depth_mm,
                },
                Label::Wrist,
            ));
        }
        if let Some(rc) = self.cable_radius_mm {
            // Across the face half way between hole and rim, resting on it.
            let y = 0.5 * (r_c + r_out);
            let z = rc + 0.2;
            patches.push((
                Surface::Rod {
                    a: Point3::new(-r_wrist - 30.0, y, z),
                    b: Point3::new(r_wrist + 30.0, y, z),
                    r: rc,
                },
                Label::Cable,
            ));
        }
        if let Some(sector) = self.occluded_sector_rad {
            patches.push((
                Surface::Planar {
                    z: 20.0,
                    outline: Outline::Annulus {
                        r_min: 0.0,
                        r_max: r_out + 5.0,
                    },
                    holes: vec![],
                    sector: Some(sector),
                },
                Label::Occluder,
            ));
        }
        let bound = (r_wrist + 30.0).hypot(self.shoulder_depth_mm + wrist_length + 25.0);
        Object {
            patches,
            pose,
            bound_radius_mm: bound,
            target: true,
        }
    }
}

/// The pose (part frame → scanner frame) of a part whose face looks at the scanner: its z axis
/// along −z of the scanner, then tilted by `tilt_rad` about `tilt_axis` (in the scanner's xy
/// plane), spun by `spin_rad` about its own z axis first, and placed at `at` (mm).
pub fn facing_pose(
    at: Vector3<f64>,
    tilt_rad: f64,
    tilt_axis: Vector3<f64>,
    spin_rad: f64,
) -> Isometry3<f64> {
    let face_scanner = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let tilt = UnitQuaternion::from_axis_angle(&Unit::new_normalize(tilt_axis), tilt_rad);
    let spin = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spin_rad);
    Isometry3::from_parts(Translation3::from(at), tilt * face_scanner * spin)
}

/// A setting ring (a ring gauge with a certified bore) lying on a table.
#[derive(Debug, Clone, PartialEq)]
pub struct RingModel {
    /// Bore diameter (mm), e.g. 39.996.
    pub bore_diameter_mm: f64,
    /// Outside diameter (mm).
    pub outer_diameter_mm: f64,
    /// Width (height) of the ring (mm).
    pub width_mm: f64,
    /// Half size of the square table under it (mm).
    pub table_half_size_mm: f64,
}

impl Default for RingModel {
    fn default() -> Self {
        RingModel {
            bore_diameter_mm: 39.996,
            outer_diameter_mm: 71.0,
            width_mm: 15.0,
            table_half_size_mm: 120.0,
        }
    }
}

impl RingModel {
    /// The ring and table as an object posed by `pose` (ring frame → S). Ring frame: origin at
    /// the centre of the top face, z out of the top face; the table is the plane z = -width.
    pub fn object(&self, pose: Isometry3<f64>) -> Object {
        let r_b = self.bore_diameter_mm / 2.0;
        let r_o = self.outer_diameter_mm / 2.0;
        let w = self.width_mm;
        let patches = vec![
            (
                Surface::Planar {
                    z: 0.0,
                    outline: Outline::Annulus {
                        r_min: r_b,
                        r_max: r_o,
                    },
                    holes: vec![],
                    sector: None,
                },
                Label::RingTop,
            ),
            (
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: r_b,
                    z_min: -w,
                    z_max: 0.0,
                },
                Label::Bore,
            ),
            (
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: r_o,
                    z_min: -w,
                    z_max: 0.0,
                },
                Label::RingOuter,
            ),
            (
                Surface::Planar {
                    z: -w,
                    outline: Outline::Rect {
                        half_x: self.table_half_size_mm,
                        half_y: self.table_half_size_mm,
                    },
                    holes: vec![],
                    sector: None,
                },
                Label::Table,
            ),
        ];
        Object {
            patches,
            pose,
            bound_radius_mm: r_o + 5.0,
            target: true,
        }
    }
}

/// A large plane (table or wall) facing the scanner at `distance_mm` along its axis, as
/// background clutter behind or around the part.
pub fn background_plane(distance_mm: f64, half_size_mm: f64) -> Object {
    Object {
        patches: vec![(
            Surface::Planar {
                z: 0.0,
                outline: Outline::Rect {
                    half_x: half_size_mm,
                    half_y: half_size_mm,
                },
                holes: vec![],
                sector: None,
            },
            Label::Table,
        )],
        pose: Isometry3::translation(0.0, 0.0, distance_mm),
        bound_radius_mm: half_size_mm * std::f64::consts::SQRT_2,
        target: false,
    }
}

/// A hit of a ray with the scene.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Distance along the ray (mm).
    pub t: f64,
    /// Cosine of the incidence angle (between the ray and the surface normal), in [0, 1].
    pub cos_incidence: f64,
    /// What was hit.
    pub label: Label,
    /// Index of the object hit.
    pub object: usize,
}

impl Scene {
    /// The nearest hit of the ray from the scanner origin along unit `d` (scanner frame).
    pub fn cast(&self, d: &Vector3<f64>) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (k, obj) in self.objects.iter().enumerate() {
            // Skip objects whose bounding sphere the ray misses.
            let c = obj.pose.translation.vector;
            let along = c.dot(d);
            let closest2 = c.norm_squared() - along * along;
            if closest2 > obj.bound_radius_mm * obj.bound_radius_mm
                || along + obj.bound_radius_mm < 0.0
            {
                continue;
            }
            let inv = obj.pose.inverse();
            let o = inv * Point3::origin();
            let dl = inv * d;
            for (surface, label) in &obj.patches {
                if let Some((t, n)) = surface.intersect(&o, &dl, 1e-6) {
                    if best.is_none_or(|b| t < b.t) {
                        best = Some(Hit {
                            t,
                            cos_incidence: n.dot(&dl).abs().min(1.0),
                            label: *label,
                            object: k,
                        });
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cut_outs_are_parsed_from_a_count_and_lengths() {
        assert_eq!(FlangeModel::parse_holes(" 6 : 4.5 :20"), Ok((6, 4.5, 20.0)));
        assert_eq!(
            Slots::parse("4:3:18:22"),
            Ok(Slots {
                count: 4,
                width_mm: 3.0,
                from_mm: 18.0,
                to_mm: 22.0
            })
        );
        for bad in [
            "6:4.5",
            "6:4.5:20:1",
            "-1:4.5:20",
            "2.5:4.5:20",
            "0:4.5:20",
            "6:0:20",
            "6:nan:20",
            "6:4.5:",
        ] {
            let e = FlangeModel::parse_holes(bad).unwrap_err();
            assert!(
                e.contains("expected N:D:R") && e.contains(bad),
                "{bad}: {e}"
            );
        }
        for bad in [
            "4:3:18",
            "4:3:18:22:1",
            "4:inf:18:22",
            "4:3:-1:22",
            "4:5:18:22",
        ] {
            let e = Slots::parse(bad).unwrap_err();
            assert!(e.contains("expected N:W:R1:R2"), "{bad}: {e}");
        }
    }
}
