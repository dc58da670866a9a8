//! The landing decision's figure of a report (`landing_decision.kind = "quiescent"`, the `sea-state-6` preset): the
//! deck's true motion from the hover to the end of the run, against the deck limits, with what the designator did.
//!
//! - the landing spot's vertical velocity (the limited heave rate), its height (the heave the UAV follows), the deck
//!   roll and pitch, each with its limit (dashed) where it has one;
//! - shaded: each predicted quiescent window a descent was started for (go to go + descent + settling);
//! - markers: the scheduled descent (the hold begins there), each go, wave-off and the give-up, and the touchdown.
//!
//! The motion is the truth (the ship's exact jets at the spot), not the broadcast: the figure shows what the
//! decision was about. It is drawn for the main run (smc-dob where flown).

use super::ControllerRun;
use crate::deck::DecisionEventKind;
use crate::plot::{
    BLACK, BLUE, GREY, Marker, PURPLE, Panel, RED, Series, TimeSeriesFigure, Window,
};
use crate::scenario::Scenario;
use crate::ship::ShipMotion;

/// The file name of the landing decision's figure.
pub const DECK_FIGURE: &str = "deck.png";

/// The figure starts this long before the scheduled descent (the end of the deceleration, the hold's start).
pub const LEAD_S: f64 = 5.0;

/// Step of the deck's motion in the figure (a twentieth of the shortest encounter period of `sea-state-6`).
pub const STEP_S: f64 = 0.05;

/// The landing decision's figure of `runs`' main run, or `None` where it flew without a landing decision.
pub fn deck(scenario: &Scenario, runs: &[ControllerRun]) -> Option<TimeSeriesFigure> {
    let main = runs
        .iter()
        .find(|r| r.run.controller == "smc-dob")
        .or_else(|| runs.first())?;
    let run = &main.run;
    let record = run.decision.as_ref()?;
    let ship = ShipMotion::new(&scenario.ship, scenario.nominal_touchdown_s());
    let spot = ship.geometry.target_ship_m;
    let c = &scenario.landing_decision;
    let scheduled_s = scenario.approach.glide_duration_s + scenario.approach.decel_duration_s;
    let t0 = (scheduled_s - LEAD_S).max(0.0);
    let t1 = run.sim_time_s.max(t0 + 1.0);
    let n = ((t1 - t0) / STEP_S).ceil() as usize + 1;
    let mut zd = Vec::with_capacity(n);
    let mut z = Vec::with_capacity(n);
    let mut roll = Vec::with_capacity(n);
    let mut pitch = Vec::with_capacity(n);
    for i in 0..n {
        let t = (t0 + i as f64 * STEP_S).min(t1);
        let j = ship.point_jet(t, spot);
        let (_, p, r) = ship.hpr(t);
        zd.push((t, j.v.z));
        z.push((t, j.p.z));
        roll.push((t, r.v.to_degrees()));
        pitch.push((t, p.v.to_degrees()));
    }
    let limit = |label: &str, v: f64| {
        [
            Series::new(label, RED, vec![(t0, v), (t1, v)])
                .dashed()
                .width(1),
            Series::new("", RED, vec![(t0, -v), (t1, -v)])
                .dashed()
                .width(1),
        ]
    };
    let with_limit = |label: &str, color, points, lim: f64| {
        let mut s = vec![Series::new(label, color, points)];
        s.extend(limit("deck limit", lim));
        s
    };
    let panels = vec![
        Panel::new(
            "spot vertical velocity (m/s)",
            with_limit("ż at the spot", BLUE, zd, c.max_deck_heave_rate_mps),
        ),
        Panel::new(
            "spot height (m)",
            vec![Series::new("z at the spot", PURPLE, z)],
        ),
        Panel::new(
            "deck roll (°)",
            with_limit("roll", BLACK, roll, c.max_deck_roll_deg),
        ),
        Panel::new(
            "deck pitch (°)",
            with_limit("pitch", GREY, pitch, c.max_deck_pitch_deg),
        ),
    ];
    let windows = record
        .windows
        .iter()
        .enumerate()
        .map(|(i, &(a, b))| Window::new(format!("window {}", i + 1), a, b.min(t1)))
        .collect();
    let mut markers = vec![Marker {
        label: "hold".into(),
        t_s: scheduled_s,
    }];
    for e in &record.events {
        let label = match e.kind {
            DecisionEventKind::Go => "go",
            DecisionEventKind::WaveOff => "wave-off",
            DecisionEventKind::GiveUp => "waved off",
        };
        markers.push(Marker {
            label: label.into(),
            t_s: e.t_s,
        });
    }
    if let Some(td) = &run.touchdown {
        markers.push(Marker {
            label: "touchdown".into(),
            t_s: td.time_s,
        });
    }
    Some(TimeSeriesFigure {
        title: format!(
            "{}: the deck's motion and the landing decision ({}; waited {:.1} s, {} wave-off{}, {})",
            run.scenario_name,
            run.controller,
            record.wait_s,
            record.wave_offs,
            if record.wave_offs == 1 { "" } else { "s" },
            run.outcome.name()
        ),
        x_range: Some((t0, t1)),
        panels,
        windows,
        markers,
        event_labels_on_top_only: true,
        size_px: (1600, 1100),
        ..TimeSeriesFigure::default()
    })
}
