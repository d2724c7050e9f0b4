//! Every parameter of a run that is not the scenario's name or seed, as one TOML file
//! (`epicycle sim --config FILE`): the world's numbers ([`SimConfig`]), the noise of sensing and
//! acting, how start positions are drawn from the seed, exogenous events, and the belief's
//! sensing parameters.
//!
//! Every key is optional; a missing key keeps its default, and the defaults reproduce the seed
//! paper's situation: no message loss, exact sensors and legs, no pushes of the ball, start
//! positions drawn around the paper's Fig. 3a. An unknown key is an error (with its line and
//! column), so a typo cannot silently leave a default in place. `examples/soccer/experiment.toml`
//! lists every key with its default and meaning.
//!
//! ```
//! let p = epicycle_sim::params::Params::from_toml_str("[world]\nmessage_loss = 0.2\n", "x.toml").unwrap();
//! assert_eq!(p.world.message_loss, 0.2);
//! assert_eq!(p.noise.observation, 0.0);
//! assert!(epicycle_sim::params::Params::from_toml_str("[noise]\nobservaton = 1\n", "x.toml").is_err());
//! ```

use crate::field::SimConfig;
use crate::SimError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Noise of sensing and acting. All zero by default (exact sensors and legs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Noise {
    /// Self-localisation error, metres (standard deviation per axis of a slowly drifting bias;
    /// a robot's own pose, and the pose it broadcasts, are off by it).
    pub localisation: f64,
    /// Error of a camera observation of the ball or of a teammate, metres (standard deviation
    /// per axis, drawn afresh for each observation).
    pub observation: f64,
    /// Probability that one `sense-free-area` look reads the area wrong (free when occupied, or
    /// occupied when free).
    pub sense_error: f64,
    /// Relative error of the walking speed (standard deviation of a factor around 1).
    pub walk_speed: f64,
    /// Error of the walking direction, radians (standard deviation).
    pub walk_heading: f64,
    /// Error of a kick's direction, radians (standard deviation).
    pub kick_direction: f64,
    /// Relative error of a kick's speed (standard deviation of a factor around 1).
    pub kick_speed: f64,
}

impl Noise {
    /// Returns the noise of level `s`, as `--noise S` sets it: every sensor error `s` metres, the
    /// sensing misread probability `s`, and every actuation error `s` (relative, or radians).
    pub fn level(s: f64) -> Noise {
        Noise {
            localisation: s,
            observation: s,
            sense_error: s,
            walk_speed: s,
            walk_heading: s,
            kick_direction: s,
            kick_speed: s,
        }
    }

    /// Returns the one-number summary of this noise (`--noise S` gives back `S`): the sensing
    /// misread probability.
    pub fn summary(&self) -> f64 {
        self.sense_error
    }
}

/// How the seed draws the start of a run around the scenario's nominal situation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Start {
    /// Half-width of the square each robot's start position is drawn from, metres. A robot that
    /// starts in the goal area stays in it; one that starts outside stays outside. Default 0.25.
    pub robot_spread: f64,
    /// Half-width of the square the placed ball is drawn from, metres. Default 0.15.
    pub ball_spread: f64,
    /// Largest start heading away from facing the opponent goal, radians. Default 0.6.
    pub heading_spread: f64,
    /// The ball is placed in front of robot 1 at a time drawn from `[min, max]`, seconds.
    /// Default `[1.5, 2.5]`.
    pub ball_drop_time: [f64; 2],
}

impl Default for Start {
    fn default() -> Self {
        Start {
            robot_spread: 0.25,
            ball_spread: 0.15,
            heading_spread: 0.6,
            ball_drop_time: [1.5, 2.5],
        }
    }
}

/// Exogenous events: the ball pushed by someone else (an opponent, the referee's hand).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Events {
    /// Pushes of the ball per simulated second after it is placed (a Poisson process).
    /// Default 0 (the paper's runs had none).
    pub ball_push_rate: f64,
    /// The speed a push gives the ball, drawn from `[min, max]`, m/s. Default `[0.3, 0.8]`.
    pub ball_push_speed: [f64; 2],
}

impl Default for Events {
    fn default() -> Self {
        Events {
            ball_push_rate: 0.0,
            ball_push_speed: [0.3, 0.8],
        }
    }
}

