//! The experiment: every scenario over message loss × noise × seeds (`epicycle sim sweep`),
//! its per-run CSV, per-cell summary (CSV and Markdown) and an SVG plot ([`plot`](crate::plot)).

use crate::params::{Noise, Params};
use crate::report::ScenarioReport;
use crate::scenario::{simulate, ScenarioOptions};
use crate::SimError;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What to sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// Scenario names.
    pub scenarios: Vec<String>,
    /// Message loss probabilities (override `params.world.message_loss`).
    pub losses: Vec<f64>,
    /// Noise levels ([`Noise::level`], override `params.noise`).
    pub noises: Vec<f64>,
    /// Seeds `1..=seeds` per cell.
    pub seeds: u64,
    /// Every other parameter.
    pub params: Params,
    /// The role plans (`None`: the embedded domains').
    pub library: Option<&'static crate::library::PlanLibrary>,
    /// Worker threads.
    pub jobs: usize,
}

/// One run of the sweep.
#[derive(Clone, Debug)]
pub struct Row {
    /// Its loss.
    pub loss: f64,
    /// Its noise level.
    pub noise: f64,
    /// What it measured.
    pub report: ScenarioReport,
}

impl Row {
    /// Returns a fingerprint of the run's discrete outcome and timing: equal for runs that did
    /// the same thing (role changes at the same times, the same sensing loops, violations,
    /// kicks and exchange time).
    pub fn fingerprint(&self) -> String {
        let r = &self.report;
        let roles: Vec<String> = r
            .role_timeline
            .iter()
            .map(|c| format!("{:.2}:{}:{:?}", c.time, c.robot, c.to))
            .collect();
        format!(
            "{}|{}|{}|{}|{:?}|{}",
            roles.join(","),
            r.sensing_loops,
            r.violations,
            r.kicks,
            r.exchange_time_s.map(|t| (t * 100.0).round()),
            r.plan_failures
        )
    }
}

/// Runs every cell of the sweep on `spec.jobs` threads; `progress(done, total)` is called
/// after each run. Rows come back in (scenario, loss, noise, seed) order.
pub fn run(spec: &SweepSpec, progress: impl Fn(usize, usize) + Sync) -> Result<Vec<Row>, SimError> {
    let mut cells = Vec::new();
    for scenario in &spec.scenarios {
        for &loss in &spec.losses {
            for &noise in &spec.noises {
                for seed in 1..=spec.seeds {
                    cells.push((scenario.clone(), loss, noise, seed));
                }
            }
        }
    }
    let total = cells.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Row, SimError>>>> = Mutex::new(vec![None; total]);
    std::thread::scope(|scope| {
        for _ in 0..spec.jobs.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((scenario, loss, noise, seed)) = cells.get(i) else {
                    break;
                };
                let mut params = spec.params;
                params.world.message_loss = *loss;
                params.noise = Noise::level(*noise);
                let options = ScenarioOptions {
                    library: spec.library,
                    ..ScenarioOptions::from_params(&params)
                };
                let row = simulate(scenario, *seed, &options).map(|(report, _)| Row {
                    loss: *loss,
                    noise: *noise,
                    report,
                });
                results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(row);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(SimError::Io("a sweep worker stopped".into()))))
        .collect()
}

/// The summary of one (scenario, loss, noise) cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The scenario.
    pub scenario: String,
    /// The loss.
    pub loss: f64,
    /// The noise level.
    pub noise: f64,
    /// Runs.
    pub runs: usize,
    /// Distinct runs ([`Row::fingerprint`]).
    pub distinct: usize,
    /// Fraction of runs that completed.
    pub completed: f64,
    /// Violations, all robots, summed over the runs.
    pub violations: usize,
    /// Runs with at least one violation.
    pub runs_violating: usize,
    /// Violations by robots that sense the area, summed (the claim: 0).
    pub violations_with_sensing: usize,
    /// Median exchange time of the runs that have one, seconds.
    pub exchange_time: Option<f64>,
    /// Mean sensing loops per run.
    pub sensing_loops: f64,
    /// Mean role changes per run.
    pub role_changes: f64,
    /// Median reassignment latency of the runs that have one, seconds.
    pub latency: Option<f64>,
    /// Mean goalkeeper-role coverage.
    pub goalkeeper_coverage: f64,
    /// Fraction of messages lost, over all runs.
    pub lost_fraction: f64,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// Summarises the rows per (scenario, loss, noise), in the order they first appear.
pub fn summarise(rows: &[Row]) -> Vec<Cell> {
    let mut keys: Vec<(String, f64, f64)> = Vec::new();
    for r in rows {
        let k = (r.report.scenario.clone(), r.loss, r.noise);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(scenario, loss, noise)| {
            let cell: Vec<&Row> = rows
                .iter()
                .filter(|r| r.report.scenario == scenario && r.loss == loss && r.noise == noise)
                .collect();
            let n = cell.len();
            let mean = |f: &dyn Fn(&ScenarioReport) -> f64| {
                cell.iter().map(|r| f(&r.report)).sum::<f64>() / n.max(1) as f64
            };
            let distinct: BTreeSet<String> = cell.iter().map(|r| r.fingerprint()).collect();
            let sent: u64 = cell.iter().map(|r| r.report.messages_sent).sum();
            let lost: u64 = cell.iter().map(|r| r.report.messages_lost).sum();
            Cell {
                runs: n,
                distinct: distinct.len(),
                completed: mean(&|r| f64::from(u8::from(r.completed))),
                violations: cell.iter().map(|r| r.report.violations).sum(),
                runs_violating: cell.iter().filter(|r| r.report.violations > 0).count(),
                violations_with_sensing: cell
                    .iter()
                    .map(|r| r.report.violations_with_sensing)
                    .sum(),
                exchange_time: median(
                    cell.iter()
                        .filter_map(|r| r.report.exchange_time_s)
                        .collect(),
                ),
                sensing_loops: mean(&|r| r.sensing_loops as f64),
                role_changes: mean(&|r| r.role_changes as f64),
                latency: median(
                    cell.iter()
                        .filter_map(|r| r.report.reassignment_latency_s)
                        .collect(),
                ),
                goalkeeper_coverage: mean(&|r| {
                    r.role_coverage.get("goalkeeper").copied().unwrap_or(0.0)
                }),
                lost_fraction: lost as f64 / sent.max(1) as f64,
                scenario,
                loss,
                noise,
            }
        })
        .collect()
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.2}"))
}

