//! The scenario editor in the side panel: each section's fields with their key paths, an invalid value's rule
//! beside its field ([`fields`]), the re-run and before/after controls, and Load / Save as TOML.

mod fields;

use super::panels::{ERROR_COLOR, UiActions};
use super::state::{AppState, sections};
use crate::deck::DecisionKind;
use crate::nav::NavigationKind;
use crate::scenario::{ControllerKind, Scenario, VehicleKind};
use crate::sea::WaveSpectrumKind;
use crate::sensors::GnssMode;
use crate::wind::{TurbulenceIntensity, TurbulenceModel};
use egui::RichText;
use fields::{Fields, optional_section, row};

/// The scenario panel: every section's fields, the problems no field holds, re-run, the before/after box, TOML.
pub fn scenario_ui(ui: &mut egui::Ui, state: &mut AppState, actions: &mut UiActions) {
    let errors = state.draft_errors.clone();
    let mut f = Fields::new(&errors);
    ui.label(RichText::new(format!("scenario `{}`", state.draft.name)).weak());
    let d = &mut state.draft;
    for section in [
        wind_ui,
        turbulence_ui,
        sea_ui,
        ship_motion_ui,
        vehicle_ui,
        controller_ui,
        sensors_ui,
        decision_ui,
    ] {
        section(ui, &mut f, d);
    }
    // the problems no field above holds (the checks that span sections, keys the panel does not edit)
    f.rest(ui, "");
    if f.changed {
        state.draft_changed();
    }
    if !state.draft_errors.is_empty() {
        ui.label(
            RichText::new(format!(
                "{} invalid value(s), marked beside their fields: the shown run is kept until they are fixed",
                state.draft_errors.len()
            ))
            .color(ERROR_COLOR),
        );
    }
    ui.horizontal(|ui| {
        let valid = state.draft_errors.is_empty();
        if ui
            .add_enabled(valid, egui::Button::new("Re-run (R)"))
            .clicked()
        {
            actions.rerun = true;
        }
        ui.checkbox(&mut state.auto_rerun, "auto re-run");
        if state.pending.is_some() {
            ui.spinner();
            ui.label("computing…");
        }
    });
    if state.auto_rerun && state.dirty && state.draft_errors.is_empty() {
        actions.rerun = true;
    }
    ui.checkbox(
        &mut state.show_before,
        "plots: the run before the last edit (grey)",
    )
    .on_hover_text("the run the last edit replaced, drawn under the shown run's lines");
    ui.horizontal(|ui| {
        ui.label("TOML");
        ui.add(egui::TextEdit::singleline(&mut state.toml_path).desired_width(150.0));
        if ui.button("Load").clicked() {
            let p = std::path::PathBuf::from(state.toml_path.trim());
            if state.load_toml(&p).is_ok() && state.auto_rerun {
                actions.rerun = true;
            }
        }
        if ui.button("Save").clicked() {
            let p = std::path::PathBuf::from(state.toml_path.trim());
            let _ = state.save_toml(&p);
        }
    });
    if !state.status.is_empty() {
        ui.label(RichText::new(&state.status).small());
    }
}

/// The gusts, the steady wind.
fn wind_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    let n_gusts = d.wind.gusts.len();
    for i in 0..n_gusts {
        let name = d.wind.gusts[i].name.clone();
        egui::CollapsingHeader::new(format!("{name} (wind.gusts[{i}])"))
            .id_salt(("gust", i))
            .default_open(i == 0)
            .show(ui, |ui| {
                egui::Grid::new(("gust_grid", i))
                    .num_columns(2)
                    .show(ui, |ui| {
                        let g = &mut d.wind.gusts[i];
                        let p = format!("wind.gusts[{i}]");
                        row(ui, "onset (s)", |ui| {
                            f.num(ui, &format!("{p}.start_s"), &mut g.start_s, 0.1)
                        });
                        row(ui, "peak x y z (m/s)", |ui| {
                            f.vec3(ui, &format!("{p}.peak_mps"), &mut g.peak_mps, 0.1)
                        });
                        row(ui, "rise (s)", |ui| {
                            f.num(ui, &format!("{p}.rise_s"), &mut g.rise_s, 0.05)
                        });
                        row(ui, "hold (s)", |ui| {
                            f.num(ui, &format!("{p}.hold_s"), &mut g.hold_s, 0.05)
                        });
                        row(ui, "decay (s)", |ui| {
                            f.num(ui, &format!("{p}.decay_s"), &mut g.decay_s, 0.05)
                        });
                    });
                f.rest(ui, &format!("wind.gusts[{i}]"));
            });
    }
    ui.horizontal(|ui| {
        ui.label("steady wind x y z (m/s)");
        f.vec3(ui, "wind.steady_mps", &mut d.wind.steady_mps, 0.1);
    });
}

