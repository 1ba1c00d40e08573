//! Analytic surface patches of the simulated parts, each in its object's frame (mm), and exact
//! ray intersection with them. Circles stay circles (no tessellation), so a simulated hole edge
//! has exactly the radius the part table gives: the ground truth the pipeline is tested against.

use nalgebra::{Point3, Vector3};

/// What a patch is, carried into the simulated cloud so tests can check each point against the
/// surface it came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Label {
    /// The flange face (plane z = 0 of the flange frame).
    Face,
    /// The 45° chamfer at the centring-hole edge.
    Chamfer,
    /// The cylindrical wall of the centring hole.
    HoleWall,
    /// The bottom of the centring hole.
    HoleBottom,
    /// Walls and bottoms of the bolt and pin holes.
    SmallHole,
    /// The outer rim (cylinder) of the flange.
    Rim,
    /// The wrist shoulder behind the flange.
    Shoulder,
    /// The wrist's cylindrical side.
    Wrist,
    /// The setting ring's top face.
    RingTop,
    /// The setting ring's bore wall.
    Bore,
    /// The setting ring's outer wall.
    RingOuter,
    /// A table or wall plane.
    Table,
    /// A cable lying across the part.
    Cable,
    /// An object hiding a sector of the face.
    Occluder,
}

impl Label {
    /// Every label, in code order.
    pub const ALL: [Label; 14] = [
        Label::Face,
        Label::Chamfer,
        Label::HoleWall,
        Label::HoleBottom,
        Label::SmallHole,
        Label::Rim,
        Label::Shoulder,
        Label::Wrist,
        Label::RingTop,
        Label::Bore,
        Label::RingOuter,
        Label::Table,
        Label::Cable,
        Label::Occluder,
    ];

    /// Small integer code, stored as the `label` attribute of debug clouds.
    pub fn code(self) -> u8 {
        Label::ALL.iter().position(|&l| l == self).expect("listed") as u8
    }

    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Label::Face => "face",
            Label::Chamfer => "chamfer",
            Label::HoleWall => "hole_wall",
            Label::HoleBottom => "hole_bottom",
            Label::SmallHole => "small_hole",
            Label::Rim => "rim",
            Label::Shoulder => "shoulder",
            Label::Wrist => "wrist",
            Label::RingTop => "ring_top",
            Label::Bore => "bore",
            Label::RingOuter => "ring_outer",
            Label::Table => "table",
            Label::Cable => "cable",
            Label::Occluder => "occluder",
        }
    }
}

/// A cut-out of a planar patch: the points within `r` of the segment from `a` to `b` ((x, y)
/// in mm) — a round hole where the two coincide, a slot with round ends where they do not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cutout {
    /// One end of the axis segment (mm).
    pub a: (f64, f64),
    /// The other end (mm).
    pub b: (f64, f64),
    /// Half the width (mm): the radius of a round hole, of a slot's ends.
    pub r: f64,
}

impl Cutout {
    /// A round hole of radius `r` about (`x`, `y`) (mm).
    pub fn circle(x: f64, y: f64, r: f64) -> Self {
        Cutout {
            a: (x, y),
            b: (x, y),
            r,
        }
    }

