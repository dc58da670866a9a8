//! Ground effect: a rotor near a surface makes more thrust for the same speed.
//!
//! Cheeseman and Bennett (1955), from the method of images for a rotor in hover over a plane at height `z`:
//! `T_IGE / T_OGE = 1 / (1 − (R / 4z)²)`. The formula diverges at `z = R/4`; measurements level off near
//! `z/R ≈ 0.5` (e.g. Sanchez-Cuevas et al. 2017 for multirotors), where it gives 4/3, so the height is clamped at
//! [`MIN_HEIGHT_OVER_RADIUS`] radii: the ratio never exceeds 4/3. Out of ground effect (no surface under the rotor,
//! or far above it) the ratio is 1; at 5 radii it is 1.0025.

/// The height (in rotor radii) below which the ratio stays at its value there.
pub const MIN_HEIGHT_OVER_RADIUS: f64 = 0.5;

/// `T_IGE / T_OGE` for a rotor of radius `radius_m` at height `height_m` above the surface under it
/// (`None`: no surface under it).
pub fn thrust_ratio(radius_m: f64, height_m: Option<f64>) -> f64 {
    match height_m {
        None => 1.0,
        Some(z) => {
            let z = z.max(MIN_HEIGHT_OVER_RADIUS * radius_m);
            let q = radius_m / (4.0 * z);
            1.0 / (1.0 - q * q)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ratio against Cheeseman–Bennett at three heights (values worked by hand), the clamp below R/2, and 1 with
    /// nothing under the rotor.
    #[test]
    fn the_ratio_matches_cheeseman_bennett() {
        let r = 0.4;
        // z = R: 1/(1 − 1/16) = 16/15; z = 2R: 64/63; z = R/2: 4/3
        for (z, expected) in [(0.4, 16.0 / 15.0), (0.8, 64.0 / 63.0), (0.2, 4.0 / 3.0)] {
            assert!(
                (thrust_ratio(r, Some(z)) - expected).abs() < 1e-12,
                "z = {z}"
            );
        }
        assert_eq!(thrust_ratio(r, Some(0.01)), thrust_ratio(r, Some(0.2)));
        assert_eq!(thrust_ratio(r, Some(-1.0)), 4.0 / 3.0);
        assert_eq!(thrust_ratio(r, None), 1.0);
    }
}