/// Continuous turbulence (`wind.turbulence`).
fn turbulence_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Turbulence (wind.turbulence)")
        .default_open(false)
        .show(ui, |ui| {
            optional_section(
                ui,
                f,
                "continuous turbulence",
                &mut d.wind.turbulence,
                sections::turbulence,
            );
            if let Some(t) = d.wind.turbulence.as_mut() {
                egui::Grid::new("turbulence").num_columns(2).show(ui, |ui| {
                    row(ui, "model", |ui| {
                        f.choice(
                            ui,
                            "wind.turbulence.model",
                            &mut t.model,
                            &[
                                (TurbulenceModel::Dryden, "dryden"),
                                (TurbulenceModel::VonKarman, "von-karman"),
                            ],
                        )
                    });
                    // the intensity is a named level or σ, never both
                    let mut level = t.intensity;
                    row(ui, "intensity", |ui| {
                        f.choice(
                            ui,
                            "wind.turbulence.intensity",
                            &mut level,
                            &[
                                (Some(TurbulenceIntensity::Light), "light (W20 15 kt)"),
                                (Some(TurbulenceIntensity::Moderate), "moderate (W20 30 kt)"),
                                (Some(TurbulenceIntensity::Severe), "severe (W20 45 kt)"),
                                (None, "σ given"),
                            ],
                        )
                    });
                    if level != t.intensity {
                        t.sigma_mps = if level.is_none() { Some(1.0) } else { None };
                        t.intensity = level;
                    }
                    if t.intensity.is_none() {
                        row(ui, "σ_w (m/s)", |ui| {
                            f.opt_num(
                                ui,
                                "wind.turbulence.sigma_mps",
                                &mut t.sigma_mps,
                                1.0,
                                0.05,
                                "none",
                            )
                        });
                    }
                    row(ui, "min airspeed (m/s)", |ui| {
                        f.num(
                            ui,
                            "wind.turbulence.min_airspeed_mps",
                            &mut t.min_airspeed_mps,
                            0.1,
                        )
                    });
                    row(ui, "min height (m)", |ui| {
                        f.num(
                            ui,
                            "wind.turbulence.min_altitude_m",
                            &mut t.min_altitude_m,
                            0.1,
                        )
                    });
                });
            }
            f.rest(ui, "wind.turbulence");
        });
}

/// The seaway (`ship.sea`).
fn sea_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Sea state (ship.sea)")
        .default_open(false)
        .show(ui, |ui| {
            optional_section(
                ui,
                f,
                "a seaway from a wave spectrum (else ship.motion's sinusoids)",
                &mut d.ship.sea,
                sections::sea,
            );
            if let Some(sea) = d.ship.sea.as_mut() {
                egui::Grid::new("sea").num_columns(2).show(ui, |ui| {
                    row(ui, "spectrum", |ui| {
                        f.choice(
                            ui,
                            "ship.sea.spectrum",
                            &mut sea.spectrum,
                            &[
                                (WaveSpectrumKind::PiersonMoskowitz, "pierson-moskowitz"),
                                (WaveSpectrumKind::Jonswap, "jonswap"),
                            ],
                        )
                    });
                    row(ui, "sea state (2–9)", |ui| {
                        f.opt_num(
                            ui,
                            "ship.sea.sea_state",
                            &mut sea.sea_state,
                            5u8,
                            0.05,
                            "none: Hs and T0 given",
                        )
                    });
                    row(ui, "Hs (m)", |ui| {
                        f.opt_num(
                            ui,
                            "ship.sea.significant_height_m",
                            &mut sea.significant_height_m,
                            3.25,
                            0.05,
                            "the sea state's",
                        )
                    });
                    row(ui, "T0 (s)", |ui| {
                        f.opt_num(
                            ui,
                            "ship.sea.peak_period_s",
                            &mut sea.peak_period_s,
                            9.7,
                            0.1,
                            "the sea state's",
                        )
                    });
                    if sea.spectrum == WaveSpectrumKind::Jonswap {
                        row(ui, "JONSWAP γ", |ui| {
                            f.num(ui, "ship.sea.gamma", &mut sea.gamma, 0.05)
                        });
                    }
                    row(ui, "waves from (°, 180 head)", |ui| {
                        f.num(
                            ui,
                            "ship.sea.wave_direction_deg",
                            &mut sea.wave_direction_deg,
                            1.0,
                        )
                    });
                    row(ui, "components", |ui| {
                        f.num(ui, "ship.sea.components", &mut sea.components, 8.0)
                    });
                    row(ui, "seed", |ui| {
                        f.num(ui, "ship.sea.seed", &mut sea.seed, 0.2)
                    });
                });
                if let Some((hs, t0)) = sea.hs_t0() {
                    ui.label(
                        RichText::new(format!("Hs {hs:.2} m, T0 {t0:.1} s"))
                            .small()
                            .weak(),
                    );
                }
            }
            f.rest(ui, "ship.sea");
        });
}

