//! The check of the paper's uniformly-ultimately-bounded claim: each sliding-mode run's ‖s‖ against the envelope of
//! the Lyapunov inequality over the approach and each gust window, and the report's section on it.

use super::{Block, ControllerRun};
use crate::metrics;
use crate::scenario::Scenario;
use crate::sim::Sample;
use glam::DVec3;
use std::fmt::Write as _;

/// The start of the UUB check's approach window. The observer starts trimmed (its estimate at the drag of t = 0), so
/// nothing converges here any more; the window keeps its start so that the figures stay comparable with earlier
/// reports.
pub const OBSERVER_CONVERGENCE_S: f64 = 0.5;

/// One mismatch's ultimate bound over a window, and whether ‖s‖ stays under its envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundCheck {
    /// δ: the largest mismatch force in the window.
    pub delta_n: f64,
    /// The ultimate bound δ / (m λ_min(K_d)).
    pub bound_mps: f64,
    /// The largest ‖s‖ − envelope(t) in the window (≤ 0 when the inequality holds at every sample).
    pub worst_excess_mps: f64,
    /// The largest ‖s(t)‖ / envelope(t) after the window's first sample (≤ 1 when the inequality holds).
    pub peak_envelope_use: f64,
    /// Whether ‖s(t)‖ ≤ envelope(t) at every sample of the window.
    pub holds: bool,
}

/// The ultimate-bound check over one time window.
#[derive(Debug, Clone, PartialEq)]
pub struct UubWindow {
    /// `approach` or the gust's name.
    pub name: String,
    /// Start of the window.
    pub start_s: f64,
    /// End of the window.
    pub end_s: f64,
    /// ‖s‖ at the window's start.
    pub s_start_mps: f64,
    /// The largest ‖s‖ in the window.
    pub max_s_mps: f64,
    /// With δ_d = sup ‖F_d − F̂_d‖, the observer's estimation error alone (the paper's ideal actuator).
    pub estimation: BoundCheck,
    /// With δ = sup ‖F_d − F̂_d + F_applied − F_cmd‖: the whole mismatch the loop sees, the actuator's lag included.
    pub loop_mismatch: BoundCheck,
    /// sup ‖F_applied − F_cmd‖: what the actuator's lag and saturation alone add.
    pub actuator_mismatch_n: f64,
}

/// The check of the paper's uniformly-ultimately-bounded claim for one sliding-mode run.
///
/// With the applied force F_a in place of the command F_c, the law gives the closed loop
/// ṡ = −K_d s + Δ/m with Δ = F_d − F̂_d + (F_a − F_c); the paper's ideal actuator has F_a = F_c. With V = ½‖s‖²,
/// d‖s‖/dt ≤ −λ ‖s‖ + ‖Δ‖/m, λ = λ_min(K_d). Over a window [t₀, t₁] with δ = sup ‖Δ‖ the comparison lemma gives
/// the envelope ‖s(t)‖ ≤ ‖s(t₀)‖ e^{−λ(t−t₀)} + δ/(m λ) (1 − e^{−λ(t−t₀)}), which tends to the ultimate bound
/// δ/(m λ). The check evaluates it at every logged sample, over the whole approach (from
/// [`OBSERVER_CONVERGENCE_S`] to first contact) and over each gust window (onset to 2 s after its decay) with the
/// window's own δ, once with the estimation error alone and once with the whole mismatch. For `smc`, F̂_d = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct UubCheck {
    /// The controller.
    pub controller: String,
    /// m.
    pub mass_kg: f64,
    /// λ_min(K_d).
    pub lambda_min_kd_per_s: f64,
    /// The approach, then one window per gust.
    pub windows: Vec<UubWindow>,
    /// Whether the bound with the loop's whole mismatch holds in every window (the inequality the loop obeys).
    pub holds: bool,
    /// Whether the bound with the estimation error alone holds in every window.
    pub holds_with_estimation_error_only: bool,
}

/// A sample of a UUB window with the controller's sliding surface and disturbance estimate at it.
struct UubSample<'a> {
    s: &'a Sample,
    surface_mps: DVec3,
    estimate_n: DVec3,
}

