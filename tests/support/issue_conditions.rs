// The accuracy targets' conditions, shared by the accuracy tests (included with `include!`;
// not every test file uses every helper).

/// The targets' scanner: 0.12 mm spacing at 760 mm, 0.015 mm depth noise, this fraction of
/// gross outliers, flying pixels at depth jumps with probability 0.3.
#[allow(dead_code)]
fn issue_scanner_with_outliers(outliers: f64) -> flangecal::sim::ScannerModel {
    flangecal::sim::ScannerModel {
        spacing_mm: 0.12,
        noise_mm: 0.015,
        outlier_fraction: outliers,
        flying_probability: 0.3,
        ..flangecal::sim::ScannerModel::default()
    }
}

/// [`issue_scanner_with_outliers`] with 1 % outliers.
#[allow(dead_code)]
fn issue_scanner() -> flangecal::sim::ScannerModel {
    issue_scanner_with_outliers(0.01)
}

/// A random pose facing the scanner: centre uniform within ±`half` mm of (0, 0, 760), face
/// tilted up to `tilt_max_deg` (uniform over the cap) about a random axis across the view, and
/// spun at random about its normal when `spin`.
#[allow(dead_code)]
fn random_facing_pose(
    rng: &mut rand_chacha::ChaCha8Rng,
    half: [f64; 3],
    tilt_max_deg: f64,
    spin: bool,
) -> nalgebra::Isometry3<f64> {
    use rand::RngExt;
    let at = nalgebra::Vector3::new(
        rng.random_range(-half[0]..half[0]),
        rng.random_range(-half[1]..half[1]),
        760.0 + rng.random_range(-half[2]..half[2]),
    );
    let tilt = tilt_max_deg.to_radians() * rng.random::<f64>().sqrt();
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    let spin = if spin {
        rng.random_range(0.0..std::f64::consts::TAU)
    } else {
        0.0
    };
    flangecal::sim::facing_pose(at, tilt, nalgebra::Vector3::new(a.cos(), a.sin(), 0.0), spin)
}
