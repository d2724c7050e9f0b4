"""`EpicycleEngine`: epicycle as a Unified Planning one-shot planner and plan validator.

`ground` refuses a problem outside the supported kind (feature by feature), translates the
rest to PDDL (`_translate`) and grounds it with the native `epicycle.ground_str`; `solve`
searches with `epicycle.solve` (in Rust) and reads the plan graph back (`_plans`); `validate`
runs a UP plan in every initial world (`_validate`). Plans returned:

* `Problem` (classical) → `SequentialPlan`;
* `ContingentProblem` with an acyclic plan (strong, or weak) → `ContingentPlan`;
* a plan with a loop (strong cyclic) → status `SOLVED_SATISFICING`, `plan` None, a WARNING
  log message saying so, and the plan in `result.policy` (a `PlanPolicy`),
  `result.native_plan` and `result.metrics["epicycle_plan_json"]`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import IO, Any, Callable, Literal

import unified_planning as up
from unified_planning.engines import (
    Credits,
    Engine,
    FailedValidationReason,
    LogLevel,
    LogMessage,
    PlanGenerationResult,
    PlanGenerationResultStatus,
    ValidationResult,
    ValidationResultStatus,
)
from unified_planning.engines.mixins import OneshotPlannerMixin, PlanValidatorMixin
from unified_planning.engines.mixins.oneshot_planner import OptimalityGuarantee
from unified_planning.exceptions import UPUnsupportedProblemTypeError
from unified_planning.model import ProblemKind
from unified_planning.model.problem_kind_versioning import LATEST_PROBLEM_KIND_VERSION

import epicycle

from ._compat import ContingentProblem
from . import _plans, _translate, _validate

Status = PlanGenerationResultStatus

Guarantee = Literal["auto", "strong", "strong-cyclic", "weak"]
# The accepted values: "auto" and the words of epicycle.Guarantee (the Literal above types them).
GUARANTEES = ("auto", *(g.value for g in epicycle.Guarantee))

_CREDITS = Credits(
    name="epicycle",
    author="the epicycle developers",
    contact="https://github.com/epicycle-robotics/epicycle/issues",
    website="https://github.com/epicycle-robotics/epicycle",
    license="MIT OR Apache-2.0",
    short_description="Planning with sensing: strong and strong cyclic plans over knowledge states.",
    long_description=(
        "epicycle plans over what the robot knows (known true / known false / unknown), "
        "with sensing actions and initial uncertainty, finding strong, strong cyclic and "
        "weak plans; the search is in Rust."
    ),
)


@dataclass
class EpicyclePlanGenerationResult(PlanGenerationResult):  # type: ignore[misc]
    """A `PlanGenerationResult` that also carries epicycle's own plan.

    `native_plan` is the `epicycle.Plan` graph (None without a plan) and `native_task` the
    ground `epicycle.Task` it solves (for `epicycle.verify(result.native_task,
    result.native_plan)`); `policy` walks the plan one step at a time and works for every
    plan, loops included.
    """

    native_plan: Any = field(default=None)
    native_task: Any = field(default=None)
    policy: _plans.PlanPolicy | None = field(default=None)


class EpicycleEngine(Engine, OneshotPlannerMixin, PlanValidatorMixin):  # type: ignore[misc]
    """The epicycle planner behind UP's `OneshotPlanner`, and a `PlanValidator`.

    As a validator (`PlanValidator(name="epicycle")`) it runs a `ContingentPlan` or a
    `SequentialPlan` in every initial world of a problem of the supported kind.

    Parameters (`OneshotPlanner(name="epicycle", params={...})`):

    * `guarantee`: `"auto"` (strong if one exists, else strong cyclic; the default),
      `"strong"`, `"strong-cyclic"` or `"weak"`;
    * `memory_limit_mb`: give up when the search holds this many MiB;
    * `optimal`: look for the plan with the fewest worst-case steps (explores the whole
      reachable graph).
    """

    def __init__(
        self,
        guarantee: Guarantee = "auto",
        memory_limit_mb: int | None = None,
        optimal: Any = False,
        **kwargs: Any,
    ):
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        if guarantee not in GUARANTEES:
            raise up.exceptions.UPValueError(
                f"guarantee must be one of {', '.join(GUARANTEES)}, not {guarantee!r}"
            )
        if kwargs:
            raise up.exceptions.UPValueError(
                f"unknown epicycle parameters: {', '.join(sorted(kwargs))}"
            )
        self._guarantee = guarantee
        self._memory_limit_mb = (
            None if memory_limit_mb is None else int(memory_limit_mb)
        )
        self._optimal = optimal in (True, "true", "True", "1", 1)

    @property
    def name(self) -> str:
        return "epicycle"

    @staticmethod
    def supported_kind() -> ProblemKind:
        """Returns the problem kind the translation handles (each feature is tested)."""
        kind = ProblemKind(version=LATEST_PROBLEM_KIND_VERSION)
        kind.set_problem_class("ACTION_BASED")
        kind.set_problem_class("CONTINGENT")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_conditions_kind("NEGATIVE_CONDITIONS")
        kind.set_conditions_kind("DISJUNCTIVE_CONDITIONS")
        kind.set_conditions_kind("EQUALITIES")
        kind.set_conditions_kind("EXISTENTIAL_CONDITIONS")
        kind.set_conditions_kind("UNIVERSAL_CONDITIONS")
        kind.set_effects_kind("CONDITIONAL_EFFECTS")
        kind.set_effects_kind("FORALL_EFFECTS")
        kind.set_effects_kind("FLUENTS_IN_BOOLEAN_ASSIGNMENTS")
        kind.set_initial_state("UNDEFINED_INITIAL_SYMBOLIC")
        # Any plan is a valid plan for a plan-length metric; the status says SATISFICING.
        kind.set_quality_metrics("PLAN_LENGTH")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return bool(problem_kind <= EpicycleEngine.supported_kind())

    @staticmethod
    def supports_plan(plan_kind: up.plans.PlanKind) -> bool:
        return plan_kind in (
            up.plans.PlanKind.SEQUENTIAL_PLAN,
            up.plans.PlanKind.CONTINGENT_PLAN,
        )

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        return bool(optimality_guarantee == OptimalityGuarantee.SATISFICING)

    @staticmethod
    def get_credits(**kwargs: Any) -> Credits | None:
        return _CREDITS

    def _solve(
        self,
        problem: up.model.AbstractProblem,
        heuristic: Callable[[up.model.state.State], float | None] | None = None,
        timeout: float | None = None,
        output_stream: IO[str] | None = None,
    ) -> PlanGenerationResult:
        log: list[LogMessage] = []
        if heuristic is not None:
            log.append(
                LogMessage(LogLevel.WARNING, "epicycle ignores the given heuristic")
            )
        try:
            return self._solve_supported(problem, timeout, output_stream, log)
        except Exception as error:  # noqa: BLE001 - UP's convention: a status, not a raise
            return self._result(
                Status.INTERNAL_ERROR,
                log,
                f"epicycle failed on the problem: {type(error).__name__}: {error}",
            )

    def _solve_supported(
        self,
        problem: up.model.AbstractProblem,
        timeout: float | None,
        output_stream: IO[str] | None,
        log: list[LogMessage],
    ) -> EpicyclePlanGenerationResult:
        started = time.perf_counter()
        grounded = ground(problem)
        if isinstance(grounded, Refusal):
            return self._result(grounded.status, log, grounded.message)
        translation, task = grounded
        native = epicycle.solve(
            task,
            guarantee=self._guarantee,
            # The limit covers the translation too; reading the plan back is not bounded.
            time_limit=None
            if timeout is None
            else max(0.0, timeout - (time.perf_counter() - started)),
            memory_limit_mb=self._memory_limit_mb,
            optimal=self._optimal,
        )
        seconds = time.perf_counter() - started
        metrics = {"engine_internal_time": f"{seconds:.6f}"}
        status = epicycle.Outcome(native.status)
        if output_stream is not None:
            output_stream.write(f"epicycle: {status} in {seconds:.3f} s\n")
        if status is not epicycle.Outcome.SOLVED or native.plan is None:
            return self._no_plan(status, translation, log, metrics)
        assert isinstance(problem, up.model.Problem)  # ground() refuses the others
        result = self._with_plan(problem, native.plan, translation, log, metrics)
        result.native_task = task
        return result

    def _validate(
        self, problem: up.model.AbstractProblem, plan: up.plans.Plan
    ) -> ValidationResult:
        """Runs `plan` in every initial world: VALID, INVALID (the log names the world and
        the step) or UNKNOWN (a problem or plan outside what the check handles)."""
        Valid = ValidationResultStatus

        def answer(
            status: ValidationResultStatus,
            message: str,
            reason: FailedValidationReason | None = None,
            action: up.plans.ActionInstance | None = None,
        ) -> ValidationResult:
            level = LogLevel.INFO if status == Valid.VALID else LogLevel.WARNING
            return ValidationResult(
                status,
                self.name,
                [LogMessage(level, message)],
                reason=reason,
                inapplicable_action=action,
            )

        try:
            if not self.supports_plan(plan.kind):
                return answer(Valid.UNKNOWN, f"epicycle does not check a {plan.kind.name}")
            grounded = ground(problem)
            if isinstance(grounded, Refusal):
                if grounded.status == Status.UNSOLVABLE_PROVEN:
                    # No initial world at all: every plan holds in each of them.
                    return answer(Valid.VALID, grounded.message)
                return answer(Valid.UNKNOWN, grounded.message)
            translation, task = grounded
            assert isinstance(problem, up.model.Problem)
            verdict = _validate.check(problem, translation, task, plan)
        except _validate.NotCheckable as error:
            return answer(Valid.UNKNOWN, f"epicycle cannot check this plan: {error}")
        except Exception as error:  # noqa: BLE001 - a status, not a raise
            return answer(
                Valid.UNKNOWN,
                f"epicycle failed checking the plan: {type(error).__name__}: {error}",
            )
        if verdict.valid:
            return answer(Valid.VALID, verdict.message)
        if verdict.inapplicable is not None:
            return answer(
                Valid.INVALID,
                verdict.message,
                FailedValidationReason.INAPPLICABLE_ACTION,
                verdict.inapplicable,
            )
        reason = FailedValidationReason.UNSATISFIED_GOALS if verdict.goal_failed else None
        return answer(Valid.INVALID, verdict.message, reason)

    def _with_plan(
        self,
        problem: up.model.Problem,
        native_plan: Any,
        translation: _translate.Translation,
        log: list[LogMessage],
        metrics: dict[str, str],
    ) -> EpicyclePlanGenerationResult:
        graph = _plans.PlanGraph(native_plan.to_json(), translation)
        policy = _plans.PlanPolicy(graph)
        metrics["guarantee"] = graph.guarantee
        metrics["plan_nodes"] = str(len(graph.nodes))
        metrics["epicycle_plan_json"] = graph.json
        # `optimal` minimises worst-case steps, not a UP quality metric: still satisficing.
        status = Status.SOLVED_SATISFICING
        if self._optimal:
            metrics["fewest_worst_case_steps"] = "true"
        if graph.has_cycle():
            log.append(
                LogMessage(
                    LogLevel.WARNING,
                    "epicycle found a strong cyclic plan: it loops, and unified-planning 1.3.0 "
                    "has no plan class that can hold a loop and no action-selector interface, "
                    "so result.plan is None. Execute result.policy (get_action / update), or "
                    "read result.native_plan or result.metrics['epicycle_plan_json'].",
                )
            )
            return EpicyclePlanGenerationResult(
                status,
                None,
                self.name,
                metrics,
                log,
                native_plan=native_plan,
                policy=policy,
            )
        if graph.guarantee == "weak":
            log.append(
                LogMessage(
                    LogLevel.WARNING,
                    "weak plan: some observations have no branch; a run reaching one is not "
                    "guaranteed to reach the goal",
                )
            )
        if isinstance(problem, ContingentProblem):
            plan: up.plans.Plan = _plans.to_contingent_plan(graph)
        else:
            plan = _plans.to_sequential_plan(graph)
        return EpicyclePlanGenerationResult(
            status,
            plan,
            self.name,
            metrics,
            log,
            native_plan=native_plan,
            policy=policy,
        )

    def _no_plan(
        self,
        status: epicycle.Outcome,
        translation: _translate.Translation,
        log: list[LogMessage],
        metrics: dict[str, str],
    ) -> EpicyclePlanGenerationResult:
        if status is epicycle.Outcome.UNSOLVABLE:
            # epicycle says unsolvable only with a proof for the possible-worlds reading too:
            # over knowledge states where that level is exact, else by exhausting the sets of
            # possible worlds (reasoning by cases); otherwise it says incomplete.
            return self._result(Status.UNSOLVABLE_PROVEN, log, None, metrics)
        if status is epicycle.Outcome.INCOMPLETE and translation.uncertain:
            log.append(
                LogMessage(
                    LogLevel.INFO,
                    "no plan over knowledge states, and reasoning by cases does not apply "
                    "(a nondeterministic task or too many initial worlds): no proof",
                )
            )
        # UP keeps its own statuses; ours map onto them here, and only here.
        mapped = {
            epicycle.Outcome.TIMEOUT: Status.TIMEOUT,
            epicycle.Outcome.OUT_OF_MEMORY: Status.MEMOUT,
            epicycle.Outcome.INCOMPLETE: Status.UNSOLVABLE_INCOMPLETELY,
        }.get(status, Status.INTERNAL_ERROR)
        return self._result(mapped, log, f"epicycle: {status}", metrics)

    def _result(
        self,
        status: PlanGenerationResultStatus,
        log: list[LogMessage],
        message: str | None,
        metrics: dict[str, str] | None = None,
    ) -> EpicyclePlanGenerationResult:
        if message is not None:
            level = LogLevel.ERROR if status == Status.INTERNAL_ERROR else LogLevel.INFO
            log.append(LogMessage(level, message))
        return EpicyclePlanGenerationResult(status, None, self.name, metrics, log)


@dataclass(frozen=True)
class Refusal:
    """Why a problem is not solved or checked: the UP status to report and the log message."""

    status: PlanGenerationResultStatus
    message: str


def unsupported_features(
    problem: up.model.AbstractProblem, kind: ProblemKind | None = None
) -> list[str]:
    """Returns the features of `problem`'s kind (or `kind`) outside the supported kind."""
    supported = set(EpicycleEngine.supported_kind().features)
    return sorted(set((kind or problem.kind).features) - supported)


