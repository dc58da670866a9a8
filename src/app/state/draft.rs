//! The scenario being edited: its validation after each edit, its messages by key path, and loading and saving it
//! as TOML.

use super::AppState;
use crate::scenario::{FieldError, Scenario};
use std::path::Path;

impl AppState {
    /// Call after any edit of [`AppState::draft`]: validates it and marks it for a re-run.
    pub fn draft_changed(&mut self) {
        self.draft_errors = self.draft.validate().err().unwrap_or_default();
        self.dirty = true;
    }

    /// The messages of the draft's problems whose key path starts with `path` (for inline display).
    pub fn errors_at<'a>(&'a self, path: &'a str) -> impl Iterator<Item = &'a FieldError> + 'a {
        errors_under(&self.draft_errors, path)
    }

    /// Loads the draft from a TOML file (parsed and validated as `shipland run --scenario` does); on success the
    /// draft is replaced and marked for a re-run.
    pub fn load_toml(&mut self, path: &Path) -> Result<(), String> {
        match Scenario::from_file(path) {
            Ok(s) => {
                self.draft = s;
                self.draft_changed();
                self.status = format!("loaded {}", path.display());
                Ok(())
            }
            Err(e) => {
                self.status = e.to_string();
                Err(e.to_string())
            }
        }
    }

    /// Saves the draft as TOML (written to a temporary name and renamed).
    pub fn save_toml(&mut self, path: &Path) -> Result<(), String> {
        let r = crate::output::write_atomic(path, self.draft.to_toml_string().as_bytes())
            .map_err(|e| e.to_string());
        self.status = match &r {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => e.clone(),
        };
        r
    }
}

/// Whether the key path `key` is `path` or lies under it (`path[…]` or `path.…`, not `path_other`).
pub fn is_under(key: &str, path: &str) -> bool {
    key == path
        || (key.starts_with(path)
            && matches!(key.as_bytes().get(path.len()), Some(b'[') | Some(b'.')))
}

/// The problems whose key path is `path` or lies under it ([`is_under`]).
pub fn errors_under<'a>(
    errors: &'a [FieldError],
    path: &'a str,
) -> impl Iterator<Item = &'a FieldError> + 'a {
    errors.iter().filter(move |e| is_under(&e.path, path))
}

/// The sections the panels fit to a scenario that has none, each with the defaults its documentation gives (a
/// section parsed from TOML takes its serde defaults) or the figures the preset that fits it cites.
pub mod sections {
    use crate::scenario::Scenario;
    use crate::sea::SeaConfig;
    use crate::sensors::{GnssConfig, ImuConfig, ShipBroadcastConfig, VisionConfig};
    use crate::wind::TurbulenceConfig;

    fn from_toml<T: serde::de::DeserializeOwned>(text: &str) -> Option<T> {
        toml::from_str(text).ok()
    }

    fn from_preset<T>(preset: &str, get: impl FnOnce(Scenario) -> Option<T>) -> Option<T> {
        Scenario::preset(preset).ok().and_then(get)
    }

    /// Dryden at MIL-F-8785C's light intensity, the other keys at their defaults.
    pub fn turbulence() -> Option<TurbulenceConfig> {
        from_toml("model = \"dryden\"\nintensity = \"light\"")
    }

    /// Sea state 5 (Pierson–Moskowitz, head seas), the other keys at their defaults.
    pub fn sea() -> Option<SeaConfig> {
        from_toml("sea_state = 5")
    }

    /// paper-rtk's IMU.
    pub fn imu() -> Option<ImuConfig> {
        from_preset("paper-rtk", |p| p.sensors.imu)
    }

    /// paper-rtk's GNSS receiver.
    pub fn gnss() -> Option<GnssConfig> {
        from_preset("paper-rtk", |p| p.sensors.gnss)
    }

    /// paper-rtk's ship's broadcast.
    pub fn ship_broadcast() -> Option<ShipBroadcastConfig> {
        from_preset("paper-rtk", |p| p.sensors.ship)
    }

    /// paper-vision's deck camera.
    pub fn vision() -> Option<VisionConfig> {
        from_preset("paper-vision", |p| p.sensors.vision)
    }
}