/// The ship's sinusoids (`ship.motion`).
fn ship_motion_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Ship motion (ship.motion)")
        .default_open(false)
        .show(ui, |ui| {
            if d.ship.sea.is_some() {
                ui.label(
                    RichText::new("this scenario's deck moves with a sea state (ship.sea); the sinusoids below are unused")
                        .small()
                        .weak(),
                );
            }
            let m = &mut d.ship.motion;
            egui::Grid::new("ship_motion").num_columns(3).show(ui, |ui| {
                ui.label("");
                ui.label("amplitude");
                ui.label("period (s)");
                ui.end_row();
                for (i, h) in m.heave.iter_mut().enumerate() {
                    ui.label(format!("heave[{i}] (m)"));
                    f.num(ui, &format!("ship.motion.heave[{i}].amplitude_m"), &mut h.amplitude_m, 0.02);
                    f.num(ui, &format!("ship.motion.heave[{i}].period_s"), &mut h.period_s, 0.1);
                    ui.end_row();
                }
                for (name, list) in [("pitch", &mut m.pitch), ("roll", &mut m.roll)] {
                    for (i, a) in list.iter_mut().enumerate() {
                        ui.label(format!("{name}[{i}] (°)"));
                        f.num(ui, &format!("ship.motion.{name}[{i}].amplitude_deg"), &mut a.amplitude_deg, 0.05);
                        f.num(ui, &format!("ship.motion.{name}[{i}].period_s"), &mut a.period_s, 0.1);
                        ui.end_row();
                    }
                }
            });
            f.rest(ui, "ship.motion");
        });
}

/// The vehicle (`uav`).
fn vehicle_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Vehicle (uav)")
        .default_open(true)
        .show(ui, |ui| {
            let kind = d.uav.kind;
            egui::ComboBox::from_label("kind")
                .selected_text(kind.name())
                .show_ui(ui, |ui| {
                    for k in VehicleKind::ALL {
                        if ui.selectable_label(kind == k, k.name()).clicked() && k != kind {
                            // another kind brings its whole vehicle: the [uav] section of the preset that flies it
                            // (the paper's point-force body or paper-multirotor's X8), mass and gear kept
                            let preset = match k {
                                VehicleKind::PointForce => "paper",
                                VehicleKind::Multirotor => "paper-multirotor",
                            };
                            if let Ok(p) = Scenario::preset(preset) {
                                let mass_kg = d.uav.mass_kg;
                                d.uav = p.uav;
                                d.uav.mass_kg = mass_kg;
                                f.changed = true;
                            }
                        }
                    }
                });
            egui::Grid::new("uav").num_columns(2).show(ui, |ui| {
                row(ui, "mass (kg)", |ui| {
                    f.num(ui, "uav.mass_kg", &mut d.uav.mass_kg, 0.1)
                });
                if let Some(m) = d.uav.multirotor.as_mut() {
                    row(ui, "max tilt (°)", |ui| {
                        f.num(ui, "uav.multirotor.max_tilt_deg", &mut m.max_tilt_deg, 0.5)
                    });
                    row(ui, "motor lag τ (s)", |ui| {
                        f.num(
                            ui,
                            "uav.multirotor.motor_time_constant_s",
                            &mut m.motor_time_constant_s,
                            0.001,
                        )
                    });
                }
            });
            f.rest(ui, "uav");
        });
}