    /// Distance (mm) of (`x`, `y`) from the axis segment.
    fn axis_distance(&self, x: f64, y: f64) -> f64 {
        let (ux, uy) = (self.b.0 - self.a.0, self.b.1 - self.a.1);
        let (px, py) = (x - self.a.0, y - self.a.1);
        let len2 = ux * ux + uy * uy;
        let t = if len2 > 0.0 {
            ((px * ux + py * uy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (px - t * ux).hypot(py - t * uy)
    }

    /// Whether (`x`, `y`) lies strictly inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.axis_distance(x, y) < self.r
    }
}

/// Outline of a planar patch.
#[derive(Debug, Clone, PartialEq)]
pub enum Outline {
    /// Between two radii about the z axis (mm).
    Annulus {
        /// Inner radius (mm), 0 for a full disc.
        r_min: f64,
        /// Outer radius (mm).
        r_max: f64,
    },
    /// A disc of radius `r` about (`cx`, `cy`) (mm).
    Circle {
        /// Centre x (mm).
        cx: f64,
        /// Centre y (mm).
        cy: f64,
        /// Radius (mm).
        r: f64,
    },
    /// An axis-aligned rectangle centred on the z axis (half sizes in mm).
    Rect {
        /// Half size along x (mm).
        half_x: f64,
        /// Half size along y (mm).
        half_y: f64,
    },
    /// The inside of a cut-out (a slot's bottom).
    Cutout(Cutout),
}

/// One bounded surface patch.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    /// Part of the plane z = `z`: inside `outline`, outside every one of `holes`, and within
    /// `sector` (angles in rad about z) where given.
    Planar {
        /// Height of the plane (mm).
        z: f64,
        /// Outline.
        outline: Outline,
        /// Cut-outs: round holes and slots.
        holes: Vec<Cutout>,
        /// Only the angles from `.0` to `.1` (rad, counter-clockwise from x) belong to it.
        sector: Option<(f64, f64)>,
    },
    /// The side of a cylinder parallel to z through (`cx`, `cy`), radius `r`, between `z_min`
    /// and `z_max` (mm).
    Tube {
        /// Axis x (mm).
        cx: f64,
        /// Axis y (mm).
        cy: f64,
        /// Radius (mm).
        r: f64,
        /// Lower end (mm).
        z_min: f64,
        /// Upper end (mm).
        z_max: f64,
    },
    /// A cone about the z axis whose radius runs linearly from `r_low` at `z_low` to `r_high`
    /// at `z_high` (a chamfer).
    Cone {
        /// Radius at the lower end (mm).
        r_low: f64,
        /// Lower end (mm).
        z_low: f64,
        /// Radius at the upper end (mm).
        r_high: f64,
        /// Upper end (mm).
        z_high: f64,
    },
    /// The wall of a slot cut into a plane z = const: the boundary of `slot` between `z_min`
    /// and `z_max` (mm) — two half cylinders at its ends and two planes along its sides.
    SlotWall {
        /// The slot.
        slot: Cutout,
        /// Lower end (mm).
        z_min: f64,
        /// Upper end (mm).
        z_max: f64,
    },
    /// A cylinder about an arbitrary axis from `a` to `b` with radius `r` (a cable).
    Rod {
        /// One end of the axis (mm).
        a: Point3<f64>,
        /// The other end (mm).
        b: Point3<f64>,
        /// Radius (mm).
        r: f64,
    },
}

/// Smallest root above `t_min` of a t² + b t + c = 0 for which `accept` holds, computed without
/// cancellation.
fn quadratic_root(a: f64, b: f64, c: f64, t_min: f64, accept: impl Fn(f64) -> bool) -> Option<f64> {
    if a.abs() < 1e-300 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (mut t1, mut t2) = (q / a, if q != 0.0 { c / q } else { -b / (2.0 * a) });
    if t1 > t2 {
        std::mem::swap(&mut t1, &mut t2);
    }
    [t1, t2].into_iter().find(|&t| t > t_min && accept(t))
}

fn in_sector(x: f64, y: f64, sector: Option<(f64, f64)>) -> bool {
    let Some((from, to)) = sector else {
        return true;
    };
    let a = y.atan2(x).rem_euclid(std::f64::consts::TAU);
    let (from, to) = (
        from.rem_euclid(std::f64::consts::TAU),
        to.rem_euclid(std::f64::consts::TAU),
    );
    if from <= to {
        (from..=to).contains(&a)
    } else {
        a >= from || a <= to
    }
}

impl Surface {
    /// Distance along the ray `o + t d` (|d| = 1, object frame) to this patch, if it is hit
    /// beyond `t_min`, with the unit normal at the hit (not oriented).
    pub fn intersect(
        &self,
        o: &Point3<f64>,
        d: &Vector3<f64>,
        t_min: f64,
    ) -> Option<(f64, Vector3<f64>)> {
        match self {
            Surface::Planar {
                z,
                outline,
                holes,
                sector,
            } => {
                if d.z.abs() < 1e-15 {
                    return None;
                }
                let t = (z - o.z) / d.z;
                if t <= t_min {
                    return None;
                }
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                let inside = match *outline {
                    Outline::Annulus { r_min, r_max } => {
                        let r2 = x * x + y * y;
                        r2 >= r_min * r_min && r2 <= r_max * r_max
                    }
                    Outline::Circle { cx, cy, r } => (x - cx).powi(2) + (y - cy).powi(2) <= r * r,
                    Outline::Rect { half_x, half_y } => x.abs() <= half_x && y.abs() <= half_y,
                    Outline::Cutout(c) => c.axis_distance(x, y) <= c.r,
                };
                let in_hole = holes.iter().any(|h| h.contains(x, y));
                (inside && !in_hole && in_sector(x, y, *sector)).then_some((t, Vector3::z()))
            }
            Surface::Tube {
                cx,
                cy,
                r,
                z_min,
                z_max,
            } => {
                let (ox, oy) = (o.x - cx, o.y - cy);
                let a = d.x * d.x + d.y * d.y;
                let b = 2.0 * (ox * d.x + oy * d.y);
                let c = ox * ox + oy * oy - r * r;
                let t = quadratic_root(a, b, c, t_min, |t| {
                    let z = o.z + t * d.z;
                    z >= *z_min && z <= *z_max
                })?;
                let n = Vector3::new(ox + t * d.x, oy + t * d.y, 0.0) / *r;
                Some((t, n))
            }
            Surface::Cone {
                r_low,
                z_low,
                r_high,
                z_high,
            } => {
                // x² + y² = (r_low + k (z - z_low))²
                let k = (r_high - r_low) / (z_high - z_low);
                let w0 = r_low + k * (o.z - z_low);
                let wd = k * d.z;
                let a = d.x * d.x + d.y * d.y - wd * wd;
                let b = 2.0 * (o.x * d.x + o.y * d.y - w0 * wd);
                let c = o.x * o.x + o.y * o.y - w0 * w0;
                let t = quadratic_root(a, b, c, t_min, |t| {
                    let z = o.z + t * d.z;
                    z >= *z_low && z <= *z_high
                })?;
                let p = o + t * d;
                let rho = (p.x * p.x + p.y * p.y).sqrt().max(1e-300);
                let n = Vector3::new(p.x / rho, p.y / rho, -k).normalize();
                Some((t, n))
            }
            Surface::SlotWall { slot, z_min, z_max } => {
                let (ux, uy) = (slot.b.0 - slot.a.0, slot.b.1 - slot.a.1);
                let len = ux.hypot(uy);
                let (ux, uy) = if len > 0.0 {
                    (ux / len, uy / len)
                } else {
                    (1.0, 0.0)
                };
                let along =
                    |t: f64| (o.x + t * d.x - slot.a.0) * ux + (o.y + t * d.y - slot.a.1) * uy;
                let in_z = |t: f64| (*z_min..=*z_max).contains(&(o.z + t * d.z));
                let mut best: Option<(f64, Vector3<f64>)> = None;
                let mut take = |t: f64, n: Vector3<f64>| {
                    if best.is_none_or(|(b, _)| t < b) {
                        best = Some((t, n));
                    }
                };
                // The round ends: each half cylinder beyond its end of the segment.
                for (end, (cx, cy)) in [(false, slot.a), (true, slot.b)] {
                    let (ox, oy) = (o.x - cx, o.y - cy);
                    let hit = quadratic_root(
                        d.x * d.x + d.y * d.y,
                        2.0 * (ox * d.x + oy * d.y),
                        ox * ox + oy * oy - slot.r * slot.r,
                        t_min,
                        |t| {
                            in_z(t)
                                && if end {
                                    along(t) >= len
                                } else {
                                    along(t) <= 0.0
                                }
                        },
                    );
                    if let Some(t) = hit {
                        take(t, Vector3::new(ox + t * d.x, oy + t * d.y, 0.0) / slot.r);
                    }
                }
                // The straight sides, at ±r across the segment.
                let (nx, ny) = (-uy, ux);
                let across = d.x * nx + d.y * ny;
                if across.abs() > 1e-15 {
                    let o_across = (o.x - slot.a.0) * nx + (o.y - slot.a.1) * ny;
                    for side in [-1.0, 1.0] {
                        let t = (side * slot.r - o_across) / across;
                        if t > t_min && in_z(t) && (0.0..=len).contains(&along(t)) {
                            take(t, Vector3::new(nx, ny, 0.0));
                        }
                    }
                }
                best
            }
            Surface::Rod { a, b, r } => {
                let axis = (b - a).normalize();
                let len = (b - a).norm();
                let oa = o - a;
                let dp = d - axis * d.dot(&axis);
                let op = oa - axis * oa.dot(&axis);
                let t = quadratic_root(
                    dp.norm_squared(),
                    2.0 * dp.dot(&op),
                    op.norm_squared() - r * r,
                    t_min,
                    |t| {
                        let s = (oa + t * d).dot(&axis);
                        (0.0..=len).contains(&s)
                    },
                )?;
                let rel = oa + t * d;
                let n = (rel - axis * rel.dot(&axis)) / *r;
                Some((t, n))
            }
        }
    }