def ground(
    problem: up.model.AbstractProblem,
) -> tuple[_translate.Translation, epicycle.Task] | Refusal:
    """Returns the translation and ground task of a supported problem, or why not.

    The kind is checked first, feature by feature: a problem with any feature the
    translation does not handle is refused as a whole, never solved with that part dropped.
    """
    if not isinstance(problem, up.model.Problem):
        return Refusal(
            Status.UNSUPPORTED_PROBLEM,
            f"epicycle solves Problem and ContingentProblem only, not {type(problem).__name__}",
        )
    kind = problem.kind
    features = unsupported_features(problem, kind)
    if features:
        return Refusal(
            Status.UNSUPPORTED_PROBLEM,
            "epicycle does not support these features of the problem: "
            + ", ".join(features),
        )
    try:
        translation = _translate.translate(problem, kind)
    except (UPUnsupportedProblemTypeError, up.exceptions.UPTypeError) as error:
        return Refusal(Status.UNSUPPORTED_PROBLEM, f"cannot translate the problem: {error}")
    except up.exceptions.UPProblemDefinitionError as error:
        # PDDLWriter's word for a construct PDDL cannot express.
        return Refusal(Status.UNSUPPORTED_PROBLEM, f"cannot write the problem: {error}")
    try:
        task = epicycle.ground_str(
            translation.domain_text,
            translation.problem_text,
            domain_name="domain.pddl",
            problem_name="problem.pddl",
        )
    except epicycle.UnsupportedError as error:
        return Refusal(Status.UNSUPPORTED_PROBLEM, f"epicycle: {error}")
    except epicycle.EpicycleError as error:
        codes = {_code(d) for d in getattr(error, "diagnostics", []) or []}
        if "E0302" in codes:
            return Refusal(
                Status.UNSOLVABLE_PROVEN,
                "no initial state satisfies the initial constraints",
            )
        return Refusal(
            Status.INTERNAL_ERROR, f"epicycle rejected the translated PDDL: {error}"
        )
    return translation, task


def _code(diagnostic: Any) -> str | None:
    if isinstance(diagnostic, dict):
        return diagnostic.get("code")
    return getattr(diagnostic, "code", None)
