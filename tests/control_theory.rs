//! The controllers against closed-form results, on the exact translational plant m v̇ = F_c + F_g + F_d
//! (integrated finely between control updates, no rapier): the smc steady error d/(m K_p K_d), and the observer
//! cancelling a constant disturbance.

use glam::DVec3;
use shipland::control::{self, ControlInput};
use shipland::jet::Jet3;
use shipland::scenario::{ControllerKind, Scenario};

fn settle(kind: ControllerKind, d: DVec3, t_end: f64) -> DVec3 {
    let s = Scenario::paper();
    let m = s.uav.mass_kg;
    let g = s.simulation.gravity_mps2;
    let h = 1.0 / s.simulation.control_rate_hz;
    let mut c = control::build(kind, &s.controller, m, g, h);
    let mut telemetry = vec![0.0; c.channels().len()];
    let fg = DVec3::new(0.0, 0.0, -m * g);
    let reference = Jet3 {
        p: DVec3::new(10.0, -5.0, 30.0),
        v: DVec3::ZERO,
        a: DVec3::ZERO,
    };
    let (mut p, mut v) = (reference.p, DVec3::ZERO);
    let mut applied = -fg;
    let sub = 20;
    for k in 0..(t_end / h) as usize {
        let out = c.update(
            &ControlInput {
                t_s: k as f64 * h,
                position_m: p,
                velocity_mps: v,
                reference,
                applied_force_n: applied,
            },
            &mut telemetry,
        );
        applied = out.force_cmd_n;
        for _ in 0..sub {
            let a = (applied + fg + d) / m;
            let dt = h / sub as f64;
            p += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
        }
    }
    p - reference.p
}

#[test]
fn smc_steady_error_is_d_over_m_kp_kd() {
    let s = Scenario::paper();
    let (m, kp, kd) = (
        s.uav.mass_kg,
        s.controller.kp.to_array(),
        s.controller.kd.to_array(),
    );
    let d = DVec3::new(60.0, -35.0, 20.0);
    let e = settle(ControllerKind::Smc, d, 15.0);
    for i in 0..3 {
        let expected = d[i] / (m * kp[i] * kd[i]);
        assert!(
            (e[i] - expected).abs() < 1e-3 * expected.abs() + 1e-6,
            "axis {i}: {} vs {}",
            e[i],
            expected
        );
    }
}

#[test]
fn observer_and_pid_integral_remove_the_steady_error() {
    let d = DVec3::new(60.0, -35.0, 20.0);
    let e = settle(ControllerKind::SmcDob, d, 15.0);
    assert!(e.length() < 1e-6, "smc-dob {e}");
    let e = settle(ControllerKind::Pid, d, 30.0);
    assert!(e.length() < 1e-4, "pid {e}");
}
