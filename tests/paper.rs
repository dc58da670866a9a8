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
    &runs().iter().find(|(r, _)| r.controller == kind).unwrap().1
}

fn gust_max(s: &Summary) -> f64 {
    s.tracking
        .gusts
        .iter()
        .map(|g| g.max_error_m.expect("the approach flies through every gust"))
        .fold(0.0, f64::max)
}

#[test]
fn smc_dob_lands_on_target_through_both_gusts() {
    let s = summary(ControllerKind::SmcDob);
    assert_eq!(s.outcome, Outcome::Landed, "{s:#?}");
    let td = s.touchdown.as_ref().unwrap();
    assert!(
        td.position_error_m <= 0.3,
        "touchdown error {} m",
        td.position_error_m
    );
    assert!(
        td.sink_rate_mps.abs() <= 1.0,
        "sink rate {} m/s",
        td.sink_rate_mps
    );
    assert!(
        td.sink_rate_mps > 0.0,
        "the gear must be moving down onto the deck: {}",
        td.sink_rate_mps
    );
    assert!(
        s.tracking.max_error_m <= 0.5,
        "max tracking error {} m",
        s.tracking.max_error_m
    );
    assert_eq!(s.tracking.gusts.len(), 2);
    assert!(td.on_deck_at_end);
    // touchdown near the nominal time: the reference meets the deck at t = 52 s
    assert!(
        (td.time_s - s.nominal_touchdown_s).abs() < 0.5,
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
    // the gusts change the drag by about 100 N within a second; the observer (L = 20 /s) stays within a few newtons
    assert!(o.rms_error_n < 5.0, "{o:?}");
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
    assert_eq!(run.controller, ControllerKind::SmcDob);
    assert_eq!(
        output::trajectory_csv(&a.samples),
        output::trajectory_csv(&run.samples)
    );
    assert_eq!(
        output::summary_json(&metrics::summarize(&a, 1)),
        output::summary_json(summary)
    );
}

/// The paper preset steps rapier at 500 Hz. A step-size study: flown at 500 Hz, 1 kHz and 2 kHz (the controller at
/// 500 Hz throughout), every controller lands with the same touchdown figures to a fraction of a millimetre and the
/// same tracking errors to 1 %, so the figures are those of the continuous model, not of the step.
#[test]
fn physics_rate_is_converged() {
    let base = Scenario::paper();
    assert_eq!(base.simulation.physics_rate_hz, 500.0);
    for &kind in &[ControllerKind::SmcDob, ControllerKind::Smc] {
        let at = |hz: f64| {
            let mut s = base.clone();
            s.simulation.physics_rate_hz = hz;
            let run = sim::run(&s, kind).unwrap();
            metrics::summarize(&run, s.simulation.seed)
        };
        let reference = at(2000.0);
        let r_td = reference.touchdown.as_ref().unwrap();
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
            let rel = (s.tracking.max_error_m - reference.tracking.max_error_m).abs()
                / reference.tracking.max_error_m;
            assert!(
                rel < 0.01,
                "{kind} at {hz} Hz: max tracking error {rel} relative to 2 kHz"
            );
        }
    }
}