/// The controller (`controller`).
fn controller_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Controller (controller)")
        .default_open(true)
        .show(ui, |ui| {
            let c = &mut d.controller;
            egui::ComboBox::from_label("kind")
                .selected_text(c.kind.name())
                .show_ui(ui, |ui| {
                    for k in ControllerKind::ALL {
                        f.changed |= ui.selectable_value(&mut c.kind, k, k.name()).changed();
                    }
                });
            egui::Grid::new("gains").num_columns(2).show(ui, |ui| {
                if c.kind == ControllerKind::Pid {
                    row(ui, "Kp pos x y z", |ui| {
                        f.axes3(ui, "controller.pid.kp_pos", &mut c.pid.kp_pos, 0.01)
                    });
                    row(ui, "Kp vel x y z", |ui| {
                        f.axes3(ui, "controller.pid.kp_vel", &mut c.pid.kp_vel, 0.01)
                    });
                    row(ui, "Ki vel x y z", |ui| {
                        f.axes3(ui, "controller.pid.ki_vel", &mut c.pid.ki_vel, 0.01)
                    });
                } else {
                    row(ui, "Kp x y z", |ui| {
                        f.axes3(ui, "controller.kp", &mut c.kp, 0.01)
                    });
                    row(ui, "Kd x y z", |ui| {
                        f.axes3(ui, "controller.kd", &mut c.kd, 0.01)
                    });
                    row(ui, "observer gain L", |ui| {
                        f.num(ui, "controller.observer_gain", &mut c.observer_gain, 0.1)
                    });
                }
            });
            f.rest(ui, "controller");
        });
}

/// The sensors and what the controllers fly (`sensors`, `navigation`).
fn sensors_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Sensors and navigation (sensors, navigation)")
        .default_open(false)
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label("the controllers fly");
                f.choice(
                    ui,
                    "navigation.kind",
                    &mut d.navigation.kind,
                    &[
                        (NavigationKind::Ideal, "the truth (ideal)"),
                        (NavigationKind::Ekf, "the EKF's estimate (ekf)"),
                    ],
                );
            });
            let sn = &mut d.sensors;
            // a sensor fitted here starts from the figures a preset cites for it
            optional_section(ui, f, "IMU (sensors.imu)", &mut sn.imu, sections::imu);
            if let Some(imu) = sn.imu.as_mut() {
                egui::Grid::new("imu").num_columns(2).show(ui, |ui| {
                    row(ui, "  rate (Hz)", |ui| {
                        f.num(ui, "sensors.imu.rate_hz", &mut imu.rate_hz, 1.0)
                    });
                    row(ui, "  accel noise ((m/s²)/√Hz)", |ui| {
                        f.num(
                            ui,
                            "sensors.imu.accel_noise_density_mps2_per_sqrt_hz",
                            &mut imu.accel_noise_density_mps2_per_sqrt_hz,
                            1e-4,
                        )
                    });
                    row(ui, "  gyro noise ((rad/s)/√Hz)", |ui| {
                        f.num(
                            ui,
                            "sensors.imu.gyro_noise_density_radps_per_sqrt_hz",
                            &mut imu.gyro_noise_density_radps_per_sqrt_hz,
                            1e-5,
                        )
                    });
                });
            }
            optional_section(ui, f, "GNSS (sensors.gnss)", &mut sn.gnss, sections::gnss);
            if let Some(g) = sn.gnss.as_mut() {
                egui::Grid::new("gnss").num_columns(2).show(ui, |ui| {
                    row(ui, "  mode", |ui| {
                        f.choice(
                            ui,
                            "sensors.gnss.mode",
                            &mut g.mode,
                            &[
                                (GnssMode::Standard, "standard (1–2 m)"),
                                (GnssMode::Rtk, "rtk (2 cm)"),
                            ],
                        )
                    });
                    row(ui, "  rate (Hz)", |ui| {
                        f.num(ui, "sensors.gnss.rate_hz", &mut g.rate_hz, 0.5)
                    });
                    row(ui, "  latency (s)", |ui| {
                        f.num(ui, "sensors.gnss.latency_s", &mut g.latency_s, 0.01)
                    });
                    row(ui, "  dropout probability", |ui| {
                        f.num(
                            ui,
                            "sensors.gnss.dropout_probability",
                            &mut g.dropout_probability,
                            0.005,
                        )
                    });
                });
            }
            optional_section(
                ui,
                f,
                "ship's broadcast (sensors.ship)",
                &mut sn.ship,
                sections::ship_broadcast,
            );
            if let Some(b) = sn.ship.as_mut() {
                egui::Grid::new("ship_broadcast")
                    .num_columns(2)
                    .show(ui, |ui| {
                        row(ui, "  rate (Hz)", |ui| {
                            f.num(ui, "sensors.ship.rate_hz", &mut b.rate_hz, 0.5)
                        });
                        row(ui, "  latency (s)", |ui| {
                            f.num(ui, "sensors.ship.latency_s", &mut b.latency_s, 0.01)
                        });
                        row(ui, "  packet loss", |ui| {
                            f.num(ui, "sensors.ship.packet_loss", &mut b.packet_loss, 0.005)
                        });
                    });
            }
            optional_section(
                ui,
                f,
                "deck camera (sensors.vision)",
                &mut sn.vision,
                sections::vision,
            );
            if let Some(v) = sn.vision.as_mut() {
                egui::Grid::new("vision").num_columns(2).show(ui, |ui| {
                    row(ui, "  rate (Hz)", |ui| {
                        f.num(ui, "sensors.vision.rate_hz", &mut v.rate_hz, 0.5)
                    });
                    row(ui, "  max range (m)", |ui| {
                        f.num(ui, "sensors.vision.max_range_m", &mut v.max_range_m, 1.0)
                    });
                    row(ui, "  σ (m)", |ui| {
                        f.num(ui, "sensors.vision.sigma_m", &mut v.sigma_m, 0.001)
                    });
                    row(ui, "  dropout probability", |ui| {
                        f.num(
                            ui,
                            "sensors.vision.dropout_probability",
                            &mut v.dropout_probability,
                            0.005,
                        )
                    });
                });
            }
            f.rest(ui, "sensors");
            f.rest(ui, "navigation");
        });
}

