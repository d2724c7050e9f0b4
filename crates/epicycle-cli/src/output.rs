//! Writing results: to stdout, or atomically to a file; reporting a run its budget stopped.

use crate::exit::{self, Exit};
use epicycle_plan::search::EngineRun;
use epicycle_plan::vocab::OutcomeKind;
use epicycle_task::Exhausted;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

static START: OnceLock<Instant> = OnceLock::new();
static STAGE: AtomicU8 = AtomicU8::new(0);

/// The stages of a run as the watchdog names them when a budget runs out in one.
const STAGES: [&str; 7] = [
    "parsing",
    "lowering",
    "grounding",
    "search",
    "verification",
    "output",
    "re-proof",
];

/// The stages as `solve --stats` names them.
const SPLIT_NAMES: [&str; 7] = [
    "parse",
    "lower",
    "ground",
    "search",
    "verification",
    "output",
    "re-proof",
];

/// When each stage was entered, with the heap in use and the peak resident size then: what
/// `solve --stats` splits the run's time and memory by ([`stage_split`]).
static LOG: Mutex<Vec<(Stage, Instant, u64, u64)>> = Mutex::new(Vec::new());

/// What the run is doing now (the watchdog names it when it has to end the process).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Reading and parsing the files.
    Parse = 0,
    /// Lowering the syntax to the lifted model.
    Lower = 1,
    /// Grounding the model.
    Ground = 2,
    /// Searching for a plan.
    Search = 3,
    /// Verifying a plan.
    Verification = 4,
    /// Rendering and writing the result.
    Output = 5,
    /// Re-proving an `unsolvable` answer (`solve --certify`, `docs/answers.md`).
    Reproof = 6,
}

impl From<epicycle_lang::Stage> for Stage {
    fn from(stage: epicycle_lang::Stage) -> Self {
        match stage {
            epicycle_lang::Stage::Parse => Stage::Parse,
            epicycle_lang::Stage::Lower => Stage::Lower,
            epicycle_lang::Stage::Ground => Stage::Ground,
        }
    }
}

/// Records the stage the run enters.
pub fn enter(stage: Stage) {
    STAGE.store(stage as u8, Ordering::Relaxed);
    let entry = (
        stage,
        Instant::now(),
        epicycle_task::memory_in_use().unwrap_or(0) as u64,
        peak_memory_bytes().unwrap_or(0),
    );
    if let Ok(mut log) = LOG.lock() {
        log.push(entry);
    }
}

/// One stage's share of the run: its name, the wall-clock seconds spent in it, the heap in
/// use when it (last) ended and the peak resident size by then.
struct StageRow {
    stage: Stage,
    seconds: f64,
    heap: u64,
    peak: u64,
}

/// The stages in the order first entered, up to now: parsing counted from the process start,
/// and a stage entered twice adds up.
fn stage_rows() -> Vec<StageRow> {
    let Ok(log) = LOG.lock() else {
        return Vec::new();
    };
    let now = (
        Instant::now(),
        epicycle_task::memory_in_use().unwrap_or(0) as u64,
        peak_memory_bytes().unwrap_or(0),
    );
    let mut rows: Vec<StageRow> = Vec::new();
    for (i, &(stage, at, ..)) in log.iter().enumerate() {
        let (end, heap, peak) = log.get(i + 1).map_or(now, |&(_, at, h, p)| (at, h, p));
        let begin = match (i, START.get()) {
            (0, Some(&start)) => start,
            _ => at,
        };
        let seconds = end.saturating_duration_since(begin).as_secs_f64();
        match rows.iter_mut().find(|r| r.stage == stage) {
            Some(row) => {
                row.seconds += seconds;
                (row.heap, row.peak) = (heap, peak);
            }
            None => rows.push(StageRow {
                stage,
                seconds,
                heap,
                peak,
            }),
        }
    }
    rows
}

/// Where the run's time and memory went, one line per stage in the order first entered: the
/// wall-clock time spent in it, the heap in use when it ended and the peak resident size by
/// then. After the search's line, one indented line per engine the portfolio ran (`runs`, in
/// run order): its time, how it ended and the states it expanded.
pub fn stage_split(runs: &[EngineRun]) -> String {
    let mut out = String::new();
    for row in stage_rows() {
        out += &format!(
            "stage {}: {:.3} s, heap {} at its end, peak resident {}\n",
            SPLIT_NAMES[row.stage as usize],
            row.seconds,
            mib(row.heap),
            mib(row.peak)
        );
        if row.stage == Stage::Search {
            for run in runs {
                out += &format!(
                    "  engine {}: {:.3} s, {}, {} expanded\n",
                    run.engine,
                    run.elapsed.as_secs_f64(),
                    run.end.name(),
                    run.expanded
                );
            }
        }
    }
    out
}

