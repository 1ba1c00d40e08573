//! The checks of [`TcpSettings`] before a measurement: every number a library caller can set is
//! finite and within its range, so a bad setting is refused by name instead of producing a
//! result from, say, a zero voxel or a negative threshold. (The command line's own value parsers
//! refuse the same ranges before they get here.)

use super::tcp::{Clean, Method, TcpSettings};
use crate::filter::Crop;

/// A setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("setting {name} = {value} is out of range: expected {expected}")]
pub struct BadSetting {
    /// The setting (its field path in [`TcpSettings`]).
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// The range it must lie in.
    pub expected: &'static str,
}

fn positive(name: &'static str, value: f64) -> Result<(), BadSetting> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(BadSetting {
            name,
            value,
            expected: "a finite number above 0",
        })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<(), BadSetting> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(BadSetting {
            name,
            value,
            expected: "a finite number of at least 0",
        })
    }
}

fn within(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), BadSetting> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(BadSetting {
            name,
            value,
            expected,
        })
    }
}

fn finite(name: &'static str, values: &[f64]) -> Result<(), BadSetting> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(BadSetting {
            name,
            value,
            expected: "finite coordinates",
        }),
    }
}

fn at_least(
    name: &'static str,
    value: usize,
    least: usize,
    expected: &'static str,
) -> Result<(), BadSetting> {
    if value >= least {
        Ok(())
    } else {
        Err(BadSetting {
            name,
            value: value as f64,
            expected,
        })
    }
}

impl TcpSettings {
    /// Checks every setting against its range (see the module docs).
    pub fn validate(&self) -> Result<(), BadSetting> {
        if let Method::Outer { radius_mm } = self.method {
            positive("method.radius_mm", radius_mm)?;
        }
        if let Some(v) = self.viewpoint {
            finite("viewpoint", v.coords.as_slice())?;
        }
        match self.crop {
            Some(Crop::Box { min, max }) => {
                finite("crop.min", min.coords.as_slice())?;
                finite("crop.max", max.coords.as_slice())?;
            }
            Some(Crop::Sphere { center, radius_mm }) => {
                finite("crop.center", center.coords.as_slice())?;
                positive("crop.radius_mm", radius_mm)?;
            }
            None => {}
        }
        if let Some(v) = self.voxel_mm {
            positive("voxel_mm", v)?;
        }
        match self.clean {
            Some(Clean::Statistical { k, alpha }) => {
                at_least("clean.k", k, 1, "at least 1 neighbour")?;
                non_negative("clean.alpha", alpha)?;
            }
            Some(Clean::Radius {
                radius_mm,
                min_neighbours,
            }) => {
                positive("clean.radius_mm", radius_mm)?;
                at_least(
                    "clean.min_neighbours",
                    min_neighbours,
                    1,
                    "at least 1 neighbour",
                )?;
            }
            Some(Clean::None) | None => {}
        }
        if let Some(v) = self.plane_threshold_mm {
            positive("plane_threshold_mm", v)?;
        }
        at_least("max_planes", self.max_planes, 1, "at least 1 plane")?;
        at_least(
            "paper_samples",
            self.paper_samples,
            3,
            "at least 3 circle samples",
        )?;
        let l = &self.limits;
        within(
            "limits.min_coverage_deg",
            l.min_coverage_deg,
            0.0,
            360.0,
            "an angle from 0 to 360°",
        )?;
        if let Some(v) = l.max_fit_rms_mm {
            positive("limits.max_fit_rms_mm", v)?;
        }
        within(
            "limits.max_view_angle_deg",
            l.max_view_angle_deg,
            0.0,
            90.0,
            "an angle from 0 to 90°",
        )?;
        non_negative("limits.max_flatness_noise", l.max_flatness_noise)?;
        non_negative("limits.radius_tolerance_mm", l.radius_tolerance_mm)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn the_defaults_pass_and_each_bad_setting_is_named() {
        assert_eq!(TcpSettings::default().validate(), Ok(()));
        let bad = |s: TcpSettings| s.validate().unwrap_err().name;
        let d = TcpSettings::default;
        assert_eq!(
            bad(TcpSettings {
                voxel_mm: Some(0.0),
                ..d()
            }),
            "voxel_mm"
        );
        assert_eq!(
            bad(TcpSettings {
                plane_threshold_mm: Some(f64::NAN),
                ..d()
            }),
            "plane_threshold_mm"
        );
        assert_eq!(
            bad(TcpSettings {
                viewpoint: Some(Point3::new(0.0, f64::INFINITY, 0.0)),
                ..d()
            }),
            "viewpoint"
        );
        assert_eq!(
            bad(TcpSettings {
                method: Method::Outer { radius_mm: -3.0 },
                ..d()
            }),
            "method.radius_mm"
        );
        assert_eq!(
            bad(TcpSettings {
                max_planes: 0,
                ..d()
            }),
            "max_planes"
        );
        let mut s = d();
        s.limits.min_coverage_deg = 361.0;
        assert_eq!(bad(s), "limits.min_coverage_deg");
        let e = TcpSettings {
            clean: Some(Clean::Radius {
                radius_mm: 0.5,
                min_neighbours: 0,
            }),
            ..d()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "setting clean.min_neighbours = 0 is out of range: expected at least 1 neighbour"
        );
    }
}