/// The landing decision (`landing_decision`) and the run's end it needs.
fn decision_ui(ui: &mut egui::Ui, f: &mut Fields, d: &mut Scenario) {
    egui::CollapsingHeader::new("Landing decision (landing_decision)")
        .default_open(false)
        .show(ui, |ui| {
            let ld = &mut d.landing_decision;
            ui.horizontal(|ui| {
                ui.label("descend");
                f.choice(
                    ui,
                    "landing_decision.kind",
                    &mut ld.kind,
                    &[
                        (DecisionKind::None, "on schedule (none)"),
                        (DecisionKind::Quiescent, "in a quiescent window (quiescent)"),
                    ],
                );
            });
            egui::Grid::new("decision").num_columns(2).show(ui, |ui| {
                row(ui, "max deck roll (°)", |ui| {
                    f.num(
                        ui,
                        "landing_decision.max_deck_roll_deg",
                        &mut ld.max_deck_roll_deg,
                        0.1,
                    )
                });
                row(ui, "max deck pitch (°)", |ui| {
                    f.num(
                        ui,
                        "landing_decision.max_deck_pitch_deg",
                        &mut ld.max_deck_pitch_deg,
                        0.1,
                    )
                });
                row(ui, "max heave rate (m/s)", |ui| {
                    f.num(
                        ui,
                        "landing_decision.max_deck_heave_rate_mps",
                        &mut ld.max_deck_heave_rate_mps,
                        0.05,
                    )
                });
                if ld.kind == DecisionKind::Quiescent {
                    row(ui, "go: Energy Index ≤", |ui| {
                        f.num(
                            ui,
                            "landing_decision.go_energy_index",
                            &mut ld.go_energy_index,
                            0.01,
                        )
                    });
                    row(ui, "wave off: Energy Index >", |ui| {
                        f.num(
                            ui,
                            "landing_decision.wave_off_energy_index",
                            &mut ld.wave_off_energy_index,
                            0.01,
                        )
                    });
                    row(ui, "longest wait (s)", |ui| {
                        f.num(ui, "landing_decision.max_wait_s", &mut ld.max_wait_s, 1.0)
                    });
                    // a decision that waits needs a run that lasts the wait (checked across the two sections)
                    row(ui, "run ends at (s)", |ui| {
                        f.num(
                            ui,
                            "simulation.end_time_s",
                            &mut d.simulation.end_time_s,
                            1.0,
                        )
                    });
                }
            });
            f.rest(ui, "landing_decision");
        });
}
