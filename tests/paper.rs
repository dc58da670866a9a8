//! The paper's scenario flown end to end in the rapier world: the acceptance figures, the comparison with and
//! without compensation, the deck's velocity at contact, and bitwise determinism.

use shipland::metrics::{self, Summary};
use shipland::output;
use shipland::scenario::{ControllerKind, Scenario};
use shipland::sim::{self, Outcome, Run};
use std::sync::OnceLock;

fn runs() -> &'static Vec<(Run, Summary)> {
    static RUNS: OnceLock<Vec<(Run, Summary)>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let s = Scenario::paper();
        ControllerKind::ALL
            .iter()
            .map(|&k| {
                let run = sim::run(&s, k).unwrap();
                let summary = metrics::summarize(&run, s.simulation.seed);
                (run, summary)
            })
            .collect()
    })
}

fn summary(kind: ControllerKind) -> &'static Summary {
    &runs()
        .iter()
        .find(|(r, _)| r.controller == kind.name())
        .unwrap()
        .1
}

fn gust_max(s: &Summary) -> f64 {
    s.tracking
        .gusts
        .iter()
        .map(|g| {
            g.max_error_m
                .expect("the approach flies through every gust")
        })
        .fold(0.0, f64::max)
}

#[test]
fn smc_dob_lands_on_target_through_both_gusts() {
    let s = summary(ControllerKind::SmcDob);
    assert_eq!(s.outcome, Outcome::Landed, "{s:#?}");
    let td = s.touchdown.as_ref().unwrap();
    // With the disturbance cancelled the gear meets the deck where the reference does, to the observer's residual
    // (about 1 mm): 5 mm is a tenth of a gear foot's radius, and an error in the target's frame or in the
    // deck-following reference (centimetres) would break it.
    assert!(
        td.position_error_m <= 5e-3,
        "touchdown error {} m",
        td.position_error_m
    );
    // The reference meets the deck at approach.touchdown_sink_rate_mps relative to it; what the tracking error's
    // rate adds at touchdown is a few cm/s.
    let design = Scenario::paper().approach.touchdown_sink_rate_mps;
    assert!(
        (td.sink_rate_mps - design).abs() <= 0.05,
        "sink rate {} m/s against the reference's {design} m/s",
        td.sink_rate_mps
    );
    // The observer leaves at most about 20 N unmatched in Gust 2; the loop's static gain from force to position
    // error is 1/(m K_p K_d) = 1/192 m/N, so ~0.1 m is the worst a slow observer could give; measured 0.044 m.
    assert!(
        s.tracking.max_error_m <= 0.06,
        "max tracking error {} m",
        s.tracking.max_error_m
    );
    assert_eq!(s.tracking.gusts.len(), 2);
    assert!(td.on_deck_at_end);
    // The gear meets the deck when the reference does: at 0.5 m/s sink, 50 ms is 2.5 cm of height error.
    assert!(
        (td.time_s - s.nominal_touchdown_s).abs() < 0.05,
        "{}",
        td.time_s
    );
}

#[test]
fn without_compensation_gust_errors_are_at_least_five_times_larger() {
    let dob = gust_max(summary(ControllerKind::SmcDob));
    let smc = gust_max(summary(ControllerKind::Smc));
    let pid = gust_max(summary(ControllerKind::Pid));
    assert!(smc >= 5.0 * dob, "smc {smc} m vs smc-dob {dob} m");
    // the PID's integral rejects the steady drag, so it does better than smc but not as well as the observer
    assert!(
        pid > dob && pid < smc,
        "pid {pid} m, smc-dob {dob} m, smc {smc} m"
    );
    assert!(summary(ControllerKind::Smc).observer.is_none());
}

