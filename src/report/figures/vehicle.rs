//! `vehicle.png`: the multirotor's attitude, tilt, rotor speeds and gear load.

use super::color::controller_color;
use super::common::{gust_windows, itp_marker, main_run};
use crate::plot::{self, BLACK, Legend, Panel, RED, RGBColor, Series, TimeSeriesFigure};
use crate::report::{ControllerRun, FIGURE_SIZE_PX};
use crate::scenario::Scenario;

/// The colour of the rotor speeds.
const ROTOR_COLOR: RGBColor = RGBColor(90, 60, 160);

/// The file of the multirotor's figure (attitude, tilt, rotor speeds, gear load), drawn for multirotor runs only.
pub const VEHICLE_FIGURE: &str = "vehicle.png";

/// A multirotor run's attitude (desired and actual roll and pitch), tilt, rotor speeds against their limits and gear
/// load, for the main run to the end of the run; `None` for a vehicle without rotors.
pub fn vehicle(scenario: &Scenario, runs: &[ControllerRun]) -> Option<TimeSeriesFigure> {
    let m = scenario.uav.multirotor.as_ref()?;
    let main = main_run(runs);
    let run = &main.run;
    let vt = &run.vehicle_telemetry;
    let rotors: Vec<usize> = (1..=m.rotors.len())
        .filter_map(|i| vt.index(&format!("rotor_{i}_radps")))
        .collect();
    if rotors.is_empty() {
        return None;
    }
    let t1 = run.samples.last().map_or(0.0, |s| s.t_s);
    let color = controller_color(&run.controller);
    let channel = |name: &str| -> Vec<(f64, f64)> {
        match vt.index(name) {
            Some(c) => run
                .samples
                .iter()
                .enumerate()
                .map(|(i, s)| (s.t_s, vt.value(i, c)))
                .collect(),
            None => Vec::new(),
        }
    };
    let mut panels = Vec::new();
    for (i, (name, desired)) in [("roll", "roll_des_deg"), ("pitch", "pitch_des_deg")]
        .iter()
        .enumerate()
    {
        panels.push(
            Panel::new(
                format!("{name} (°)"),
                vec![
                    Series::new(
                        format!("{} {name}", run.controller),
                        color,
                        plot::points(&run.samples, |s| s.t_s, |s| s.attitude_deg[i]),
                    ),
                    Series::new(format!("desired {name}"), BLACK, channel(desired))
                        .dashed()
                        .width(1),
                ],
            )
            .legend(Legend::LowerLeft),
        );
    }
    panels.push(
        Panel::new(
            "tilt (°)",
            vec![
                Series::new(
                    "tilt of the thrust axis",
                    color,
                    plot::points(&run.samples, |s| s.t_s, |s| s.tilt_deg),
                ),
                Series::new(
                    format!("tilt limit {:.0}°", m.max_tilt_deg),
                    RED,
                    vec![(0.0, m.max_tilt_deg), (t1, m.max_tilt_deg)],
                )
                .dashed()
                .width(2),
            ],
        )
        .legend(Legend::LowerLeft),
    );
    let mut speeds: Vec<Series> = rotors
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let pts = run
                .samples
                .iter()
                .enumerate()
                .map(|(i, s)| (s.t_s, vt.value(i, c)))
                .collect();
            // one colour for every rotor, the legend's: one entry names them all
            Series::new(
                if k == 0 {
                    format!("rotor speeds (each of the {})", rotors.len())
                } else {
                    String::new()
                },
                ROTOR_COLOR,
                pts,
            )
            .width(1)
        })
        .collect();
    for (label, w) in [
        ("ω_max", m.max_rotor_speed_radps),
        ("ω_min", m.min_rotor_speed_radps),
    ] {
        speeds.push(
            Series::new(
                format!("{label} {w:.0} rad/s"),
                RED,
                vec![(0.0, w), (t1, w)],
            )
            .dashed()
            .width(2),
        );
    }
    panels.push(Panel::new("ω (rad/s)", speeds).legend(Legend::LowerLeft));
    panels.push(
        Panel::new(
            "gear load (N)",
            vec![Series::new(
                "sum of the feet's normal forces",
                color,
                plot::points(&run.samples, |s| s.t_s, |s| s.gear_load_n),
            )],
        )
        .legend(Legend::UpperLeft),
    );
    Some(TimeSeriesFigure {
        title: format!(
            "The multirotor ({}): attitude desired and flown, tilt, rotor speeds against their limits, gear load",
            run.controller
        ),
        x_range: Some((0.0, t1)),
        panels,
        windows: gust_windows(runs),
        markers: itp_marker(runs),
        size_px: (FIGURE_SIZE_PX.0, FIGURE_SIZE_PX.1 * 3 / 2),
        ..TimeSeriesFigure::default()
    })
}
