//! A flange-sized flat disc with no hole, as XYZ text: the input that has a face but no TCP.

/// Points on a 0.2 mm grid within 30 mm of the z axis, at z = 760 + `slope` × x (mm), one
/// "x y z" line each.
pub fn flat_disc_xyz(slope: f64) -> String {
    let mut text = String::new();
    for i in -150..=150 {
        for j in -150..=150 {
            let (x, y) = (i as f64 * 0.2, j as f64 * 0.2);
            if x.hypot(y) < 30.0 {
                text.push_str(&format!("{x} {y} {}\n", 760.0 + slope * x));
            }
        }
    }
    text
}
