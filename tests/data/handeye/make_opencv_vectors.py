#!/usr/bin/env python3
"""Test vectors for flangecal's hand-eye solvers, computed by OpenCV.

Writes, beside this script, for each setup (eye-to-hand, eye-in-hand): a poses CSV in the form
`flangecal handeye` reads (`<setup>.csv`: 12 noisy samples, robot flange_to_base and sensor
target_to_sensor, mm, quaternions x y z w) and `opencv.json`: what cv2.calibrateHandEye (Tsai,
Park, Horaud, Andreff, Daniilidis) and cv2.calibrateRobotWorldHandEye (Shah, Li) return for
them, as 4 x 4 row-major matrices in mm (sensor_to_base or sensor_to_flange; for shah and li
also target_to_flange or target_to_base), with the OpenCV version.

The tests read the files only; this script is not needed to run them. Run it with
`pip install opencv-python-headless scipy` (the committed files came from OpenCV 5.1.0):
    python3 tests/data/handeye/make_opencv_vectors.py
Relative rotations between samples stay below 120 degrees: beyond that OpenCV's quaternion
branches may pick opposite signs for the two sides of a motion (flangecal takes w >= 0).
"""
import json
import os

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

HERE = os.path.dirname(os.path.abspath(__file__))
N = 12
NOISE_MM = 0.2
NOISE_DEG = 0.05


def pose(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def inv(m):
    return pose(m[:3, :3].T, -m[:3, :3].T @ m[:3, 3])


def fmt(x):
    return repr(float(x))


def written(m):
    """The pose as the CSV holds it: translation and x y z w quaternion, and that pose exactly."""
    q = Rotation.from_matrix(m[:3, :3]).as_quat()
    if q[3] < 0:
        q = -q
    return list(m[:3, 3]) + list(q), pose(Rotation.from_quat(q).as_matrix(), m[:3, 3])


def samples(rng, setup):
    if setup == "eye-to-hand":
        sensor = pose(Rotation.from_rotvec([0.3, -2.0, 0.4]).as_matrix(), [1200.0, -150.0, 900.0])
        target = pose(Rotation.from_rotvec([0.05, 0.1, 0.7]).as_matrix(), [10.0, -5.0, 60.0])
    else:
        sensor = pose(Rotation.from_rotvec([0.1, -0.2, 1.2]).as_matrix(), [40.0, -80.0, 55.0])
        target = pose(Rotation.from_rotvec([0.0, 0.1, 2.0]).as_matrix(), [700.0, 100.0, -20.0])
    ref = Rotation.from_rotvec([3.0, 0.2, 0.0])
    rows, robots, sensors = [], [], []
    for k in range(N):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        turn = Rotation.from_rotvec(axis * np.radians(rng.uniform(5, 50)))
        robot = pose((turn * ref).as_matrix(), rng.uniform([400, -200, 300], [700, 200, 600]))
        if setup == "eye-to-hand":
            exact = inv(sensor) @ robot @ target
        else:
            exact = inv(sensor) @ inv(robot) @ target
        jitter = pose(
            Rotation.from_rotvec(np.radians(rng.normal(0, NOISE_DEG, 3))).as_matrix(),
            rng.normal(0, NOISE_MM, 3),
        )
        r_vals, robot = written(robot)
        s_vals, meas = written(exact @ jitter)
        rows.append([f"s{k + 1:02d}"] + [fmt(v) for v in r_vals + s_vals])
        robots.append(robot)
        sensors.append(meas)
    return rows, robots, sensors


def check_relative_rotations(robots, sensors):
    for side in (robots, sensors):
        for i in range(len(side)):
            for j in range(i + 1, len(side)):
                rel = side[j][:3, :3].T @ side[i][:3, :3]
                angle = np.degrees(np.linalg.norm(Rotation.from_matrix(rel).as_rotvec()))
                assert angle < 120.0, angle


def solve(setup, robots, sensors):
    out = {}
    g = robots if setup == "eye-in-hand" else [inv(m) for m in robots]
    methods = {
        "tsai": cv2.CALIB_HAND_EYE_TSAI,
        "park": cv2.CALIB_HAND_EYE_PARK,
        "horaud": cv2.CALIB_HAND_EYE_HORAUD,
        "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
        "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
    }
    sensor_key = "sensor_to_base" if setup == "eye-to-hand" else "sensor_to_flange"
    target_key = "target_to_flange" if setup == "eye-to-hand" else "target_to_base"
    for name, m in methods.items():
        r, t = cv2.calibrateHandEye(
            [x[:3, :3] for x in g], [x[:3, 3].reshape(3, 1) for x in g],
            [x[:3, :3] for x in sensors], [x[:3, 3].reshape(3, 1) for x in sensors], method=m)
        out[name] = {sensor_key: pose(r, t.ravel()).tolist()}
    b = robots if setup == "eye-to-hand" else [inv(m) for m in robots]
    for name, m in {"shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
                    "li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI}.items():
        rx, tx, rz, tz = cv2.calibrateRobotWorldHandEye(
            [x[:3, :3] for x in sensors], [x[:3, 3].reshape(3, 1) for x in sensors],
            [x[:3, :3] for x in b], [x[:3, 3].reshape(3, 1) for x in b], method=m)
        out[name] = {
            sensor_key: inv(pose(rz, tz.ravel())).tolist(),
            target_key: inv(pose(rx, tx.ravel())).tolist(),
        }
    return out


def main():
    rng = np.random.default_rng(20261215)
    header = ("name,robot_x_mm,robot_y_mm,robot_z_mm,robot_qx,robot_qy,robot_qz,robot_qw,"
              "sensor_x_mm,sensor_y_mm,sensor_z_mm,sensor_qx,sensor_qy,sensor_qz,sensor_qw")
    doc = {"opencv": cv2.__version__, "noise_mm": NOISE_MM, "noise_deg": NOISE_DEG}
    for setup in ("eye-to-hand", "eye-in-hand"):
        rows, robots, sensors = samples(rng, setup)
        check_relative_rotations(robots, sensors)
        with open(os.path.join(HERE, f"{setup}.csv"), "w") as f:
            f.write(header + "\n")
            for r in rows:
                f.write(",".join(r) + "\n")
        doc[setup] = solve(setup, robots, sensors)
    with open(os.path.join(HERE, "opencv.json"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
