//! A finished run as the app shows it ([`RunView`]): the run, its summary, its 3D scene and its plotted series,
//! decimated for drawing ([`PlotData`], [`decimate`]).

use super::RerunError;
use crate::metrics::{self, Summary};
use crate::render::Scene;
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::{self, Run};
use egui_plot::PlotPoint;
use std::time::Instant;

/// The most points a plotted series keeps (min/max per bucket, so peaks survive); runs log ~5,500 samples.
pub const MAX_PLOT_POINTS: usize = 2000;

/// One series of a plot, already decimated for drawing.
pub type Series = Vec<PlotPoint>;

/// What the plots draw of one run: decimated series, the gust windows and the saturated spans.
#[derive(Debug, Clone, Default)]
pub struct PlotData {
    /// Position tracking error per axis (x, y, z), up to the touchdown.
    pub error_m: [Series; 3],
    /// Its norm.
    pub error_norm_m: Series,
    /// True disturbance force per axis.
    pub disturbance_n: [Series; 3],
    /// The observer's estimate per axis (empty without an observer).
    pub estimate_n: [Series; 3],
    /// The gear's height above the flight deck while it is over the deck's footprint
    /// ([`gear_height_over_deck_m`]): one series per stretch over the deck, none before the UAV reaches it.
    pub gear_above_deck_m: Vec<Series>,
    /// The deck's heave.
    pub deck_heave_m: Series,
    /// Norm of the commanded force.
    pub force_cmd_n: Series,
    /// Norm of the applied force (after the actuator).
    pub force_applied_n: Series,
    /// Spans of time where the command was saturated.
    pub saturated_s: Vec<(f64, f64)>,
    /// The saturation limit.
    pub max_force_n: f64,
    /// The navigation's position error, estimate − truth, per axis up to the touchdown (empty with ideal
    /// navigation).
    pub nav_error_m: [Series; 3],
    /// The navigation's 3σ of position per axis (empty with ideal navigation).
    pub nav_3sigma_m: [Series; 3],
}

/// A finished run as the app shows it: the run, its summary, its 3D scene and its plotted series.
#[derive(Debug, Clone)]
pub struct RunView {
    /// The scenario flown.
    pub scenario: Scenario,
    /// The controller that flew it.
    pub kind: ControllerKind,
    /// The run.
    pub run: Run,
    /// Its summary (outcome, touchdown figures).
    pub summary: Summary,
    /// What the renderer draws.
    pub scene: Scene,
    /// What the plots draw.
    pub plots: PlotData,
    /// Gust windows: name, start, end.
    pub gust_windows_s: Vec<(String, f64, f64)>,
    /// Wall time of the simulation and the preparation.
    pub compute_s: f64,
}

impl RunView {
    /// Flies `scenario` with `kind` and prepares what the app shows. The scenario must be valid.
    pub fn fly(scenario: &Scenario, kind: ControllerKind) -> Result<RunView, RerunError> {
        let t0 = Instant::now();
        let run = sim::run(scenario, kind).map_err(|e| RerunError::Sim(e.to_string()))?;
        let summary = metrics::summarize(&run, scenario.simulation.seed);
        let scene = Scene::from_run(scenario, &run);
        let plots = PlotData::of(
            &run,
            scenario.uav.force_limit_n(),
            &scene.ship_motion,
            scenario.uav.gear_height_m,
        );
        let gust_windows_s = metrics::gust_windows(&run.gusts)
            .into_iter()
            .map(|w| (w.name, w.start_s, w.end_s))
            .collect();
        Ok(RunView {
            scenario: scenario.clone(),
            kind,
            run,
            summary,
            scene,
            plots,
            gust_windows_s,
            compute_s: t0.elapsed().as_secs_f64(),
        })
    }