/// The longest stretches between two budget checks (`solve --stats`), the five longest, each
/// with the call sites that began and ended it, then the stretch in which the budget ran out
/// and the one from the last check to here: where a run that overstays its limit spends the
/// time no check sees.
pub fn check_gaps_text() -> String {
    if !epicycle_task::recording_check_gaps() {
        return String::new();
    }
    let last = epicycle_task::last_gap();
    let line = |what: &str, gap: &epicycle_task::CheckGap| {
        format!(
            "{what}: {:.3} s, {}:{} to {}:{} ({} checks there)\n",
            gap.length.as_secs_f64(),
            gap.from.file(),
            gap.from.line(),
            gap.to.file(),
            gap.to.line(),
            gap.checks
        )
    };
    let mut out = String::new();
    for gap in epicycle_task::check_gaps().iter().take(5) {
        out += &line("longest unchecked", gap);
    }
    if let Some(gap) = epicycle_task::first_stop_gap() {
        out += &line("unchecked until the budget ran out", &gap);
    }
    if let Some(gap) = last {
        out += &line("unchecked since the last check", &gap);
    }
    out
}

/// [`stage_split`] so far, for the JSON summary: the stages as a list of objects, and the
/// engines the portfolio ran as another.
pub fn stage_split_json(runs: &[EngineRun]) -> (serde_json::Value, serde_json::Value) {
    let stages = stage_rows()
        .iter()
        .map(|row| {
            serde_json::json!({
                "stage": SPLIT_NAMES[row.stage as usize],
                "seconds": row.seconds,
                "heap_bytes": row.heap,
                "peak_memory_bytes": row.peak,
            })
        })
        .collect();
    (stages, engine_runs_json(runs))
}

/// The engines the portfolio ran, in run order, as a JSON list.
fn engine_runs_json(runs: &[EngineRun]) -> serde_json::Value {
    runs.iter().map(EngineRun::to_json).collect()
}

/// The stage the run is in.
pub fn stage() -> &'static str {
    STAGES[usize::from(STAGE.load(Ordering::Relaxed)).min(STAGES.len() - 1)]
}

/// Records the process start (`main` calls it first).
pub fn set_start(start: Instant) {
    let _ = START.set(start);
}

/// Wall-clock time since the process started.
pub fn since_start() -> Duration {
    START.get().map_or(Duration::ZERO, Instant::elapsed)
}

/// The summary word and exit code of a budget that ran out.
pub fn exhausted(reason: Exhausted) -> (&'static str, Exit) {
    let outcome = OutcomeKind::exhausted(reason);
    (outcome.name(), outcome.exit_code().into())
}

/// Reports a run its budget stopped before the search (or after it, while writing): the
/// outcome, the stage, `progress` (what the stage had done) and the time and memory used.
pub fn report_stop(reason: Exhausted, stage: &str, progress: &str, json: bool) -> Exit {
    let (outcome, code) = exhausted(reason);
    let peak = peak_memory_bytes().unwrap_or(0);
    let seconds = since_start().as_secs_f64();
    if json {
        let v = serde_json::json!({
            "outcome": outcome,
            "stage": stage,
            "progress": progress,
            "seconds": seconds,
            "total_seconds": seconds,
            "heap_bytes": epicycle_task::memory_in_use(),
            "peak_memory_bytes": peak,
        });
        eprintln!("{v}");
    } else {
        eprintln!(
            "{outcome} during {stage}: {progress}, {seconds:.3} s, peak memory {}",
            mib(peak)
        );
    }
    code
}

/// Writes `text` to stdout, or to `path`: a regular file (or a new one) atomically — a
/// temporary file in the same directory renamed over it, so a reader never sees half a plan —
/// and anything else (a FIFO, `/dev/stdout`, a terminal) by streaming into it, never replacing
/// it. A directory is refused.
pub fn emit(text: &str, path: Option<&Path>) -> std::io::Result<()> {
    let Some(path) = path else {
        let mut out = std::io::stdout().lock();
        out.write_all(text.as_bytes())?;
        return out.flush();
    };
    let special = path.starts_with("/dev") || path.starts_with("/proc");
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a directory; name a file",
        )),
        Ok(m) if special || !m.is_file() => {
            let mut out = std::fs::OpenOptions::new().write(true).open(path)?;
            out.write_all(text.as_bytes())?;
            out.flush()
        }
        // A symbolic link to a file: replace the file, keep the link.
        Ok(_) => write_atomically(&std::fs::canonicalize(path)?, text),
        Err(_) => write_atomically(path, text),
    }
}

fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let written = (|| {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        file.write_all(text.as_bytes())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// The exit for a failed write of `what`: quiet 141 when the reader closed the pipe, else an
/// input error naming the destination.
pub fn write_failed(e: &std::io::Error, what: &str, path: Option<&Path>) -> Exit {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        return exit::BROKEN_PIPE;
    }
    match path {
        Some(p) => eprintln!("error: cannot write {what} to {}: {e}", p.display()),
        None => eprintln!("error: cannot write {what}: {e}"),
    }
    exit::INPUT_ERROR
}

/// Returns the peak resident memory of this process in bytes, where the OS reports it.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Formats bytes as MiB with one decimal.
pub fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1024.0 * 1024.0))
}
