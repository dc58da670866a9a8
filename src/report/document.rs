//! The report's document: its blocks (headings, paragraphs, lists, tables, figures) from the scenario and the runs,
//! the summary table, and the blocks as markdown (`report.md`).

use super::{ControllerRun, FIGURE_FILES, UubCheck, deck, figures, navigation, uub_blocks};
use crate::metrics::Summary;
use crate::scenario::Scenario;
use std::fmt::Write as _;

/// A block of the report, rendered both as markdown and as HTML.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of a level (1 to 3).
    Heading(u8, String),
    /// A paragraph (backticks mark code).
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table: header and rows; `id` names it for readers (a comment in markdown, an id in HTML).
    Table {
        /// The table's name.
        id: String,
        /// Column headers.
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
    },
    /// A figure: its PNG's file name and a caption.
    Figure(String, String),
}

/// The summary table's columns.
pub fn summary_header(gust_names: &[String]) -> Vec<String> {
    let mut h: Vec<String> = [
        "controller",
        "outcome",
        "touchdown t (s)",
        "touchdown error (m)",
        "sink rate (m/s)",
        "rel. speed (m/s)",
        "RMS error (m)",
        "max error (m)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for g in gust_names {
        h.push(format!("RMS error {g} (m)"));
        h.push(format!("max error {g} (m)"));
    }
    h.push("observer RMS error (N)".into());
    h.push("max force (N)".into());
    h.push("saturated (%)".into());
    h
}

/// One summary's row of the summary table (the same formatting the tests read back).
pub fn summary_row(s: &Summary) -> Vec<String> {
    let f = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |v| format!("{v:.d$}"));
    let td = s.touchdown.as_ref();
    let mut row = vec![
        s.controller.clone(),
        s.outcome.name().to_string(),
        f(td.map(|t| t.time_s), 2),
        f(td.map(|t| t.position_error_m), 3),
        f(td.map(|t| t.sink_rate_mps), 3),
        f(td.map(|t| t.relative_speed_mps), 3),
        format!("{:.3}", s.tracking.rms_error_m),
        format!("{:.3}", s.tracking.max_error_m),
    ];
    for g in &s.tracking.gusts {
        row.push(f(g.rms_error_m, 3));
        row.push(f(g.max_error_m, 3));
    }
    row.push(f(s.observer.as_ref().map(|o| o.rms_error_n), 2));
    row.push(format!("{:.1}", s.control.max_force_n));
    row.push(format!("{:.1}", 100.0 * s.control.saturated_fraction));
    row
}

fn fmt_vec(v: [f64; 3], d: usize) -> String {
    format!("[{:.d$}, {:.d$}, {:.d$}]", v[0], v[1], v[2])
}