#[test]
fn observer_tracks_the_true_wind_force() {
    let s = summary(ControllerKind::SmcDob);
    let o = s.observer.as_ref().unwrap();
    // The gusts ramp the drag by up to about 150 N/s; the observer (L = 20 /s) lags a ramp ḋ by ḋ/L, about 7.5 N,
    // and the propulsion's 40 ms lag adds about as much: the worst error stays under 20 N, and over the whole
    // approach (mostly steady drag, which it cancels exactly) the RMS under 4 N.
    assert!(o.rms_error_n < 4.0, "{o:?}");
    assert!(o.max_error_n < 20.0, "{o:?}");
}

#[test]
fn rapier_reports_the_contact_and_sees_the_decks_kinematic_velocity() {
    for (run, _) in runs() {
        let td = run.touchdown.unwrap();
        assert!(
            td.contact_event,
            "{}: no rapier collision event",
            run.controller
        );
        // rapier's velocity of the kinematic body is the pose change over one step: it matches the analytic
        // velocity to a·dt/2 with deck accelerations below 1 m/s² and dt = 2 ms
        let d = (td.deck_velocity_rapier_mps - td.deck_velocity_analytic_mps).length();
        assert!(d < 1e-3, "{}: {d} m/s", run.controller);
        assert!(
            td.deck_velocity_analytic_mps.x > 7.0,
            "the deck moves at the ship's speed"
        );
    }
}

#[test]
fn same_scenario_gives_identical_bytes() {
    let s = Scenario::paper();
    let a = sim::run(&s, ControllerKind::SmcDob).unwrap();
    let (run, summary) = &runs()[0];
    assert_eq!(run.controller, ControllerKind::SmcDob.name());
    assert_eq!(
        output::trajectory_csv(&a.samples, &a.telemetry),
        output::trajectory_csv(&run.samples, &run.telemetry)
    );
    assert_eq!(
        output::summary_json(&metrics::summarize(&a, 1)),
        output::summary_json(summary)
    );
}

/// The paper preset steps rapier at 500 Hz. A step-size study: flown at 500 Hz, 1 kHz and 2 kHz (the controller at
/// 500 Hz throughout), every controller lands with the same touchdown figures to a fraction of a millimetre and the
/// same maximum tracking errors to 1 %. The RMS of smc and pid agrees to 1 % too; smc-dob's RMS is only 1 cm, and
/// rapier's symplectic Euler biases the velocity by a·dt/2 during the deceleration: 0.4 mm of it at 500 Hz (3.6 %).
/// That bias is first order in the step, which the study checks: from 500 Hz to 1 kHz it falls to a third of its
/// size against 2 kHz (BENCHMARKS.md has the figures up to 4 kHz).
#[test]
fn physics_rate_is_converged() {
    let base = Scenario::paper();
    assert_eq!(base.simulation.physics_rate_hz, 500.0);
    for kind in ControllerKind::ALL {
        let at = |hz: f64| {
            let mut s = base.clone();
            s.simulation.physics_rate_hz = hz;
            let run = sim::run(&s, kind).unwrap();
            metrics::summarize(&run, s.simulation.seed)
        };
        let reference = at(2000.0);
        let r_td = reference.touchdown.as_ref().unwrap();
        let mut rms_diff = Vec::new();
        for hz in [500.0, 1000.0] {
            let s = at(hz);
            assert_eq!(s.outcome, reference.outcome, "{kind} at {hz} Hz");
            let td = s.touchdown.as_ref().unwrap();
            let d_pos_m = ((td.longitudinal_error_m - r_td.longitudinal_error_m).powi(2)
                + (td.lateral_error_m - r_td.lateral_error_m).powi(2))
            .sqrt();
            assert!(
                d_pos_m < 5e-4,
                "{kind} at {hz} Hz: touchdown point {d_pos_m} m from 2 kHz"
            );
            let d_sink = (td.sink_rate_mps - r_td.sink_rate_mps).abs();
            assert!(
                d_sink < 2e-3,
                "{kind} at {hz} Hz: sink rate {d_sink} m/s from 2 kHz"
            );
            let rel = |a: f64, b: f64| (a - b).abs() / b;
            let max_rel = rel(s.tracking.max_error_m, reference.tracking.max_error_m);
            assert!(
                max_rel < 0.01,
                "{kind} at {hz} Hz: max tracking error {max_rel} relative to 2 kHz"
            );
            let rms_rel = rel(s.tracking.rms_error_m, reference.tracking.rms_error_m);
            let bound = if kind == ControllerKind::SmcDob {
                0.05
            } else {
                0.01
            };
            assert!(
                rms_rel < bound,
                "{kind} at {hz} Hz: RMS tracking error {rms_rel} relative to 2 kHz"
            );
            rms_diff.push(reference.tracking.rms_error_m - s.tracking.rms_error_m);
        }
        if kind == ControllerKind::SmcDob {
            // an error ∝ dt gives (1/1000 − 1/2000) / (1/500 − 1/2000) = 1/3
            let ratio = rms_diff[1] / rms_diff[0];
            assert!(
                (0.2..0.5).contains(&ratio),
                "smc-dob's RMS bias is not first order in the step: 1 kHz/500 Hz = {ratio}"
            );
        }
    }
}