    /// The readouts' rows, a label and a value each, in the panel's order: outcome, touchdown figures (or "none"),
    /// the tracking error overall and in each gust, the navigation's error when it estimates. A compared run gives
    /// the same labels for the same scenario, so the panel sets the two side by side.
    pub fn readouts(&self) -> Vec<(String, String)> {
        let s = &self.summary;
        let mut rows = vec![("Outcome".to_string(), s.outcome.name().to_string())];
        match &s.touchdown {
            Some(td) => {
                rows.push((
                    "Touchdown".into(),
                    format!(
                        "t = {:.2} s (nominal {:.1} s)",
                        td.time_s, s.nominal_touchdown_s
                    ),
                ));
                rows.push((
                    "Position error".into(),
                    format!(
                        "{:.3} m (long. {:+.3}, lat. {:+.3})",
                        td.position_error_m, td.longitudinal_error_m, td.lateral_error_m
                    ),
                ));
                rows.push((
                    "Sink rate".into(),
                    format!(
                        "{:.3} m/s (limit {:.2})",
                        td.sink_rate_mps, self.scenario.touchdown.max_sink_rate_mps
                    ),
                ));
                rows.push((
                    "Relative speed".into(),
                    format!("{:.3} m/s", td.relative_speed_mps),
                ));
            }
            None => rows.push(("Touchdown".into(), "none".into())),
        }
        rows.push((
            "Max tracking error".into(),
            format!(
                "{:.3} m (RMS {:.3})",
                s.tracking.max_error_m, s.tracking.rms_error_m
            ),
        ));
        for g in &s.tracking.gusts {
            rows.push((
                format!("  in {}", g.name),
                g.max_error_m
                    .map_or("not reached".to_string(), |e| format!("{e:.3} m")),
            ));
        }
        if let Some(n) = &s.navigation {
            rows.push((
                "Estimate − truth".into(),
                format!(
                    "RMS {:.3} m, max {:.3} m, mean NEES {:.1} (9 if consistent)",
                    n.rms_position_error_m, n.max_position_error_m, n.nees_mean
                ),
            ));
        }
        rows
    }

    /// Last logged time.
    pub fn end_s(&self) -> f64 {
        self.scene.end_s
    }

    /// The largest plotted tracking error (norm) between `t0_s` and `t1_s`.
    pub fn max_plotted_error_m(&self, t0_s: f64, t1_s: f64) -> f64 {
        self.plots
            .error_norm_m
            .iter()
            .filter(|p| p.x >= t0_s && p.x <= t1_s)
            .map(|p| p.y)
            .fold(0.0, f64::max)
    }