/// The report's blocks: scenario, summary table, UUB check, figures (`figures_ext`: the figures' file extension,
/// `png` or `svg`, named in the opening paragraph).
pub fn report_blocks(
    scenario: &Scenario,
    runs: &[ControllerRun],
    uub: &[UubCheck],
    figures_ext: &str,
) -> Vec<Block> {
    let mut b = Vec::new();
    let names: Vec<&str> = runs.iter().map(|r| r.run.controller.as_str()).collect();
    b.push(Block::Heading(
        1,
        format!("shipland report: scenario `{}`", scenario.name),
    ));
    b.push(Block::Para(format!(
        "Written by `shipland report` from its own runs of the scenario with {} (seed {}). Every number below is \
         measured from those runs; the figures are the {}s next to this file.",
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", "),
        scenario.simulation.seed,
        figures_ext.to_uppercase()
    )));

    b.push(Block::Heading(2, "Scenario".into()));
    let a = &scenario.approach;
    let sh = &scenario.ship;
    let mo = &sh.motion;
    let amp_m = |v: &[crate::scenario::SinusoidM]| {
        v.iter()
            .map(|s| format!("{:.2} m / {:.1} s", s.amplitude_m, s.period_s))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    let amp_d = |v: &[crate::scenario::SinusoidDeg]| {
        v.iter()
            .map(|s| format!("{:.1}° / {:.1} s", s.amplitude_deg, s.period_s))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    let c = &scenario.controller;
    let u = &scenario.uav;
    let vehicle = match (&u.multirotor, u.actuator_time_constant_s) {
        (Some(m), _) => format!(
            "multirotor of {} rotors, top thrust {:.0} N, motor lag {:.3} s, tilt limit {:.0}°",
            m.rotors.len(),
            m.max_thrust_n(),
            m.motor_time_constant_s,
            m.max_tilt_deg
        ),
        (None, Some(tau)) => format!(
            "maximum control force {:.0} N, actuator lag {:.3} s",
            u.force_limit_n(),
            tau
        ),
        (None, None) => format!("maximum control force {:.0} N", u.force_limit_n()),
    };
    b.push(Block::List(vec![
        format!(
            "UAV: {:.0} kg, {vehicle}; physics {:.0} Hz, control {:.0} Hz, log {:.0} Hz.",
            u.mass_kg,
            scenario.simulation.physics_rate_hz,
            scenario.simulation.control_rate_hz,
            scenario.simulation.log_rate_hz
        ),
        format!(
            "Approach: from {} m (world frame, z up, x along the ship's course), glide slope {:.0} s, ITP \
             deceleration {:.0} s to a hover {:.1} m over the target, descent {:.0} s meeting the deck at {:.2} m/s; \
             nominal touchdown at t = {:.1} s.",
            fmt_vec(a.start_m, 0),
            a.glide_duration_s,
            a.decel_duration_s,
            a.hover_height_m,
            a.descent_duration_s,
            a.touchdown_sink_rate_mps,
            scenario.nominal_touchdown_s()
        ),
        format!(
            "Ship: {:.0} m at {:.1} m/s, flight deck {:.0} m × {:.0} m, target {:.0} m from the stern; heave {}, \
             pitch {}, roll {}.",
            sh.length_m,
            sh.speed_mps,
            sh.deck_length_m,
            sh.beam_m,
            sh.target_from_stern_m[0],
            amp_m(&mo.heave),
            amp_d(&mo.pitch),
            amp_d(&mo.roll)
        ),
        format!(
            "Wind: steady {} m/s{}.",
            fmt_vec(scenario.wind.steady_mps, 1),
            scenario
                .wind
                .gusts
                .iter()
                .map(|g| format!(
                    "; {} (1-cosine) at t = {:.1} s, peak {} m/s, rise {:.1} s, hold {:.1} s, decay {:.1} s",
                    g.name,
                    g.start_s,
                    fmt_vec(g.peak_mps, 1),
                    g.rise_s,
                    g.hold_s,
                    g.decay_s
                ))
                .collect::<String>()
        ),
        format!(
            "Controller gains: K_p = {} 1/s, K_d = {} 1/s, observer bandwidth L = {:.1} 1/s; PID k_p {} , k_v {}, \
             k_i {}.",
            fmt_vec(c.kp.to_array(), 2),
            fmt_vec(c.kd.to_array(), 2),
            c.observer_gain,
            fmt_vec(c.pid.kp_pos.to_array(), 2),
            fmt_vec(c.pid.kp_vel.to_array(), 2),
            fmt_vec(c.pid.ki_vel.to_array(), 2)
        ),
    ]));

    b.push(Block::Heading(2, "Summary".into()));
    let gust_names: Vec<String> = runs
        .first()
        .map(|r| {
            r.summary
                .tracking
                .gusts
                .iter()
                .map(|g| g.name.clone())
                .collect()
        })
        .unwrap_or_default();
    b.push(Block::Table {
        id: "summary".into(),
        header: summary_header(&gust_names),
        rows: runs.iter().map(|r| summary_row(&r.summary)).collect(),
    });
    let mut notes = String::from(
        "Tracking error is ‖p − p_d‖ of the centre of mass over the approach, until first contact; a gust's window \
         runs from its onset to 2 s after its decay, or to the next gust's onset if that comes first. Touchdown error is the gear centre's distance from the target in \
         the deck plane; sink rate and relative speed are the gear's relative to the deck just before contact.",
    );
    let by = |name: &str| runs.iter().find(|r| r.run.controller == name);
    if let (Some(d), Some(s)) = (by("smc-dob"), by("smc")) {
        let (dm, sm) = (
            d.summary.tracking.max_error_m,
            s.summary.tracking.max_error_m,
        );
        if dm > 0.0 {
            let _ = write!(
                notes,
                " With the observer the largest tracking error is {dm:.3} m; without it (`smc`) {sm:.3} m, {:.0} \
                 times more.",
                sm / dm
            );
        }
    }
    b.push(Block::Para(notes));

    b.push(Block::Heading(
        2,
        "Ultimate bound of the sliding surface".into(),
    ));
    b.extend(uub_blocks(uub));
    b.push(Block::Heading(2, "Figures".into()));
    let captions = [
        "The 3D path: nominal (grey dashed) and flown paths, the start point and the deck target (red star) at \
         touchdown. Right: the ITP (deceleration and descent) in the ship's mean frame, with the flight deck.",
        "Position error per axis and its norm against time; the gusts' windows are shaded.",
        "The true wind (drag) force against the observer's estimate per axis, and the estimation error ‖F_d − F̂_d‖.",
        "Velocity error e_v = v − v_d per axis and its norm.",
        "‖s‖ against the ultimate bound δ_d/(m λ_min(K_d)) per window (dashed) and the comparison envelope, for \
         smc-dob and smc; the estimation error with δ_d.",
        "The last seconds: gear height above the deck, the deck's heave, the gear's sink rate relative to the deck, \
         and the touchdown points on a top view of the flight deck.",
        "Commanded and applied control force per axis and its norm, with the saturation limit.",
    ];
    for (f, c) in FIGURE_FILES.iter().zip(captions) {
        b.push(Block::Figure(f.to_string(), c.to_string()));
    }
    if scenario.uav.multirotor.is_some() {
        b.push(Block::Figure(
            figures::VEHICLE_FIGURE.to_string(),
            "The multirotor: roll and pitch flown against the attitude loop's desired ones, the thrust axis's tilt \
             against its limit, the rotor speeds against ω_min and ω_max, and the gear load (sum of the feet's normal \
             forces) through touchdown."
                .to_string(),
        ));
    }
    if deck::deck(scenario, runs).is_some() {
        b.push(Block::Figure(
            deck::DECK_FIGURE.to_string(),
            "The landing decision: the deck's true motion at the landing spot (vertical velocity and height) and its \
             roll and pitch against the deck limits (dashed), from the hover to the end of the run; shaded, the \
             quiescent windows the predictor forecast and a descent was started for; marked, the hold, each go and \
             wave-off, and the touchdown."
                .to_string(),
        ));
    }
    if navigation::navigation(runs).is_some() {
        b.push(Block::Figure(
            navigation::NAVIGATION_FIGURE.to_string(),
            "What the flight computer believed: the position estimate's error x̂ − x per axis inside the filter's own \
             ±3σ, and the NEES of position, velocity and attitude against the two-sided 95 % bounds of χ²(9)."
                .to_string(),
        ));
        if scenario.navigation.kind != crate::nav::NavigationKind::Ideal {
            b.push(Block::Figure(
                navigation::TRADEOFF_FIGURE.to_string(),
                "The observer gain's trade-off on these sensors: smc-dob flown at L = 5, 10, 20, 40 and 80 1/s; the \
                 true tracking error over the approach against the force command's jitter between logged samples."
                    .to_string(),
            ));
        }
    }
    b
}

/// The blocks as markdown.
pub fn to_markdown(blocks: &[Block]) -> String {
    let mut out = String::new();
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let _ = writeln!(out, "{} {t}\n", "#".repeat(*l as usize));
            }
            Block::Para(t) => {
                let _ = writeln!(out, "{t}\n");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(out, "- {i}");
                }
                out.push('\n');
            }
            Block::Table { id, header, rows } => {
                let _ = writeln!(out, "<!-- table: {id} -->");
                let _ = writeln!(out, "| {} |", header.join(" | "));
                let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
                for r in rows {
                    let _ = writeln!(out, "| {} |", r.join(" | "));
                }
                out.push('\n');
            }
            Block::Figure(file, caption) => {
                let _ = writeln!(out, "![{file}]({file})\n\n*{caption}*\n");
            }
        }
    }
    out
}