fn bound_check(
    w: &[UubSample],
    lambda: f64,
    m: f64,
    mismatch: impl Fn(&UubSample) -> f64,
) -> BoundCheck {
    let delta = w.iter().map(&mismatch).fold(0.0, f64::max);
    let bound = delta / (m * lambda);
    let s0 = w.first().map_or(0.0, |x| x.surface_mps.length());
    let t0 = w.first().map_or(0.0, |x| x.s.t_s);
    let mut worst = f64::NEG_INFINITY;
    let mut use_max = 0.0f64;
    for x in w {
        let s = x.s;
        let decay = (-lambda * (s.t_s - t0)).exp();
        let env = s0 * decay + bound * (1.0 - decay);
        let n = x.surface_mps.length();
        worst = worst.max(n - env);
        if s.t_s > t0 && env > 0.0 {
            use_max = use_max.max(n / env);
        }
    }
    BoundCheck {
        delta_n: delta,
        bound_mps: bound,
        worst_excess_mps: worst,
        peak_envelope_use: use_max,
        holds: worst <= 0.0,
    }
}

/// The UUB check of a sliding-mode run: one whose controller logs the sliding surface
/// ([`crate::control::SLIDING_SURFACE_MPS`]); `None` for others and for `pid`, which logs there a surface-like signal of a
/// loop the paper's bound does not cover.
pub fn uub_check(scenario: &Scenario, cr: &ControllerRun) -> Option<UubCheck> {
    let surface = cr.run.sliding_surface_mps();
    if cr.run.controller == "pid" || !surface.present() {
        return None;
    }
    let dhat = cr.run.disturbance_estimate_n();
    let m = scenario.uav.mass_kg;
    let lambda = scenario
        .controller
        .kd
        .to_array()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let approach = metrics::approach_samples(&cr.run);
    let end = approach.last().map_or(0.0, |s| s.t_s);
    let mut spans = vec![("approach".to_string(), OBSERVER_CONVERGENCE_S, end)];
    for g in &cr.summary.tracking.gusts {
        spans.push((g.name.clone(), g.start_s, g.end_s.min(end)));
    }
    let windows: Vec<UubWindow> = spans
        .into_iter()
        .filter(|(_, a, b)| b > a)
        .map(|(name, a, b)| {
            let w: Vec<UubSample> = approach
                .iter()
                .enumerate()
                .filter(|(_, s)| s.t_s >= a && s.t_s <= b)
                .map(|(i, s)| UubSample {
                    s,
                    surface_mps: surface.at(i),
                    estimate_n: dhat.at(i),
                })
                .collect();
            UubWindow {
                name,
                start_s: a,
                end_s: b,
                s_start_mps: w.first().map_or(0.0, |x| x.surface_mps.length()),
                max_s_mps: w.iter().map(|x| x.surface_mps.length()).fold(0.0, f64::max),
                estimation: bound_check(&w, lambda, m, |x| {
                    (x.s.disturbance_n - x.estimate_n).length()
                }),
                actuator_mismatch_n: w
                    .iter()
                    .map(|x| (x.s.force_applied_n - x.s.force_cmd_n).length())
                    .fold(0.0, f64::max),
                loop_mismatch: bound_check(&w, lambda, m, |x| {
                    (x.s.disturbance_n - x.estimate_n + x.s.force_applied_n - x.s.force_cmd_n)
                        .length()
                }),
            }
        })
        .collect();
    let nonempty = !windows.is_empty();
    Some(UubCheck {
        controller: cr.run.controller.clone(),
        mass_kg: m,
        lambda_min_kd_per_s: lambda,
        holds: nonempty && windows.iter().all(|w| w.loop_mismatch.holds),
        holds_with_estimation_error_only: nonempty && windows.iter().all(|w| w.estimation.holds),
        windows,
    })
}

impl UubCheck {
    /// Where the bound with the loop's whole mismatch fails, a phrase per window: its name and span, the largest
    /// ‖s‖ and the bound, and how far ‖s‖ rises above the comparison-lemma envelope (the ultimate bound can hold
    /// while the envelope, which starts from ‖s(t₀)‖, is exceeded early in a window). Empty when it holds.
    pub fn failures(&self) -> Vec<String> {
        self.windows
            .iter()
            .filter(|w| !w.loop_mismatch.holds)
            .map(|w| {
                let which = if w.max_s_mps <= w.loop_mismatch.bound_mps {
                    "the ultimate bound holds, the envelope from ‖s(t₀)‖ does not"
                } else {
                    "the ultimate bound too"
                };
                format!(
                    "in {} ({:.2}–{:.2} s) ‖s‖ rises {:.4} m/s above the envelope; max |s| {:.4} m/s against the bound \
                     {:.4} m/s: {which}",
                    w.name,
                    w.start_s,
                    w.end_s,
                    w.loop_mismatch.worst_excess_mps,
                    w.max_s_mps,
                    w.loop_mismatch.bound_mps
                )
            })
            .collect()
    }