/// Regression: Gust 1's window ran to 21 s, inside Gust 2 (from 20 s), so every "max error Gust 1" was Gust 2's,
/// found at 21.00 s. A gust's window ends 2 s after its decay or at the next onset, whichever is first.
#[test]
fn gust_windows_are_disjoint_and_their_figures_are_the_logs() {
    for (run, s) in runs() {
        let g = &s.tracking.gusts;
        assert_eq!(
            (g[0].start_s, g[0].end_s),
            (15.0, 20.0),
            "{}",
            run.controller
        );
        // Gust 2: onset 20 s, rise 1 + hold 0.5 + decay 1 s, then metrics::GUST_SETTLE_S
        assert_eq!(
            (g[1].start_s, g[1].end_s),
            (20.0, 24.5),
            "{}",
            run.controller
        );
        let approach = metrics::approach_samples(run);
        for w in g {
            let max = approach
                .iter()
                .filter(|x| x.t_s >= w.start_s && x.t_s <= w.end_s)
                .map(|x| x.error_m.length())
                .fold(0.0, f64::max);
            assert_eq!(w.max_error_m, Some(max), "{} {}", run.controller, w.name);
        }
    }
}

#[test]
fn a_gust_after_the_touchdown_has_no_figures() {
    let mut s = Scenario::paper();
    s.wind.gusts[1].start_s = 60.0;
    let run = sim::run(&s, ControllerKind::SmcDob).unwrap();
    let sum = metrics::summarize(&run, 1);
    assert_eq!(sum.tracking.gusts[1].max_error_m, None);
    assert_eq!(sum.tracking.gusts[1].rms_error_m, None);
    assert!(output::summary_json(&sum).contains("\"max_error_m\": null"));
}

/// Regression: the start was trimmed for the weight alone, so the approach's drag (about 60 N at 34 m/s) hit an
/// untrimmed vehicle and smc-dob's headline maximum error (0.043 m at t = 0.46 s) was that start-up transient. Trimmed
/// for the drag too, with the observer's estimate and the PID's integral starting at it, the first 5 s (before any
/// gust) hold the reference to within 1 mm, a fortieth of the gust figures.
#[test]
fn the_trimmed_start_has_no_transient() {
    for kind in [ControllerKind::SmcDob, ControllerKind::Pid] {
        let run = &runs()
            .iter()
            .find(|(r, _)| r.controller == kind.name())
            .unwrap()
            .0;
        let start = run
            .samples
            .iter()
            .filter(|x| x.t_s < 5.0)
            .map(|x| x.error_m.length())
            .fold(0.0, f64::max);
        assert!(start < 1e-3, "{kind}: {start} m in the first 5 s");
    }
}
