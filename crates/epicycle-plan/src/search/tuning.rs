//! The engines' tuning constants, in one place, with the reasons for their defaults.

use crate::heuristics::{Heuristic, MakeHeuristic};
use epicycle_task::Task;
use std::time::Duration;

/// Tuning constants of the engines. [`Tuning::default`] is what `epicycle solve`, the Python
/// package and the UP engine run with; the benchmark figures of `docs/performance.md` are of
/// these values.
#[derive(Clone, Debug)]
pub struct Tuning {
    /// Builds the heuristic every engine evaluates states with. Default: h-add / h-FF on the
    /// all-outcomes determinisation ([`crate::heuristics::AdditiveHeuristic`]), the only one so
    /// far; its dead ends are proofs, which the engines' `unsolvable` answers rely on.
    pub heuristic: MakeHeuristic,
    /// Budget checks between two memory checks and progress reports of the knowledge-level
    /// engines. Default 256: the graph's size estimate walks a few vectors, cheap but not free,
    /// and a few hundred expansions overshoot a memory cap by little.
    pub memory_check_every: u32,
    /// Budget checks between two progress reports of the by-cases search (it checks memory at
    /// every one, its estimate being a counter). Default 64: a belief expansion is costlier than
    /// a state's, so fewer checks fall in a second.
    pub cases_progress_every: u32,
    /// Least time between two progress reports. Default 1 s: a terminal line that updates about
    /// once a second (the CLI prints every tenth to a log).
    pub progress_interval: Duration,
    /// At most this many steps are enumerated per state when actions run in parallel; beyond,
    /// the search answers `incomplete` rather than `unsolvable`. Default 100 000: eight-way
    /// parallel steps of a few dozen actions stay in memory.
    pub max_steps_per_state: usize,
    /// The explicit search labels its graph first after this many expansions, then whenever it
    /// has grown by a quarter (and at least this many more). Default 64: labelling costs a pass
    /// over the graph, and growing by a quarter keeps the total linear.
    pub label_every: usize,
    /// Under `auto`, the explicit search keeps looking for a strong plan after finding a strong
    /// cyclic one until it has expanded twice as many states as then, plus this. Default 256:
    /// small problems get a strong plan or a proof there is none, large ones stay fast.
    pub strong_extra_expansions: usize,
    /// Under `auto`, a policy engine that found a cyclic policy looks for a strong plan in the
    /// whole reachable graph for the work the policy took divided by this (clamped to
    /// `strong_retry_min_work..=strong_retry_max_work`, at most `strong_retry_expansions`
    /// expansions). Work is counted, not timed ([`Search::work`](super::space::Search::work):
    /// successors computed plus [`WORK_PER_EVALUATION`] per heuristic evaluation), so that
    /// identical runs make identical retries and give identical plans and counts; it was a
    /// quarter of the policy's wall-clock time, which the machine's load changed. Default a
    /// quarter, 10 000 to 400 000 units (a cost per unit that varies by domain, up to 5 times),
    /// 20 000 expansions: small problems get a proof; with the whole time the policy took, the
    /// wide first-responders states doubled the run and filled 4 GiB.
    pub strong_retry_divisor: u32,
    /// See `strong_retry_divisor`.
    pub strong_retry_min_work: u64,
    /// See `strong_retry_divisor`.
    pub strong_retry_max_work: u64,
    /// A backstop in time for the retry (a share of the budget, CPU time under `--clock cpu`):
    /// the one decision of the policy engines that depends on time, reached only where the
    /// retry's work takes longer than this. Default 4 s, twice what the work bound takes on
    /// first-responders.
    pub strong_retry_max: Duration,
    /// See `strong_retry_divisor`.
    pub strong_retry_expansions: usize,
    /// How many pops the weak searches' preferred open list gets ahead after progress to a
    /// lower heuristic value. Default 1000, Fast Downward's.
    pub preferred_boost: i64,
    /// The by-cases search takes tasks with at most this many initial worlds. Default
    /// [`super::cases::MAX_WORLDS`] (4096): every world is a bitset and evaluated once, and
    /// beliefs of thousands of worlds are sorted lists; more would crowd out the memory cap.
    pub max_worlds: usize,
    /// The by-cases search cuts paths deeper than this (and then gives no proof of
    /// unsolvability). Default 100 000: far beyond any plan found so far, within the stack.
    pub max_depth: u32,
    /// The by-cases search thread's stack. Default 256 MiB: over 2 KiB per level of
    /// `max_depth` (a level takes a few hundred bytes; only the pages used are touched).
    pub stack_bytes: usize,
    /// The by-cases heuristic's extra cost per world beyond the first, so that steps that tell
    /// worlds apart come first. Default 2.
    pub world_bonus: u32,
    /// The depth-first policy search (`search/depth_first.rs`) bounds steps from the initial
    /// state plus the heuristic estimate by at most this, and gives up beyond. Default 1000:
    /// far beyond the plans of the FOND suites, and a recursion of that depth stays within a
    /// thread's default stack.
    pub depth_first_max_depth: u32,
}

/// The work units one heuristic evaluation counts for, against one successor computed (see
/// [`Tuning::strong_retry_divisor`]): an h-add evaluation explores the whole relaxation, a
/// successor copies one state and applies one outcome.
pub const WORK_PER_EVALUATION: u64 = 16;

fn additive(task: &Task) -> Box<dyn Heuristic> {
    Box::new(crate::heuristics::AdditiveHeuristic::new(task))
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning {
            heuristic: additive,
            memory_check_every: 256,
            cases_progress_every: 64,
            progress_interval: Duration::from_secs(1),
            max_steps_per_state: 100_000,
            label_every: 64,
            strong_extra_expansions: 256,
            strong_retry_divisor: 4,
            strong_retry_min_work: 10_000,
            strong_retry_max_work: 400_000,
            strong_retry_max: Duration::from_secs(4),
            strong_retry_expansions: 20_000,
            preferred_boost: 1000,
            max_worlds: super::cases::MAX_WORLDS,
            max_depth: 100_000,
            stack_bytes: 256 << 20,
            world_bonus: 2,
            depth_first_max_depth: 1000,
        }
    }
}