/// Returns the per-run CSV.
pub fn runs_csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scenario,loss,noise,seed,completed,violations,violations_with_sensing,steps_crowded,\
         exchange_time_s,sensing_loops,role_changes,reassignment_latency_s,plan_failures,\
         goalkeeper_coverage,messages_sent,messages_lost\n",
    );
    for r in rows {
        let p = &r.report;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{},{}",
            p.scenario,
            r.loss,
            r.noise,
            p.seed,
            p.completed,
            p.violations,
            p.violations_with_sensing,
            p.steps_crowded,
            opt(p.exchange_time_s),
            p.sensing_loops,
            p.role_changes,
            opt(p.reassignment_latency_s),
            p.plan_failures,
            p.role_coverage.get("goalkeeper").copied().unwrap_or(0.0),
            p.messages_sent,
            p.messages_lost
        );
    }
    s
}

/// Returns the per-cell CSV.
pub fn summary_csv(cells: &[Cell]) -> String {
    let mut s = String::from(
        "scenario,loss,noise,runs,distinct_runs,completed,violations,runs_violating,\
         violations_with_sensing,exchange_time_median_s,sensing_loops_mean,role_changes_mean,\
         reassignment_latency_median_s,goalkeeper_coverage_mean,messages_lost_fraction\n",
    );
    for c in cells {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.3},{},{},{},{},{:.2},{:.2},{},{:.3},{:.3}",
            c.scenario,
            c.loss,
            c.noise,
            c.runs,
            c.distinct,
            c.completed,
            c.violations,
            c.runs_violating,
            c.violations_with_sensing,
            opt(c.exchange_time),
            c.sensing_loops,
            c.role_changes,
            opt(c.latency),
            c.goalkeeper_coverage,
            c.lost_fraction
        );
    }
    s
}

/// Returns the summary as a Markdown table.
pub fn summary_markdown(cells: &[Cell]) -> String {
    let mut s = String::from(
        "| scenario | loss | noise | runs | distinct | completed | violations (runs) | by sensing robots | exchange s (median) | sensing loops | role changes | latency s (median) | goalkeeper coverage |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let dash = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.2}"));
    for c in cells {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.0} % | {} ({}) | {} | {} | {:.1} | {:.1} | {} | {:.0} % |",
            c.scenario,
            c.loss,
            c.noise,
            c.runs,
            c.distinct,
            c.completed * 100.0,
            c.violations,
            c.runs_violating,
            c.violations_with_sensing,
            dash(c.exchange_time),
            c.sensing_loops,
            c.role_changes,
            dash(c.latency),
            c.goalkeeper_coverage * 100.0
        );
    }
    s
}

/// Writes `PREFIX.csv`, `PREFIX-summary.csv`, `PREFIX.svg` and `PREFIX.md` (each whole or not
/// at all: written to a temporary name, then renamed) and returns the Markdown table.
pub fn write_outputs(spec: &SweepSpec, rows: &[Row], prefix: &Path) -> Result<String, SimError> {
    let cells = summarise(rows);
    let table = summary_markdown(&cells);
    let mut title = format!(
        "{} seeds per cell; loss = message loss per message and receiver; noise = --noise level",
        spec.seeds
    );
    let pushes = spec.params.events.ball_push_rate;
    if pushes > 0.0 {
        title += &format!("; the ball pushed {pushes}/s");
    }
    let outputs = [
        ("csv", runs_csv(rows)),
        ("summary.csv", summary_csv(&cells)),
        ("svg", crate::plot::svg(&cells, &title)),
        ("md", table.clone()),
    ];
    for (ext, text) in outputs {
        let name = prefix.file_name().map_or_else(
            || "experiment".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let file = if ext == "summary.csv" {
            format!("{name}-summary.csv")
        } else {
            format!("{name}.{ext}")
        };
        let path = prefix.with_file_name(file);
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|e| SimError::Io(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_sweep_summarises_every_cell() {
        let spec = SweepSpec {
            scenarios: vec!["exchange".into()],
            losses: vec![0.0, 0.3],
            noises: vec![0.05],
            seeds: 2,
            params: Params::default(),
            library: None,
            jobs: 2,
        };
        let rows = run(&spec, |_, _| {}).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!(rows[3].report.seed, 2);
        assert_eq!(rows[3].loss, 0.3);
        let cells = summarise(&rows);
        assert_eq!(cells.len(), 2);
        assert_eq!(cells[1].runs, 2);
        assert!(cells[1].lost_fraction > 0.15, "{}", cells[1].lost_fraction);
        assert_eq!(cells[0].lost_fraction, 0.0);
        assert_eq!(runs_csv(&rows).lines().count(), 5);
        assert_eq!(summary_markdown(&cells).lines().count(), 4);
    }

    #[test]
    fn medians() {
        assert_eq!(median(vec![]), None);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
    }
}