    /// The verdict in words: `holds`, `does not hold`, or `not evaluated (no samples)` when the run has no sample in
    /// any window (nothing to check).
    pub fn verdict(&self) -> &'static str {
        if self.windows.is_empty() {
            "not evaluated (no samples)"
        } else if self.holds {
            "holds"
        } else {
            "does not hold"
        }
    }
}

/// The UUB section: the definition, a table of every window, and the verdict in words with the numbers.
pub fn uub_blocks(uub: &[UubCheck]) -> Vec<Block> {
    let mut b = vec![Block::Para(
        "The paper's law F_c = −F_g + m a_d − m K_p e_v − m K_d s − F̂_d, with the force F_a the propulsion really \
         applies, gives the closed loop ṡ = −K_d s + Δ/m with Δ = (F_d − F̂_d) + (F_a − F_c). So d‖s‖/dt ≤ −λ‖s‖ + \
         ‖Δ‖/m with λ = λ_min(K_d): s is uniformly ultimately bounded by δ/(m λ), δ = sup ‖Δ‖. The paper's actuator \
         is ideal (F_a = F_c), so δ is the observer's estimation error δ_d = sup ‖F_d − F̂_d‖; here the propulsion \
         has a first-order lag, which adds F_a − F_c. The check measures both δ in each window (the approach from \
         t = 0.5 s to first contact; and each gust's window, onset to 2 s after its decay or to the next gust's \
         onset, with its own δ) and tests ‖s(t)‖ ≤ ‖s(t₀)‖e^{−λ(t−t₀)} + δ/(mλ)(1 − \
         e^{−λ(t−t₀)}) at every logged sample (the comparison-lemma envelope, which tends to the ultimate bound). s \
         is the controller's surface at its last update (500 Hz). For `smc`, F̂_d = 0: δ_d is the largest drag force."
            .into(),
    )];
    let mut rows = Vec::new();
    for u in uub {
        for w in &u.windows {
            let (e, l) = (&w.estimation, &w.loop_mismatch);
            let yn = |h: bool| if h { "yes" } else { "no" }.to_string();
            rows.push(vec![
                u.controller.clone(),
                w.name.clone(),
                format!("{:.2}–{:.2}", w.start_s, w.end_s),
                format!("{:.4}", w.max_s_mps),
                format!("{:.2}", e.delta_n),
                format!("{:.4}", e.bound_mps),
                yn(e.holds),
                format!("{:.2}", l.delta_n),
                format!("{:.4}", l.bound_mps),
                format!("{:.0}", 100.0 * l.peak_envelope_use),
                yn(l.holds),
            ]);
        }
    }
    b.push(Block::Table {
        id: "uub".into(),
        header: [
            "controller",
            "window",
            "t (s)",
            "max ‖s‖ (m/s)",
            "δ_d = sup‖F_d − F̂_d‖ (N)",
            "δ_d/(m λ) (m/s)",
            "holds with δ_d",
            "δ = sup‖Δ‖ with lag (N)",
            "δ/(m λ) (m/s)",
            "peak ‖s‖/envelope (%)",
            "holds with δ",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    });
    if let Some(u) = uub.first() {
        let g: Vec<&UubWindow> = u.windows.iter().filter(|w| w.name != "approach").collect();
        for pair in g.windows(2) {
            if pair[0].end_s > pair[1].start_s {
                b.push(Block::Para(format!(
                    "{}'s window ({:.2}–{:.2} s) runs into {}'s onset at {:.2} s, so its figures include the start \
                     of {}.",
                    pair[0].name,
                    pair[0].start_s,
                    pair[0].end_s,
                    pair[1].name,
                    pair[1].start_s,
                    pair[1].name
                )));
            }
        }
    }
    for u in uub {
        let mut t = format!(
            "`{}` (m = {:.1} kg, λ_min(K_d) = {:.2} 1/s): ",
            u.controller, u.mass_kg, u.lambda_min_kd_per_s
        );
        if let Some(a) = u.windows.iter().find(|w| w.name == "approach") {
            let _ = write!(
                t,
                "over the approach the largest ‖s‖ is {:.4} m/s; the loop's whole mismatch δ = {:.2} N gives the \
                 ultimate bound {:.4} m/s ({:.0} % used), and the observer's estimation error alone δ_d = {:.2} N \
                 gives {:.4} m/s ({:.0} % used). ",
                a.max_s_mps,
                a.loop_mismatch.delta_n,
                a.loop_mismatch.bound_mps,
                100.0 * a.max_s_mps / a.loop_mismatch.bound_mps.max(1e-12),
                a.estimation.delta_n,
                a.estimation.bound_mps,
                100.0 * a.max_s_mps / a.estimation.bound_mps.max(1e-12)
            );
        }
        if u.windows.is_empty() {
            t.push_str(
                "the UUB inequality is **not evaluated (no samples)**: the run has no logged sample in the approach \
                 or a gust window.",
            );
            b.push(Block::Para(t));
            continue;
        }
        let _ = write!(
            t,
            "The UUB inequality with δ **{}** at every sample of every window",
            u.verdict()
        );
        let fails = u.failures();
        if !fails.is_empty() {
            let _ = write!(t, " ({})", fails.join("; "));
        }
        if u.holds_with_estimation_error_only {
            t.push_str(", and so does the one with δ_d alone.");
        } else {
            let over: Vec<String> = u
                .windows
                .iter()
                .filter(|w| !w.estimation.holds)
                .map(|w| {
                    format!(
                        "{} ({:.0} % of δ_d/(mλ), where the actuator adds up to {:.1} N)",
                        if w.name == "approach" {
                            "the approach".to_string()
                        } else {
                            w.name.clone()
                        },
                        100.0 * w.max_s_mps / w.estimation.bound_mps.max(1e-12),
                        w.actuator_mismatch_n
                    )
                })
                .collect();
            let _ = write!(
                t,
                "; with δ_d alone it is exceeded in {}: the lag of the propulsion, sup ‖F_a − F_c‖, is left out \
                 of the paper's ideal-actuator bound.",
                over.join(", ")
            );
        }
        b.push(Block::Para(t));
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::to_markdown;

    /// Regression: a run with no samples in any window was reported as "UUB does not hold".
    #[test]
    fn uub_without_samples_is_not_evaluated() {
        let u = UubCheck {
            controller: "smc".into(),
            mass_kg: 40.0,
            lambda_min_kd_per_s: 4.0,
            windows: Vec::new(),
            holds: false,
            holds_with_estimation_error_only: false,
        };
        assert_eq!(u.verdict(), "not evaluated (no samples)");
        let md = to_markdown(&uub_blocks(&[u]));
        assert!(md.contains("not evaluated (no samples)"), "{md}");
        assert!(!md.contains("does not hold"), "{md}");
    }

    /// Regression: `report --preset paper-rtk` said "UUB smc-dob: does not hold" beside an approach whose largest ‖s‖
    /// is under the bound: the envelope from ‖s(t₀)‖ was exceeded, not the ultimate bound. The verdict says which.
    #[test]
    fn a_failed_bound_names_its_window_and_which_part_fails() {
        let check = |worst_excess_mps: f64, holds: bool| BoundCheck {
            delta_n: 20.0,
            bound_mps: 0.3248,
            worst_excess_mps,
            peak_envelope_use: 1.0 + worst_excess_mps,
            holds,
        };
        let window = |name: &str, max_s_mps: f64, excess: f64| UubWindow {
            name: name.into(),
            start_s: 0.5,
            end_s: 51.75,
            s_start_mps: 0.0,
            max_s_mps,
            estimation: check(0.0, true),
            loop_mismatch: check(excess, excess <= 0.0),
            actuator_mismatch_n: 1.0,
        };
        let u = UubCheck {
            controller: "smc-dob".into(),
            mass_kg: 40.0,
            lambda_min_kd_per_s: 4.0,
            windows: vec![
                window("approach", 0.2172, 0.0106),
                window("Gust 1", 0.1, -0.01),
            ],
            holds: false,
            holds_with_estimation_error_only: true,
        };
        let f = u.failures();
        assert_eq!(f.len(), 1, "only the approach fails: {f:?}");
        assert!(
            f[0].starts_with("in approach (0.50–51.75 s) ‖s‖ rises 0.0106 m/s above the envelope"),
            "{}",
            f[0]
        );
        assert!(
            f[0].ends_with("the ultimate bound holds, the envelope from ‖s(t₀)‖ does not"),
            "{}",
            f[0]
        );
        let md = to_markdown(&uub_blocks(std::slice::from_ref(&u)));
        assert!(
            md.contains("**does not hold** at every sample of every window (in approach"),
            "{md}"
        );
        // above the bound itself, it says so
        let mut over = u.clone();
        over.windows[0].max_s_mps = 0.4;
        assert!(over.failures()[0].ends_with("the ultimate bound too"));
    }
}
