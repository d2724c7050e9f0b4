//! Recordings: one frame every N steps (robots with role, pose, plan node and action; the
//! ball; what happened since the previous frame), written as JSON lines.
//!
//! The first line is a header (`"type": "header"`: scenario, seed and the [`SimConfig`]), every
//! other line a frame (`"type": "frame"`). The viewer reads exactly this.

use crate::field::SimConfig;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The first line of a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The scenario's name.
    pub scenario: String,
    /// Its seed.
    pub seed: u64,
    /// The field and robot numbers, for drawing.
    pub config: SimConfig,
    /// The noise level of the run (see [`ScenarioReport::noise`](crate::ScenarioReport::noise)).
    #[serde(default)]
    pub noise: f64,
}

/// One robot in a frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotFrame {
    /// Robot id.
    pub id: u16,
    /// Its role, if it has one.
    pub role: Option<String>,
    /// Position x, metres.
    pub x: f64,
    /// Position y, metres.
    pub y: f64,
    /// Heading, radians.
    pub heading: f64,
    /// False while removed by the referee.
    pub on_field: bool,
    /// The plan it runs (`goalkeeper`, `attacker`…).
    pub plan: Option<String>,
    /// The current plan node.
    pub node: Option<u32>,
    /// The running action (or the executor's status between steps).
    pub action: Option<String>,
    /// The robot's belief of its plan's fluents: `(name, Some(value))` known,
    /// `(name, None)` unknown.
    #[serde(default)]
    pub belief: Vec<(String, Option<bool>)>,
    /// The robot's last `sense-free-area` reading (`Some(true)` free), while it is believed.
    #[serde(default)]
    pub area_reading: Option<bool>,
}

/// Something that happened, for the viewer's event list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameEvent {
    /// Simulated time, seconds.
    pub t: f64,
    /// The robot concerned, if any.
    pub robot: Option<u16>,
    /// `role-change`, `violation`, `returned`, `plan-failure`, `plan-succeeded`, `sensed`,
    /// `sensing-loop`, `recovery`, `kick`, `goal`, `ball-placed`, `ball-pushed`.
    pub kind: String,
    /// A one-line description.
    pub text: String,
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time, seconds.
    pub t: f64,
    /// Every robot.
    pub robots: Vec<RobotFrame>,
    /// Ball position `[x, y]`.
    pub ball: [f64; 2],
    /// Events since the previous frame.
    pub events: Vec<FrameEvent>,
    /// Messages sent so far (coordination and pose broadcasts, counted per receiver).
    #[serde(default)]
    pub messages_sent: u64,
    /// Messages lost so far, counted per receiver.
    #[serde(default)]
    pub messages_lost: u64,
}

/// A whole recording, in memory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// The header.
    pub header: Header,
    /// The frames, in time order.
    pub frames: Vec<Frame>,
}

impl Recording {
    /// Returns the recording as JSON lines: the header, then one frame per line.
    pub fn to_json_lines(&self) -> String {
        let mut out = String::new();
        let mut line = |mut v: serde_json::Value, kind: &str| {
            v["type"] = serde_json::Value::from(kind);
            out.push_str(&v.to_string());
            out.push('\n');
        };
        line(
            serde_json::to_value(&self.header).unwrap_or_default(),
            "header",
        );
        for f in &self.frames {
            line(serde_json::to_value(f).unwrap_or_default(), "frame");
        }
        out
    }

    /// Parses JSON lines written by [`to_json_lines`](Self::to_json_lines).
    pub fn from_json_lines(text: &str) -> Result<Recording, serde_json::Error> {
        let mut header = None;
        let mut frames = Vec::new();
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            let v: serde_json::Value = serde_json::from_str(line)?;
            if v["type"] == "header" {
                header = Some(serde_json::from_value(v)?);
            } else {
                frames.push(serde_json::from_value(v)?);
            }
        }
        let header = match header {
            Some(h) => h,
            None => serde_json::from_str("null")?,
        };
        Ok(Recording { header, frames })
    }

    /// Writes the JSON lines to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut file = std::fs::File::create(path)?;
        file.write_all(self.to_json_lines().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_lines_round_trip() {
        let recording = Recording {
            header: Header {
                scenario: "exchange".into(),
                seed: 3,
                config: SimConfig::default(),
                noise: 0.02,
            },
            frames: vec![Frame {
                t: 0.1,
                robots: vec![RobotFrame {
                    id: 1,
                    role: Some("goalkeeper".into()),
                    x: -1.9,
                    y: 0.0,
                    heading: 0.0,
                    on_field: true,
                    plan: Some("goalkeeper".into()),
                    node: Some(3),
                    action: Some("(go-to-goal-pos me)".into()),
                    belief: vec![
                        ("(in-area me)".into(), Some(true)),
                        ("(area-free)".into(), None),
                    ],
                    area_reading: None,
                }],
                ball: [0.0, 0.0],
                events: vec![],
                messages_sent: 12,
                messages_lost: 3,
            }],
        };
        let text = recording.to_json_lines();
        assert_eq!(text.lines().count(), 2);
        assert_eq!(Recording::from_json_lines(&text).unwrap(), recording);
    }
}
