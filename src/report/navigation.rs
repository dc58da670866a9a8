//! The navigation figure of a report flown with estimates (`navigation.kind = "ekf"`, the `paper-rtk`,
//! `paper-gnss` and `paper-vision` presets): what the flight computer believed against the truth.
//!
//! - the position estimate's error x̂ − x per axis inside the filter's own ±3σ (a consistent filter keeps its error
//!   inside about 99.7 % of the time);
//! - the NEES ε = δxᵀ P⁻¹ δx of position, velocity and attitude (9 states) against the two-sided 95 % bounds of a
//!   χ²(9) variable, [`NEES_BOUNDS_9`]: a consistent filter's ε stays between them about 95 % of the time (Bar-Shalom,
//!   Li and Kirubarajan 2001, §5.4).
//!
//! The figure is drawn for the main run (smc-dob where flown) over its approach (to first contact).
//!
//! [`observer_tradeoff`] flies the scenario with `smc-dob` at each observer gain of [`OBSERVER_GAINS_PER_S`]: a
//! larger L follows the gusts more closely (the true tracking error falls) and passes more of the sensors' noise on
//! to the command (the force command's step-to-step jitter rises), the trade-off an estimate-fed observer is tuned on.

use super::ControllerRun;
use crate::metrics::approach_samples;
use crate::nav::NavigationKind;
use crate::plot::{BLACK, BLUE, GREY, Legend, Panel, RED, Series, TimeSeriesFigure};
use crate::scenario::{ControllerKind, Scenario};

/// The file name of the observer-gain trade-off figure.
pub const TRADEOFF_FIGURE: &str = "observer_tradeoff.png";

/// The observer gains L (1/s) of the trade-off.
pub const OBSERVER_GAINS_PER_S: [f64; 5] = [5.0, 10.0, 20.0, 40.0, 80.0];

/// One gain's landing: the true tracking error and the command's jitter over the approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TradeoffPoint {
    /// L (1/s).
    pub gain_per_s: f64,
    /// RMS of the true ‖p − p_d‖ over the approach (m).
    pub rms_error_m: f64,
    /// RMS of the force command's change between logged samples, ‖ΔF_c‖ (N), over the approach.
    pub command_jitter_n: f64,
}

/// Flies `scenario` with `smc-dob` at each of [`OBSERVER_GAINS_PER_S`]; `None` with ideal navigation (the
/// trade-off is the sensors' noise against the gusts) or where a landing cannot be set up.
pub fn observer_tradeoff(scenario: &Scenario) -> Option<Vec<TradeoffPoint>> {
    if scenario.navigation.kind == NavigationKind::Ideal {
        return None;
    }
    OBSERVER_GAINS_PER_S
        .iter()
        .map(|&l| {
            let mut s = scenario.clone();
            s.controller.observer_gain = l;
            let run = crate::sim::run(&s, ControllerKind::SmcDob).ok()?;
            let a = approach_samples(&run);
            let n = a.len().max(1) as f64;
            let rms_error_m =
                (a.iter().map(|x| x.error_m.length_squared()).sum::<f64>() / n).sqrt();
            let jitter = a
                .windows(2)
                .map(|w| (w[1].force_cmd_n - w[0].force_cmd_n).length_squared())
                .sum::<f64>();
            Some(TradeoffPoint {
                gain_per_s: l,
                rms_error_m,
                command_jitter_n: (jitter / (n - 1.0).max(1.0)).sqrt(),
            })
        })
        .collect()
}

/// The trade-off as a figure: the tracking error and the command's jitter against L.
pub fn tradeoff_figure(scenario: &Scenario, points: &[TradeoffPoint]) -> TimeSeriesFigure {
    let xs = |f: fn(&TradeoffPoint) -> f64| points.iter().map(|p| (p.gain_per_s, f(p))).collect();
    TimeSeriesFigure {
        title: format!(
            "{}: the observer gain's trade-off (smc-dob, noisy sensors)",
            scenario.name
        ),
        x_label: "observer gain L (1/s)".into(),
        panels: vec![
            Panel::new(
                "RMS tracking error (m)",
                vec![
                    Series::new("true ‖p − p_d‖, RMS", BLUE, xs(|p| p.rms_error_m)).with_markers(),
                ],
            ),
            Panel::new(
                "command jitter (N)",
                vec![
                    Series::new(
                        "‖ΔF_c‖ between samples, RMS",
                        RED,
                        xs(|p| p.command_jitter_n),
                    )
                    .with_markers(),
                ],
            ),
        ],
        size_px: (1200, 800),
        ..TimeSeriesFigure::default()
    }
}