    /// Distance (mm) of `p` (object frame) from the unbounded surface this patch lies on; used
    /// by tests to prove simulated points sit on their surface.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        match self {
            Surface::Planar { z, .. } => (p.z - z).abs(),
            Surface::Tube { cx, cy, r, .. } => {
                (((p.x - cx).powi(2) + (p.y - cy).powi(2)).sqrt() - r).abs()
            }
            Surface::Cone {
                r_low,
                z_low,
                r_high,
                z_high,
            } => {
                // Distance from the generating line in the (rho, z) half-plane.
                let rho = (p.x * p.x + p.y * p.y).sqrt();
                let (dr, dz) = (r_high - r_low, z_high - z_low);
                ((rho - r_low) * dz - (p.z - z_low) * dr).abs() / (dr * dr + dz * dz).sqrt()
            }
            Surface::SlotWall { slot, .. } => (slot.axis_distance(p.x, p.y) - slot.r).abs(),
            Surface::Rod { a, b, r } => {
                let axis = (b - a).normalize();
                let rel = p - a;
                ((rel - axis * rel.dot(&axis)).norm() - r).abs()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A radial slot 4 mm wide along y, from 18 to 28 mm from the axis.
    fn slot() -> Cutout {
        Cutout {
            a: (0.0, 20.0),
            b: (0.0, 26.0),
            r: 2.0,
        }
    }

    #[test]
    fn rays_hit_each_patch_on_its_surface() {
        let o = Point3::new(3.0, -2.0, 760.0);
        let cases = [
            (
                Surface::Planar {
                    z: 0.0,
                    outline: Outline::Annulus {
                        r_min: 10.0,
                        r_max: 40.0,
                    },
                    holes: vec![],
                    sector: None,
                },
                Point3::new(20.0, 5.0, 0.0),
            ),
            (
                Surface::Tube {
                    cx: 0.0,
                    cy: 0.0,
                    r: 15.75,
                    z_min: -3.5,
                    z_max: 0.0,
                },
                Point3::new(15.75 * 0.6, 15.75 * 0.8, -1.0),
            ),
            (
                Surface::Cone {
                    r_low: 15.75,
                    z_low: -0.5,
                    r_high: 16.25,
                    z_high: 0.0,
                },
                Point3::new(16.0, 0.0, -0.25),
            ),
            (
                Surface::Rod {
                    a: Point3::new(-50.0, 0.0, 5.0),
                    b: Point3::new(50.0, 0.0, 5.0),
                    r: 2.0,
                },
                Point3::new(7.0, 0.0, 7.0),
            ),
            (
                Surface::SlotWall {
                    slot: slot(),
                    z_min: -3.0,
                    z_max: 0.0,
                },
                Point3::new(-2.0, 22.0, -1.0),
            ),
            (
                Surface::SlotWall {
                    slot: slot(),
                    z_min: -3.0,
                    z_max: 0.0,
                },
                Point3::new(0.0, 28.0, -0.5),
            ),
            (
                Surface::Planar {
                    z: -3.0,
                    outline: Outline::Cutout(slot()),
                    holes: vec![],
                    sector: None,
                },
                Point3::new(1.0, 27.0, -3.0),
            ),
        ];
        for (s, target) in cases {
            let d = (target - o).normalize();
            let (t, _) = s
                .intersect(&o, &d, 0.0)
                .unwrap_or_else(|| panic!("{s:?} missed"));
            let p = o + t * d;
            assert!(s.distance(&p) < 1e-10, "{s:?}: {}", s.distance(&p));
            assert!((p - target).norm() < 1e-9, "{s:?}: {p} vs {target}");
        }
    }

    #[test]
    fn holes_sectors_and_bounds_exclude() {
        let face = Surface::Planar {
            z: 0.0,
            outline: Outline::Annulus {
                r_min: 10.0,
                r_max: 40.0,
            },
            holes: vec![Cutout::circle(25.0, 0.0, 3.0)],
            sector: Some((0.0, 1.0)),
        };
        let o = Point3::new(0.0, 0.0, 100.0);
        let ray = |x: f64, y: f64| (Point3::new(x, y, 0.0) - o).normalize();
        assert!(face.intersect(&o, &ray(20.0, 1.0), 0.0).is_some());
        assert!(
            face.intersect(&o, &ray(25.0, 0.5), 0.0).is_none(),
            "bolt hole"
        );
        assert!(
            face.intersect(&o, &ray(5.0, 1.0), 0.0).is_none(),
            "centring hole"
        );
        let slotted = Surface::Planar {
            z: 0.0,
            outline: Outline::Annulus {
                r_min: 10.0,
                r_max: 40.0,
            },
            holes: vec![slot()],
            sector: None,
        };
        for (x, y, inside) in [
            (0.0, 23.0, true),
            (1.9, 21.0, true),
            (1.2, 18.5, true),
            (0.0, 27.9, true),
        ] {
            assert_eq!(
                slotted.intersect(&o, &ray(x, y), 0.0).is_none(),
                inside,
                "slot at ({x}, {y})"
            );
        }
        for (x, y) in [(2.1, 23.0), (1.5, 27.9), (0.0, 28.1), (0.0, 17.9)] {
            assert!(
                slotted.intersect(&o, &ray(x, y), 0.0).is_some(),
                "beside the slot at ({x}, {y})"
            );
        }
        let slot_wall = Surface::SlotWall {
            slot: slot(),
            z_min: -3.0,
            z_max: 0.0,
        };
        assert!(
            slot_wall.intersect(&o, &ray(0.0, 23.0), 0.0).is_none(),
            "straight down the slot's middle"
        );
        assert!(
            face.intersect(&o, &ray(-20.0, 1.0), 0.0).is_none(),
            "outside the sector"
        );
        let wall = Surface::Tube {
            cx: 0.0,
            cy: 0.0,
            r: 10.0,
            z_min: -3.0,
            z_max: 0.0,
        };
        assert!(
            wall.intersect(&o, &ray(9.0, 0.0), 0.0).is_none(),
            "passes the wall above its bottom end"
        );
    }
}
