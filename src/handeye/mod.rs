//! Pose-based hand-eye calibration: the classic solvers of AX = XB (Tsai–Lenz, Park–Martin,
//! Horaud–Dornaika, Andreff, Daniilidis) and of the robot-world/hand-eye problem AX = ZB (Shah,
//! Li), for a sensor beside the robot (eye-to-hand) or on its flange (eye-in-hand), with per-sample
//! residuals, robust exclusion, a degeneracy check and bootstrap standard errors.
//!
//! Each sample is the robot's flange pose in its base (`flange_to_base`, F → B) and the target's
//! pose in the sensor (`target_to_sensor`, T → S), both in mm. Eye-to-hand solves
//! `sensor_to_base` (and the target on the flange, `target_to_flange`); eye-in-hand solves
//! `sensor_to_flange` (and the fixed target, `target_to_base`). The formulations follow the papers
//! as OpenCV's `calibrateHandEye` / `calibrateRobotWorldHandEye` implement them (every pair of
//! samples a motion), so results agree with OpenCV's; quaternions are taken with w ≥ 0 throughout.

pub mod algebra;
pub mod andreff;
pub mod convergence;
pub mod daniilidis;
pub mod horaud;
pub mod li;
pub mod park;
pub mod shah;
pub mod solve;
pub mod tsai;

pub use convergence::{convergence, ConvergencePoint, ConvergenceSettings, MethodConvergence};
pub use solve::{
    check_rotations, exclusions, find_outliers, solve_hand_eye, solve_hand_eye_excluding,
    HandEyeError, HandEyeResult, HandEyeSettings, HandEyeUncertainty, Method, RotationSpread,
    Sample, SampleResidual, Setup, MIN_SAMPLES, WEAK_SPREAD_DEG,
};
