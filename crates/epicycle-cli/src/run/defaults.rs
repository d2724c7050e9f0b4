//! `run.toml`: an example's execution defaults, read by `epicycle run` from beside the problem
//! file. A flag given on the command line overrides the file's value.
//!
//! The file is a flat TOML table, one `key = value` a line, `#` comments:
//!
//! ```toml
//! episodes = 200
//! event-prob = 0.1          # probability of an exogenous event per tick
//! fail-prob = 0.05          # probability that an action fails
//! max-loops = 50
//! seed = 0
//! exogenous = "model"       # or "any-fluent"
//! fault = "report-failure"  # or "silent-no-effect"
//! ```
//!
//! Only this subset of TOML is read (no tables, arrays or multi-line strings): anything else is
//! an error with the file, line and column, never silently ignored.

use epicycle_exec::{ExogenousMode, FaultMode};
use std::path::Path;

/// The file looked for beside the problem.
pub const FILE_NAME: &str = "run.toml";

const KEYS: &str = "episodes, seed, fail-prob, event-prob, max-loops, exogenous, fault";

/// The settings a `run.toml` gives; `None` where it says nothing.
#[derive(Debug, Default, PartialEq)]
pub struct Defaults {
    pub episodes: Option<u32>,
    pub seed: Option<u64>,
    pub fail_prob: Option<f64>,
    pub event_prob: Option<f64>,
    pub max_loops: Option<u32>,
    pub exogenous: Option<ExogenousMode>,
    pub fault: Option<FaultMode>,
}

/// Reads and parses `path`; the error is rendered, ready to print.
pub fn read(path: &Path) -> Result<Defaults, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("error: cannot read {}: {e}", path.display()))?;
    parse(&text, &path.display().to_string())
}

fn error(file: &str, line: usize, col: usize, msg: &str, help: &str) -> String {
    format!("error: {msg}\n --> {file}:{line}:{col}\n  = help: {help}")
}

/// Parses the text of a `run.toml` named `file` (for messages).
pub fn parse(text: &str, file: &str) -> Result<Defaults, String> {
    let mut d = Defaults::default();
    let mut seen: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let content = strip_comment(raw);
        let trimmed = content.trim();
        if trimmed.is_empty() {
            continue;
        }
        let indent = content.len() - content.trim_start().len();
        let Some(eq) = content.find('=') else {
            let msg = if trimmed.starts_with('[') {
                "tables are not supported in run.toml"
            } else {
                "expected `key = value`"
            };
            return Err(error(
                file,
                line_no,
                indent + 1,
                msg,
                &format!("the keys are {KEYS}"),
            ));
        };
        let key = content[..eq].trim();
        let value = content[eq + 1..].trim();
        let value_col = eq + 2 + (content[eq + 1..].len() - content[eq + 1..].trim_start().len());
        if seen.iter().any(|k| k == key) {
            return Err(error(
                file,
                line_no,
                indent + 1,
                &format!("`{key}` is given twice"),
                "keep one of them",
            ));
        }
        seen.push(key.to_string());
        let bad = |what: &str| {
            error(
                file,
                line_no,
                value_col,
                &format!("`{key}` must be {what}, not `{value}`"),
                &format!("e.g. {}", example(key)),
            )
        };
        match key {
            "episodes" => d.episodes = Some(integer(value).ok_or_else(|| bad("a whole number"))?),
            "max-loops" => d.max_loops = Some(integer(value).ok_or_else(|| bad("a whole number"))?),
            "seed" => d.seed = Some(integer(value).ok_or_else(|| bad("a whole number"))?),
            "fail-prob" => {
                d.fail_prob =
                    Some(probability(value).ok_or_else(|| bad("a number between 0 and 1"))?)
            }
            "event-prob" => {
                d.event_prob =
                    Some(probability(value).ok_or_else(|| bad("a number between 0 and 1"))?)
            }
            "exogenous" => {
                d.exogenous = Some(match string(value) {
                    Some("model") => ExogenousMode::Model,
                    Some("any-fluent") => ExogenousMode::AnyFluent,
                    _ => return Err(bad("\"model\" or \"any-fluent\"")),
                });
            }
            "fault" => {
                d.fault = Some(match string(value) {
                    Some("report-failure") => FaultMode::ReportFailure,
                    Some("silent-no-effect") => FaultMode::SilentNoEffect,
                    _ => return Err(bad("\"report-failure\" or \"silent-no-effect\"")),
                });
            }
            _ => {
                return Err(error(
                    file,
                    line_no,
                    indent + 1,
                    &format!("unknown key `{key}`"),
                    &format!("the keys are {KEYS}"),
                ))
            }
        }
    }
    Ok(d)
}

fn example(key: &str) -> &'static str {
    match key {
        "episodes" => "episodes = 200",
        "max-loops" => "max-loops = 50",
        "seed" => "seed = 0",
        "fail-prob" => "fail-prob = 0.05",
        "event-prob" => "event-prob = 0.1",
        "exogenous" => "exogenous = \"model\"",
        _ => "fault = \"report-failure\"",
    }
}

/// The line up to a `#` that is not inside a string.
fn strip_comment(line: &str) -> &str {
    let mut in_string = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' => in_string = !in_string,
            '#' if !in_string => return &line[..i],
            _ => {}
        }
    }
    line
}

fn integer<T: std::str::FromStr>(value: &str) -> Option<T> {
    // TOML allows `_` between digits.
    let digits: String = value.chars().filter(|&c| c != '_').collect();
    if value.starts_with('_') || value.ends_with('_') || digits.is_empty() {
        return None;
    }
    digits.parse().ok()
}

fn probability(value: &str) -> Option<f64> {
    let p: f64 = value.parse().ok()?;
    (0.0..=1.0).contains(&p).then_some(p)
}

fn string(value: &str) -> Option<&str> {
    value.strip_prefix('"')?.strip_suffix('"')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_with_comments_and_blank_lines() {
        let d = parse(
            "# defaults\n\nepisodes = 2_00\nevent-prob = 0.1 # per tick\nfail-prob=0.05\n\
             max-loops = 20\nseed = 7\nexogenous = \"any-fluent\"\nfault = \"silent-no-effect\"\n",
            "run.toml",
        )
        .unwrap();
        assert_eq!(
            d,
            Defaults {
                episodes: Some(200),
                seed: Some(7),
                fail_prob: Some(0.05),
                event_prob: Some(0.1),
                max_loops: Some(20),
                exogenous: Some(ExogenousMode::AnyFluent),
                fault: Some(FaultMode::SilentNoEffect),
            }
        );
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let e = parse("episodes = 10\n  evnt-prob = 0.1\n", "ex/run.toml").unwrap_err();
        assert!(e.contains("unknown key `evnt-prob`"), "{e}");
        assert!(e.contains("--> ex/run.toml:2:3"), "{e}");
        let e = parse("event-prob = 1.5\n", "run.toml").unwrap_err();
        assert!(
            e.contains("between 0 and 1") && e.contains("run.toml:1:14"),
            "{e}"
        );
        let e = parse("[run]\n", "run.toml").unwrap_err();
        assert!(e.contains("tables are not supported"), "{e}");
        let e = parse("seed = 1\nseed = 2\n", "run.toml").unwrap_err();
        assert!(
            e.contains("given twice") && e.contains("run.toml:2:1"),
            "{e}"
        );
        let e = parse("fault = report-failure\n", "run.toml").unwrap_err();
        assert!(e.contains("\"report-failure\" or"), "{e}");
        let e = parse("episodes = -3\n", "run.toml").unwrap_err();
        assert!(e.contains("whole number"), "{e}");
    }
}