/// How a robot's belief about `(area-free)` is formed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sensing {
    /// A teammate seen or reported closer than this to the goal area counts as in it, metres.
    /// Default 0.12 (a body overlapping the line, plus twice the default noise's error).
    pub margin: f64,
    /// A `sense-free-area` reading is believed this long, seconds; then `(area-free)` is
    /// unknown again (it is non-inertial: a teammate may have moved). Default 1.0.
    pub validity: f64,
    /// A teammate's broadcast pose counts as evidence for this long, seconds. Default 0.5.
    pub message_freshness: f64,
    /// A robot that is not entering the goal area keeps this far from it (by its own estimate
    /// of where it is), metres. Default 0.2 (four times the localisation error of `--noise 0.05`).
    pub keep_out: f64,
}

impl Default for Sensing {
    fn default() -> Self {
        Sensing {
            margin: 0.12,
            validity: 1.0,
            message_freshness: 0.5,
            keep_out: 0.2,
        }
    }
}

/// Every parameter of a run (the TOML file's tables `[world]`, `[noise]`, `[start]`,
/// `[events]`, `[sensing]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// The field, robots, ball, referee and radio ([`SimConfig`]; `message_loss` is `--loss`).
    pub world: SimConfig,
    /// Sensor and actuation noise (`--noise` sets all of it).
    pub noise: Noise,
    /// How start positions are drawn.
    pub start: Start,
    /// Exogenous events.
    pub events: Events,
    /// The belief about the goal area.
    pub sensing: Sensing,
}

impl Params {
    /// Parses a TOML document; `name` is the file name used in error messages.
    pub fn from_toml_str(text: &str, name: &str) -> Result<Params, SimError> {
        let params: Params = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let (line, column) = line_column(text, s.start);
                    format!("{name}:{line}:{column}: ")
                })
                .unwrap_or_else(|| format!("{name}: "));
            SimError::Config(format!("{at}{}", e.message()))
        })?;
        params
            .check()
            .map_err(|m| SimError::Config(format!("{name}: {m}")))?;
        Ok(params)
    }

    /// Reads and parses a TOML file.
    pub fn load(path: &Path) -> Result<Params, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::Io(format!("cannot read {}: {e}", path.display())))?;
        Params::from_toml_str(&text, &path.display().to_string())
    }

    /// Returns an error message if a value is out of its range.
    pub fn check(&self) -> Result<(), String> {
        let unit = |name: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(format!("{name} = {v} is not a probability in [0, 1]"))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v} must be a finite number >= 0"))
            }
        };
        unit("world.message_loss", self.world.message_loss)?;
        unit("noise.sense_error", self.noise.sense_error)?;
        let n = &self.noise;
        for (name, v) in [
            ("noise.localisation", n.localisation),
            ("noise.observation", n.observation),
            ("noise.walk_speed", n.walk_speed),
            ("noise.walk_heading", n.walk_heading),
            ("noise.kick_direction", n.kick_direction),
            ("noise.kick_speed", n.kick_speed),
            ("start.robot_spread", self.start.robot_spread),
            ("start.ball_spread", self.start.ball_spread),
            ("start.heading_spread", self.start.heading_spread),
            ("events.ball_push_rate", self.events.ball_push_rate),
            ("sensing.margin", self.sensing.margin),
            ("sensing.validity", self.sensing.validity),
            ("sensing.message_freshness", self.sensing.message_freshness),
            ("sensing.keep_out", self.sensing.keep_out),
        ] {
            positive(name, v)?;
        }
        for (name, [lo, hi]) in [
            ("start.ball_drop_time", self.start.ball_drop_time),
            ("events.ball_push_speed", self.events.ball_push_speed),
        ] {
            if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
                return Err(format!(
                    "{name} = [{lo}, {hi}] must be [min, max] with 0 <= min <= max"
                ));
            }
        }
        if !(self.world.dt > 0.0 && self.world.dt.is_finite()) {
            return Err(format!("world.dt = {} must be > 0", self.world.dt));
        }
        Ok(())
    }
}

/// Returns the 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_example_file_is_the_default() {
        let text = include_str!("../../../examples/soccer/experiment.toml");
        let p = Params::from_toml_str(text, "experiment.toml").unwrap();
        assert_eq!(p, Params::default());
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = Params::from_toml_str("[noise]\nsense_error = \"high\"\n", "my.toml").unwrap_err();
        assert!(e.to_string().starts_with("my.toml:2:15: "), "{e}");
        let e = Params::from_toml_str("[world]\nmessage_los = 0.1\n", "my.toml").unwrap_err();
        assert!(e.to_string().contains("my.toml:2:1"), "{e}");
        let e = Params::from_toml_str("[world]\nmessage_loss = 1.5\n", "my.toml").unwrap_err();
        assert!(e.to_string().contains("message_loss"), "{e}");
    }
}