    /// The navigation's position error ‖estimate − truth‖ and the norm of its per-axis 3σ at the last logged
    /// sample at or before `t_s`, up to the touchdown; `None` with ideal navigation or after the touchdown.
    pub fn nav_error_at(&self, t_s: f64) -> Option<(f64, f64)> {
        let nav = &self.run.navigation_telemetry;
        let s = &self.run.samples;
        if nav.rows() != s.len() || s.is_empty() {
            return None;
        }
        let col = |n: &str| nav.index(n);
        let est = [
            col("est_pos_x_m")?,
            col("est_pos_y_m")?,
            col("est_pos_z_m")?,
        ];
        let sig = [
            col("est_pos_3sigma_x_m")?,
            col("est_pos_3sigma_y_m")?,
            col("est_pos_3sigma_z_m")?,
        ];
        let i = s.partition_point(|x| x.t_s <= t_s + 1e-9).max(1) - 1;
        if s[i].touchdown_mode {
            return None;
        }
        let e = (0..3)
            .map(|k| (nav.value(i, est[k]) - s[i].position_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let s3 = (0..3)
            .map(|k| nav.value(i, sig[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        Some((e, s3))
    }

    /// The largest plotted tracking error (norm) in the window of gust `i` (0-based), if it has one.
    pub fn max_plotted_error_in_gust_m(&self, i: usize) -> Option<f64> {
        let (_, a, b) = self.gust_windows_s.get(i)?;
        Some(self.max_plotted_error_m(*a, *b))
    }
}

/// The height of the gear (the centre of its feet, `gear_height_m` below the centre of mass along the body's z)
/// above the flight deck's surface, measured along the deck's normal, where the gear is over the deck's footprint
/// (its rectangle in the ship's frame); `None` elsewhere. Over the deck this is `trajectory.csv`'s
/// `gear_above_deck_m`; away from it that column measures to the deck's infinite plane, which the ship's pitch swings
/// by ±20 m a kilometre behind the stern, a height above nothing. An engineer reading "height above the deck" means
/// the deck under the gear, so the app shows no value where there is none (the height above the sea is the plotted
/// z position's business).
pub fn gear_height_over_deck_m(
    ship: &crate::ship::ShipMotion,
    gear_height_m: f64,
    s: &crate::sim::Sample,
) -> Option<f64> {
    use glam::{DQuat, DVec3, EulerRot};
    let st = ship.state(s.t_s);
    let a = s.attitude_deg;
    let world_from_body = DQuat::from_euler(
        EulerRot::ZYX,
        a.z.to_radians(),
        a.y.to_radians(),
        a.x.to_radians(),
    );
    let gear_m = s.position_m - world_from_body * DVec3::new(0.0, 0.0, gear_height_m);
    let p_ship = st.world_from_ship.inverse() * (gear_m - st.origin_m);
    let g = &ship.geometry;
    if !g.over_flight_deck(p_ship) {
        return None;
    }
    let deck = &g.parts[0];
    Some(p_ship.z - (deck.center_m.z + deck.half_extents_m.z))
}

impl PlotData {
    /// The decimated series of `run`; `ship` and `gear_height_m` for the gear's height over the deck.
    pub fn of(
        run: &Run,
        max_force_n: f64,
        ship: &crate::ship::ShipMotion,
        gear_height_m: f64,
    ) -> PlotData {
        let s = &run.samples;
        let t: Vec<f64> = s.iter().map(|x| x.t_s).collect();
        let d = |f: &dyn Fn(usize) -> f64| decimate(&t, f, MAX_PLOT_POINTS);
        let dhat = run.disturbance_estimate_n();
        let has_observer = dhat.present();
        let mut saturated_s = Vec::new();
        let mut open: Option<f64> = None;
        for x in s {
            match (x.saturated, open) {
                (true, None) => open = Some(x.t_s),
                (false, Some(a)) => {
                    saturated_s.push((a, x.t_s));
                    open = None;
                }
                _ => {}
            }
        }
        if let (Some(a), Some(last)) = (open, s.last()) {
            saturated_s.push((a, last.t_s));
        }
        // the tracking error up to the first contact (after it the UAV sits on the deck, off the reference)
        let n_approach = match &run.touchdown {
            Some(td) => s.partition_point(|x| x.t_s <= td.time_s),
            None => s.len(),
        };
        let ta = &t[..n_approach];
        let da = |f: &dyn Fn(usize) -> f64| decimate(ta, f, MAX_PLOT_POINTS);
        let nav = &run.navigation_telemetry;
        let nav_col = |name: &str| nav.index(name).filter(|_| nav.rows() == s.len());
        let est = ["est_pos_x_m", "est_pos_y_m", "est_pos_z_m"].map(nav_col);
        let sig = [
            "est_pos_3sigma_x_m",
            "est_pos_3sigma_y_m",
            "est_pos_3sigma_z_m",
        ]
        .map(nav_col);
        PlotData {
            error_m: [0, 1, 2].map(|k| da(&|i| s[i].error_m[k])),
            error_norm_m: da(&|i| s[i].error_m.length()),
            disturbance_n: [0, 1, 2].map(|k| d(&|i| s[i].disturbance_n[k])),
            estimate_n: [0, 1, 2].map(|k| {
                if has_observer {
                    d(&|i| dhat.at(i)[k])
                } else {
                    Vec::new()
                }
            }),
            gear_above_deck_m: {
                // the stretches of samples over the deck, each decimated on its own
                let h: Vec<Option<f64>> = s
                    .iter()
                    .map(|x| gear_height_over_deck_m(ship, gear_height_m, x))
                    .collect();
                let mut out = Vec::new();
                let mut i = 0;
                while i < h.len() {
                    if h[i].is_none() {
                        i += 1;
                        continue;
                    }
                    let j = (i..h.len()).find(|&j| h[j].is_none()).unwrap_or(h.len());
                    out.push(decimate(
                        &t[i..j],
                        &|k| h[i + k].unwrap_or(f64::NAN),
                        MAX_PLOT_POINTS,
                    ));
                    i = j;
                }
                out
            },
            deck_heave_m: d(&|i| s[i].deck_heave_m),
            force_cmd_n: d(&|i| s[i].force_cmd_n.length()),
            force_applied_n: d(&|i| s[i].force_applied_n.length()),
            saturated_s,
            max_force_n,
            nav_error_m: [0, 1, 2].map(|k| match est[k] {
                Some(c) => da(&|i| nav.value(i, c) - s[i].position_m[k]),
                None => Vec::new(),
            }),
            nav_3sigma_m: [0, 1, 2].map(|k| match sig[k] {
                Some(c) => da(&|i| nav.value(i, c)),
                None => Vec::new(),
            }),
        }
    }
}

/// At most `max_points` points of `y` over `t`: where there are more samples, each bucket keeps its minimum and
/// maximum in time order, so peaks and the envelope survive.
pub fn decimate(t: &[f64], y: &dyn Fn(usize) -> f64, max_points: usize) -> Series {
    let n = t.len();
    if n <= max_points {
        return (0..n).map(|i| PlotPoint::new(t[i], y(i))).collect();
    }
    let buckets = (max_points / 2).max(1);
    let mut out = Vec::with_capacity(buckets * 2);
    for b in 0..buckets {
        let (i0, i1) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let (mut lo, mut hi) = (i0, i0);
        for i in i0..i1.min(n) {
            if y(i) < y(lo) {
                lo = i;
            }
            if y(i) > y(hi) {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(PlotPoint::new(t[a], y(a)));
        if b != a {
            out.push(PlotPoint::new(t[b], y(b)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec3, EulerRot};

    #[test]
    fn the_gear_height_is_measured_to_the_deck_under_the_gear_only() {
        let s = Scenario::paper();
        let view = RunView::fly(&s, ControllerKind::SmcDob).expect("the paper scenario flies");
        let ship = &view.scene.ship_motion;
        let gh = s.uav.gear_height_m;
        let samples = &view.run.samples;
        // at the start, a kilometre behind the ship, there is no deck under the gear, though the logged height to the
        // deck's infinite plane has a value there
        assert_eq!(gear_height_over_deck_m(ship, gh, &samples[0]), None);
        // where there is deck under the gear, both measure the same distance along its normal (the target lies on
        // the deck's surface), to rounding
        let over: Vec<_> = samples
            .iter()
            .filter_map(|x| gear_height_over_deck_m(ship, gh, x).map(|h| (x, h)))
            .collect();
        assert!(
            over.len() > 100,
            "the UAV lands on the deck, so some samples are over it"
        );
        for (x, h) in &over {
            assert!(
                (h - x.gear_height_above_deck_m).abs() < 1e-9,
                "at {} s: {h} over the deck, {} to its plane",
                x.t_s,
                x.gear_height_above_deck_m
            );
        }
        // a gear placed 2 m above the deck's centre, the UAV level with the deck: 2 m; the same point moved 1 m past
        // the deck's side edge: no deck under it
        let st = ship.state(30.0);
        let deck = &ship.geometry.parts[0];
        let (yaw, pitch, roll) = st.world_from_ship.to_euler(EulerRot::ZYX);
        let placed = |p_ship: DVec3| {
            let mut x = samples[0].clone();
            x.t_s = 30.0;
            x.attitude_deg = DVec3::new(roll, pitch, yaw) * 180.0 / std::f64::consts::PI;
            x.position_m = st.origin_m + st.world_from_ship * (p_ship + DVec3::Z * gh);
            gear_height_over_deck_m(ship, gh, &x)
        };
        let top = deck.center_m + DVec3::Z * deck.half_extents_m.z;
        let h = placed(top + DVec3::Z * 2.0).expect("over the deck");
        assert!((h - 2.0).abs() < 1e-9, "{h}");
        let side = top + DVec3::new(0.0, deck.half_extents_m.y + 1.0, 2.0);
        assert_eq!(placed(side), None);
        // so the plot has no height before the UAV is over the deck
        let first = view.plots.gear_above_deck_m[0][0].x;
        assert!((first - over[0].0.t_s).abs() < 1e-12);
    }
}
