//! The ship's motion broadcast as the UAV receives it: samples of heave, roll, pitch and their rates at a fixed rate,
//! each with measurement noise, delivered a fixed latency after it was taken.
//!
//! This is a stand-in for the ship-broadcast sensor of the navigation work (`[sensors.ship]`): it samples
//! [`ShipMotion`] (the truth) at `rate_hz`, adds seeded Gaussian noise from its own stream
//! (`Rng::derive(seed, STREAM_DECK_BROADCAST)`) and holds each sample back by `latency_s`. Everything downstream (the
//! predictor, the designator) sees only [`DeckSample`]s, so the sensor replaces this adapter in one place
//! ([`Broadcast`]).
//!
//! The UAV is taken to have listened to the broadcast for `warmup_s` before the scenario starts (the ship broadcasts
//! all the time; the motion model is defined for t < 0 as well), so the predictor has a fitted model when the
//! approach reaches the hover.

use crate::rng::Rng;
use crate::ship::ShipMotion;

/// The stream of the broadcast's measurement noise (`derive(simulation.seed, DECK_BROADCAST)`).
pub const STREAM_DECK_BROADCAST: u64 = 0x6465_636b; // "deck"

/// One broadcast sample, as received.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeckSample {
    /// When the ship measured it.
    pub t_s: f64,
    /// Heave of the ship's reference point (up positive).
    pub heave_m: f64,
    /// Roll (positive starboard down).
    pub roll_rad: f64,
    /// Pitch (positive bow down).
    pub pitch_rad: f64,
    /// Heave rate.
    pub heave_rate_mps: f64,
    /// Roll rate.
    pub roll_rate_radps: f64,
    /// Pitch rate.
    pub pitch_rate_radps: f64,
}

impl DeckSample {
    /// The six channels in the order of [`super::Channel::ALL`].
    pub fn channels(&self) -> [f64; 6] {
        [
            self.heave_m,
            self.roll_rad,
            self.pitch_rad,
            self.heave_rate_mps,
            self.roll_rate_radps,
            self.pitch_rate_radps,
        ]
    }

    /// The true (noise-free) sample of `ship` at `t_s`.
    pub fn truth(ship: &ShipMotion, t_s: f64) -> DeckSample {
        let (h, p, r) = ship.hpr(t_s);
        DeckSample {
            t_s,
            heave_m: h.v,
            roll_rad: r.v,
            pitch_rad: p.v,
            heave_rate_mps: h.d,
            roll_rate_radps: r.d,
            pitch_rate_radps: p.d,
        }
    }
}

/// The broadcast's rate, noise and latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BroadcastSettings {
    /// Samples a second.
    pub rate_hz: f64,
    /// From measurement to reception.
    pub latency_s: f64,
    /// Standard deviation of the heave's noise.
    pub heave_noise_m: f64,
    /// Standard deviation of roll's and pitch's noise.
    pub angle_noise_rad: f64,
    /// Standard deviation of the heave rate's noise.
    pub heave_rate_noise_mps: f64,
    /// Standard deviation of the roll and pitch rates' noise.
    pub angle_rate_noise_radps: f64,
    /// How long before t = 0 the UAV starts listening.
    pub warmup_s: f64,
}

impl Default for BroadcastSettings {
    /// 10 Hz, 0.2 s late, heard from 120 s before the start, with white noise of a marine motion reference unit's
    /// sample-to-sample scatter: heave 5 mm, angles 0.01°, heave rate 5 mm/s, angular rates 0.01°/s. (An MRU's
    /// datasheet heave accuracy, "5 cm or 5 %", is dominated by the slow errors of its double integration, not by
    /// white noise; roll and pitch are quoted at about 0.01°.) The predictor's errors grow fast with white noise:
    /// `deck-predict` in `sea-state-5` gives heave RMSE/σ of about 0.2 at 3 s and 0.4 at 5 s here, 0.38 and 0.67
    /// with 5 cm of white heave noise.
    fn default() -> Self {
        BroadcastSettings {
            rate_hz: 10.0,
            latency_s: 0.2,
            heave_noise_m: 0.005,
            angle_noise_rad: 0.01f64.to_radians(),
            heave_rate_noise_mps: 0.005,
            angle_rate_noise_radps: 0.01f64.to_radians(),
            warmup_s: 120.0,
        }
    }
}

/// The emulated broadcast of one ship: call [`Broadcast::receive`] with the current time to get the samples that
/// have arrived since the last call, oldest first.
#[derive(Debug, Clone)]
pub struct Broadcast {
    settings: BroadcastSettings,
    rng: Rng,
    next_k: i64,
    first_k: i64,
}

impl Broadcast {
    /// The broadcast of a run with `seed` (the scenario's `simulation.seed`).
    pub fn new(settings: BroadcastSettings, seed: u64) -> Broadcast {
        let first_k = -(settings.warmup_s * settings.rate_hz).round() as i64;
        Broadcast {
            settings,
            rng: Rng::derive(seed, STREAM_DECK_BROADCAST),
            next_k: first_k,
            first_k,
        }
    }

    /// The settings.
    pub fn settings(&self) -> &BroadcastSettings {
        &self.settings
    }

    /// Time of sample k.
    fn sample_time(&self, k: i64) -> f64 {
        k as f64 / self.settings.rate_hz
    }

    /// The time the first sample was taken.
    pub fn first_sample_s(&self) -> f64 {
        self.sample_time(self.first_k)
    }

    /// The next sample that has arrived by `now_s` (taken at or before `now_s − latency_s`), or `None`. It reads the
    /// ship's motion only at that sample's time, never later.
    pub fn receive(&mut self, ship: &ShipMotion, now_s: f64) -> Option<DeckSample> {
        self.receive_from(|t| DeckSample::truth(ship, t), now_s)
    }

    /// [`Broadcast::receive`] from any true motion `truth(t)`.
    pub fn receive_from(
        &mut self,
        truth: impl Fn(f64) -> DeckSample,
        now_s: f64,
    ) -> Option<DeckSample> {
        let t = self.sample_time(self.next_k);
        if t + self.settings.latency_s > now_s + 1e-9 {
            return None;
        }
        self.next_k += 1;
        let s = &self.settings;
        let mut x = truth(t);
        x.heave_m += s.heave_noise_m * self.rng.normal();
        x.roll_rad += s.angle_noise_rad * self.rng.normal();
        x.pitch_rad += s.angle_noise_rad * self.rng.normal();
        x.heave_rate_mps += s.heave_rate_noise_mps * self.rng.normal();
        x.roll_rate_radps += s.angle_rate_noise_radps * self.rng.normal();
        x.pitch_rate_radps += s.angle_rate_noise_radps * self.rng.normal();
        Some(x)
    }
}
