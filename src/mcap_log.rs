//! `landing.mcap` (`shipland run --mcap`): a landing as an MCAP log for Foxglove, in JSON encoding with Foxglove's
//! well-known schemas (`assets/foxglove/*.json`, from github.com/foxglove/schemas, MIT) where one fits:
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransform` | world→uav and world→ship at every logged sample |
//! | `/scene/ship` | `foxglove.SceneUpdate` | the hull, superstructure, hangar and deck boxes (frame `ship`) and the target |
//! | `/scene/uav` | `foxglove.SceneUpdate` | the UAV's body and gear (frame `uav`) |
//! | `/scene/trajectory` | `foxglove.SceneUpdate` | the flown path so far (world, points at 10 Hz), every 0.5 s |
//! | `/scene/glide_slope` | `foxglove.SceneUpdate` | the reference path p_d (world) |
//! | `/errors` | `shipland.Errors` | e_p per axis and its norm, the gear's height above the deck |
//! | `/forces` | `shipland.Forces` | commanded and applied force, the true disturbance, saturation |
//! | `/wind` | `shipland.Wind` | the air velocity at the UAV |
//! | `/observer` | `shipland.Observer` | the disturbance estimate F̂_d and its error F_d − F̂_d |
//!
//! Times are the simulation's, from 0 (log time = publish time = t in nanoseconds). The file is built in memory and
//! written atomically; the chunks are uncompressed (the crate is built without zstd and lz4).

use crate::output::{OutputError, write_atomic};
use crate::scenario::Scenario;
use crate::sim::{Run, Sample};
use glam::{DQuat, DVec3, EulerRot};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// The file name in a run's folder.
pub const MCAP_FILE: &str = "landing.mcap";

/// Foxglove's `FrameTransform` JSON schema.
pub const FRAME_TRANSFORM_SCHEMA: &str = include_str!("../assets/foxglove/FrameTransform.json");
/// Foxglove's `SceneUpdate` JSON schema.
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("../assets/foxglove/SceneUpdate.json");

/// The rate of the growing trajectory's scene updates.
const TRAJECTORY_RATE_HZ: f64 = 2.0;
/// The rate of the points of the drawn trajectory (a line at 10 Hz is smooth at any zoom a landing is looked at).
const TRAJECTORY_POINT_RATE_HZ: f64 = 10.0;

fn ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

fn stamp(t_s: f64) -> Value {
    let n = ns(t_s);
    json!({ "sec": n / 1_000_000_000, "nsec": n % 1_000_000_000 })
}

fn vec3(v: DVec3) -> Value {
    json!({ "x": v.x, "y": v.y, "z": v.z })
}

fn quat(q: DQuat) -> Value {
    json!({ "x": q.x, "y": q.y, "z": q.z, "w": q.w })
}

fn pose(p: DVec3, q: DQuat) -> Value {
    json!({ "position": vec3(p), "orientation": quat(q) })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

/// The UAV's orientation (`world_from_body`) from a sample's roll, pitch, yaw (Z-Y-X).
pub fn uav_rotation(s: &Sample) -> DQuat {
    let a = s.attitude_deg;
    DQuat::from_euler(
        EulerRot::ZYX,
        a.z.to_radians(),
        a.y.to_radians(),
        a.x.to_radians(),
    )
}

/// A JSON Schema for a flat object of numbers (and booleans), for the time-series topics.
fn flat_schema(title: &str, fields: &[(&str, &str)]) -> String {
    let props: serde_json::Map<String, Value> = fields
        .iter()
        .map(|(name, desc)| {
            let ty = if name.ends_with("saturated") || name.ends_with("on_deck") {
                "boolean"
            } else {
                "number"
            };
            (name.to_string(), json!({ "type": ty, "description": desc }))
        })
        .collect();
    json!({ "title": title, "type": "object", "properties": props }).to_string()
}

fn entity(t_s: f64, frame: &str, id: &str) -> serde_json::Map<String, Value> {
    let mut m = serde_json::Map::new();
    m.insert("timestamp".into(), stamp(t_s));
    m.insert("frame_id".into(), frame.into());
    m.insert("id".into(), id.into());
    m.insert("lifetime".into(), json!({ "sec": 0, "nsec": 0 }));
    m.insert("frame_locked".into(), true.into());
    m.insert("metadata".into(), json!([]));
    for k in [
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ] {
        m.insert(k.into(), json!([]));
    }
    m
}

fn line_strip(points: impl Iterator<Item = DVec3>, thickness: f64, c: Value) -> Value {
    json!({
        "type": 0,
        "pose": pose(DVec3::ZERO, DQuat::IDENTITY),
        "thickness": thickness,
        "scale_invariant": true,
        "points": points.map(vec3).collect::<Vec<_>>(),
        "color": c,
        "colors": [],
        "indices": [],
    })
}

/// The MCAP bytes of a run.
pub fn mcap_bytes(scenario: &Scenario, run: &Run) -> Result<Vec<u8>, mcap::McapError> {
    let mut w = mcap::Writer::with_options(
        std::io::Cursor::new(Vec::new()),
        mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(format!("shipland {}", crate::provenance::SHIPLAND_VERSION)),
    )?;
    let none = BTreeMap::new();
    let tf_schema = w.add_schema(
        "foxglove.FrameTransform",
        "jsonschema",
        FRAME_TRANSFORM_SCHEMA.as_bytes(),
    )?;
    let scene_schema = w.add_schema(
        "foxglove.SceneUpdate",
        "jsonschema",
        SCENE_UPDATE_SCHEMA.as_bytes(),
    )?;
    let tf = w.add_channel(tf_schema, "/tf", "json", &none)?;
    let scene_ship = w.add_channel(scene_schema, "/scene/ship", "json", &none)?;
    let scene_uav = w.add_channel(scene_schema, "/scene/uav", "json", &none)?;
    let scene_traj = w.add_channel(scene_schema, "/scene/trajectory", "json", &none)?;
    let scene_glide = w.add_channel(scene_schema, "/scene/glide_slope", "json", &none)?;
    let series = |w: &mut mcap::Writer<_>, title: &str, topic: &str, fields: &[(&str, &str)]| {
        let id = w.add_schema(title, "jsonschema", flat_schema(title, fields).as_bytes())?;
        w.add_channel(id, topic, "json", &BTreeMap::new())
    };
    const ERRORS: &[(&str, &str)] = &[
        ("err_x_m", "tracking error e_p, x (m)"),
        ("err_y_m", "tracking error e_p, y (m)"),
        ("err_z_m", "tracking error e_p, z (m)"),
        ("err_norm_m", "|e_p| (m)"),
        (
            "gear_above_deck_m",
            "height of the gear above the deck plane at the target (m)",
        ),
        ("gear_on_deck", "whether the gear touches the deck"),
    ];
    const FORCES: &[(&str, &str)] = &[
        ("fcmd_x_n", "commanded force, x (N)"),
        ("fcmd_y_n", "commanded force, y (N)"),
        ("fcmd_z_n", "commanded force, z (N)"),
        ("fapp_x_n", "applied force, x (N)"),
        ("fapp_y_n", "applied force, y (N)"),
        ("fapp_z_n", "applied force, z (N)"),
        ("dist_x_n", "true disturbance F_d, x (N)"),
        ("dist_y_n", "true disturbance F_d, y (N)"),
        ("dist_z_n", "true disturbance F_d, z (N)"),
        ("thrust_n", "thrust (N)"),
        ("saturated", "whether the command was clipped"),
    ];
    const WIND: &[(&str, &str)] = &[
        ("wind_x_mps", "air velocity at the UAV, x (m/s)"),
        ("wind_y_mps", "air velocity at the UAV, y (m/s)"),
        ("wind_z_mps", "air velocity at the UAV, z (m/s)"),
    ];
    const OBSERVER: &[(&str, &str)] = &[
        ("dist_hat_x_n", "disturbance estimate, x (N)"),
        ("dist_hat_y_n", "disturbance estimate, y (N)"),
        ("dist_hat_z_n", "disturbance estimate, z (N)"),
        ("est_err_x_n", "estimation error F_d - estimate, x (N)"),
        ("est_err_y_n", "estimation error F_d - estimate, y (N)"),
        ("est_err_z_n", "estimation error F_d - estimate, z (N)"),
        ("est_err_norm_n", "|F_d - estimate| (N)"),
    ];
    let errors = series(&mut w, "shipland.Errors", "/errors", ERRORS)?;
    let forces = series(&mut w, "shipland.Forces", "/forces", FORCES)?;
    let wind = series(&mut w, "shipland.Wind", "/wind", WIND)?;
    let observer = series(&mut w, "shipland.Observer", "/observer", OBSERVER)?;

    let mut seq = 0u32;
    let mut put = |w: &mut mcap::Writer<_>, channel: u16, t_s: f64, v: &Value| {
        seq += 1;
        let bytes = serde_json::to_vec(v).expect("JSON values always serialise");
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: seq,
                log_time: ns(t_s),
                publish_time: ns(t_s),
            },
            &bytes,
        )
    };

    let ship = crate::ship::ShipMotion::new(&scenario.ship, scenario.nominal_touchdown_s());
    let t0 = run.samples.first().map_or(0.0, |s| s.t_s);

    // the ship: its boxes in its own frame, and the deck target
    let mut e = entity(t0, "ship", "ship");
    e.insert(
        "cubes".into(),
        ship.geometry
            .parts
            .iter()
            .map(|p| {
                json!({
                    "pose": pose(p.center_m, DQuat::IDENTITY),
                    "size": vec3(2.0 * p.half_extents_m),
                    "color": color(0.55, 0.58, 0.62, 1.0),
                })
            })
            .collect::<Vec<_>>()
            .into(),
    );
    let target = ship.geometry.target_ship_m;
    e.insert(
        "cylinders".into(),
        json!([{
            "pose": pose(target + DVec3::new(0.0, 0.0, 0.01), DQuat::IDENTITY),
            "size": vec3(DVec3::new(2.0, 2.0, 0.02)),
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": color(0.9, 0.1, 0.1, 1.0),
        }]),
    );
    put(
        &mut w,
        scene_ship,
        t0,
        &json!({ "deletions": [], "entities": [Value::Object(e)] }),
    )?;

    // the UAV: a body box and the gear's skid line, in its own frame
    let gear = scenario.uav.gear_height_m;
    let mut e = entity(t0, "uav", "uav");
    e.insert(
        "cubes".into(),
        json!([{
            "pose": pose(DVec3::ZERO, DQuat::IDENTITY),
            "size": vec3(DVec3::new(1.2, 1.2, 0.4)),
            "color": color(0.12, 0.4, 0.8, 1.0),
        }]),
    );
    e.insert(
        "lines".into(),
        json!([line_strip(
            [
                DVec3::new(-0.5, 0.0, -gear),
                DVec3::new(0.0, 0.0, -0.2),
                DVec3::new(0.5, 0.0, -gear),
            ]
            .into_iter(),
            3.0,
            color(0.1, 0.1, 0.1, 1.0),
        )]),
    );
    put(
        &mut w,
        scene_uav,
        t0,
        &json!({ "deletions": [], "entities": [Value::Object(e)] }),
    )?;

    // the reference path p_d, whole
    let mut e = entity(t0, "world", "glide_slope");
    e.insert(
        "lines".into(),
        json!([line_strip(
            run.samples.iter().map(|s| s.ref_position_m),
            2.0,
            color(0.5, 0.5, 0.5, 1.0),
        )]),
    );
    put(
        &mut w,
        scene_glide,
        t0,
        &json!({ "deletions": [], "entities": [Value::Object(e)] }),
    )?;

    let blocks = run.telemetry_blocks();
    let find = |name: &str| {
        blocks
            .iter()
            .enumerate()
            .find_map(|(b, t)| t.index(name).map(|k| (b, k)))
    };
    let hat_cols: Option<Vec<(usize, usize)>> = crate::control::DISTURBANCE_ESTIMATE_N
        .iter()
        .map(|n| find(n))
        .collect();
    let mut path: Vec<DVec3> = Vec::new();
    let mut next_point = t0;
    let mut next_traj = t0;
    for (row, s) in run.samples.iter().enumerate() {
        let t = s.t_s;
        let st = ship.state(t);
        put(
            &mut w,
            tf,
            t,
            &json!({
                "timestamp": stamp(t),
                "parent_frame_id": "world",
                "child_frame_id": "uav",
                "translation": vec3(s.position_m),
                "rotation": quat(uav_rotation(s)),
            }),
        )?;
        put(
            &mut w,
            tf,
            t,
            &json!({
                "timestamp": stamp(t),
                "parent_frame_id": "world",
                "child_frame_id": "ship",
                "translation": vec3(st.origin_m),
                "rotation": quat(st.world_from_ship),
            }),
        )?;
        let e = s.error_m;
        put(
            &mut w,
            errors,
            t,
            &json!({
                "err_x_m": e.x, "err_y_m": e.y, "err_z_m": e.z, "err_norm_m": e.length(),
                "gear_above_deck_m": s.gear_height_above_deck_m, "gear_on_deck": s.gear_on_deck,
            }),
        )?;
        let (c, a, d) = (s.force_cmd_n, s.force_applied_n, s.disturbance_n);
        put(
            &mut w,
            forces,
            t,
            &json!({
                "fcmd_x_n": c.x, "fcmd_y_n": c.y, "fcmd_z_n": c.z,
                "fapp_x_n": a.x, "fapp_y_n": a.y, "fapp_z_n": a.z,
                "dist_x_n": d.x, "dist_y_n": d.y, "dist_z_n": d.z,
                "thrust_n": s.thrust_n, "saturated": s.saturated,
            }),
        )?;
        let v = s.wind_mps;
        put(
            &mut w,
            wind,
            t,
            &json!({ "wind_x_mps": v.x, "wind_y_mps": v.y, "wind_z_mps": v.z }),
        )?;
        if let Some(cols) = &hat_cols {
            let v = |i: usize| blocks[cols[i].0].value(row, cols[i].1);
            let h = DVec3::new(v(0), v(1), v(2));
            let err = s.disturbance_n - h;
            put(
                &mut w,
                observer,
                t,
                &json!({
                    "dist_hat_x_n": h.x, "dist_hat_y_n": h.y, "dist_hat_z_n": h.z,
                    "est_err_x_n": err.x, "est_err_y_n": err.y, "est_err_z_n": err.z,
                    "est_err_norm_n": err.length(),
                }),
            )?;
        }
        let last = row + 1 == run.samples.len();
        if t >= next_point || last {
            next_point = t + 1.0 / TRAJECTORY_POINT_RATE_HZ;
            path.push(s.position_m);
        }
        if t >= next_traj || last {
            next_traj = t + 1.0 / TRAJECTORY_RATE_HZ;
            let mut e = entity(t, "world", "trajectory");
            e.insert(
                "lines".into(),
                json!([line_strip(
                    path.iter().copied(),
                    3.0,
                    color(0.08, 0.63, 0.16, 1.0),
                )]),
            );
            put(
                &mut w,
                scene_traj,
                t,
                &json!({ "deletions": [], "entities": [Value::Object(e)] }),
            )?;
        }
    }
    w.finish()?;
    Ok(w.into_inner().into_inner())
}

/// Writes `landing.mcap` into `dir` (which must exist), atomically.
pub fn write_mcap(dir: &Path, scenario: &Scenario, run: &Run) -> Result<(), OutputError> {
    let path = dir.join(MCAP_FILE);
    let bytes = mcap_bytes(scenario, run).map_err(|e| OutputError::File {
        path: path.clone(),
        source: std::io::Error::other(e.to_string()),
    })?;
    write_atomic(&path, &bytes)
}