/// The file name of the navigation figure.
pub const NAVIGATION_FIGURE: &str = "navigation.png";

/// The 2.5 % and 97.5 % quantiles of χ²(9): the two-sided 95 % interval of a consistent 9-state NEES.
pub const NEES_BOUNDS_9: (f64, f64) = (2.700_39, 19.022_77);

/// The navigation figure of `runs`' main run, or `None` where it flew with ideal navigation.
pub fn navigation(runs: &[ControllerRun]) -> Option<TimeSeriesFigure> {
    let main = runs
        .iter()
        .find(|r| r.run.controller == "smc-dob")
        .or_else(|| runs.first())?;
    let run = &main.run;
    let nav = &run.navigation_telemetry;
    let est = ["est_pos_x_m", "est_pos_y_m", "est_pos_z_m"].map(|n| nav.index(n));
    let sigma = [
        "est_pos_3sigma_x_m",
        "est_pos_3sigma_y_m",
        "est_pos_3sigma_z_m",
    ]
    .map(|n| nav.index(n));
    let nees = nav.index("nav_nees")?;
    let samples = approach_samples(run);
    if samples.is_empty() {
        return None;
    }
    let mut panels = Vec::with_capacity(4);
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let (e, s) = (est[k]?, sigma[k]?);
        let err: Vec<(f64, f64)> = samples
            .iter()
            .enumerate()
            .map(|(i, smp)| (smp.t_s, nav.value(i, e) - smp.position_m[k]))
            .collect();
        let up: Vec<(f64, f64)> = samples
            .iter()
            .enumerate()
            .map(|(i, smp)| (smp.t_s, nav.value(i, s)))
            .collect();
        let down: Vec<(f64, f64)> = up.iter().map(|&(t, v)| (t, -v)).collect();
        // the scale follows the filter's 3σ after its first second (the start-up transient would set it otherwise)
        let settled = up.iter().filter(|(t, _)| *t >= 1.0).map(|(_, v)| *v);
        let limit = settled.fold(0.0_f64, f64::max).max(1e-3) * 1.6;
        let mut p = Panel::new(
            format!("estimate − truth, {axis} (m)"),
            vec![
                Series::new(format!("error {axis}"), BLUE, err),
                Series::new("±3σ", GREY, up).dashed().width(1),
                Series::new("", GREY, down).dashed().width(1),
            ],
        )
        .legend(Legend::UpperRight);
        p.y_range = Some((-limit, limit));
        panels.push(p);
    }
    let eps: Vec<(f64, f64)> = samples
        .iter()
        .enumerate()
        .map(|(i, s)| (s.t_s, nav.value(i, nees)))
        .collect();
    let t0 = samples[0].t_s;
    let t1 = samples[samples.len() - 1].t_s;
    let (lo, hi) = NEES_BOUNDS_9;
    let mut p = Panel::new(
        "NEES (9 states)",
        vec![
            Series::new("NEES", BLACK, eps).width(1),
            Series::new("χ²(9) 95 % bounds", RED, vec![(t0, lo), (t1, lo)])
                .dashed()
                .width(1),
            Series::new("", RED, vec![(t0, hi), (t1, hi)])
                .dashed()
                .width(1),
        ],
    );
    p.y_range = Some((0.0, 3.0 * hi));
    panels.push(p);
    Some(TimeSeriesFigure {
        title: format!(
            "{}: navigation error against its ±3σ, and the NEES ({})",
            run.scenario_name, run.controller
        ),
        panels,
        size_px: (1600, 1100),
        ..TimeSeriesFigure::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nees_bounds_are_chi_square_9_quantiles() {
        // χ²(k) CDF for odd k through the regularised gamma series: P(k/2, x/2) = 1 − Q; at the bounds it is
        // 0.025 and 0.975 (tables: 2.700 and 19.023)
        fn cdf(k: f64, x: f64) -> f64 {
            let (a, z) = (k / 2.0, x / 2.0);
            let mut term = 1.0 / a;
            let mut sum = term;
            for n in 1..200 {
                term *= z / (a + n as f64);
                sum += term;
            }
            // Γ(4.5) = 3.5 · 2.5 · 1.5 · 0.5 · √π
            let gamma = 3.5 * 2.5 * 1.5 * 0.5 * std::f64::consts::PI.sqrt();
            sum * (-z).exp() * z.powf(a) / gamma
        }
        assert!((cdf(9.0, NEES_BOUNDS_9.0) - 0.025).abs() < 1e-5);
        assert!((cdf(9.0, NEES_BOUNDS_9.1) - 0.975).abs() < 1e-5);
    }
}
