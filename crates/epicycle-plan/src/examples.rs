//! Small tasks built by hand, for tests and documentation, without the PDDL front end.

use epicycle_task::{Action, Condition, ConditionalEffect, FluentId, Literal, Outcome, Task};

/// Builds a [`Task`] with named fluents and simple actions.
pub struct TaskBuilder {
    task: Task,
}

fn lits(task: &Task, names: &[&str]) -> Vec<Literal> {
    names
        .iter()
        .map(|n| {
            let (positive, name) = match n.strip_prefix('-') {
                Some(rest) => (false, rest),
                None => (true, *n),
            };
            let fluent = task
                .fluent_by_name(&format!("({name})"))
                .unwrap_or_else(|| panic!("no fluent {name}"));
            Literal { fluent, positive }
        })
        .collect()
}

impl TaskBuilder {
    /// Starts a task with fluents `(name)` for each name.
    pub fn new(name: &str, fluents: &[&str]) -> Self {
        TaskBuilder {
            task: Task::new(name, fluents.iter().map(|f| format!("({f})")).collect()),
        }
    }

    fn fluent(&self, name: &str) -> FluentId {
        lits(&self.task, &[name])[0].fluent
    }

    /// Marks fluents known initially: `"p"` true, `"-p"` false. Others start unknown.
    pub fn init(mut self, known: &[&str]) -> Self {
        for l in lits(&self.task, known) {
            self.task.initial.set(l);
        }
        self
    }

    /// Marks fluents non-inertial.
    pub fn non_inertial(mut self, names: &[&str]) -> Self {
        for n in names {
            let f = self.fluent(n);
            self.task.non_inertial.push(f);
        }
        self
    }

    /// Adds an action with a conjunctive precondition and one or more outcomes (each a list of
    /// effect literals), observing `observes`.
    pub fn action(
        mut self,
        name: &str,
        pre: &[&str],
        outcomes: &[&[&str]],
        observes: &[&str],
    ) -> Self {
        let precondition = Condition::all(lits(&self.task, pre));
        let outcomes = if outcomes.is_empty() {
            vec![Outcome::default()]
        } else {
            outcomes
                .iter()
                .map(|eff| Outcome {
                    effects: vec![ConditionalEffect {
                        condition: vec![],
                        literals: lits(&self.task, eff),
                    }],
                })
                .collect()
        };
        let observes = observes.iter().map(|n| self.fluent(n)).collect();
        self.task.actions.push(Action {
            name: format!("({name})"),
            precondition,
            outcomes,
            observes,
            resources: vec![],
        });
        self
    }

    /// Sets a conjunctive goal.
    pub fn goal(mut self, goal: &[&str]) -> Self {
        self.task.goal = Condition::all(lits(&self.task, goal));
        self
    }

    /// Finalizes the task.
    pub fn build(mut self) -> Task {
        self.task.finalize().expect("example tasks are consistent");
        self.task
    }
}

/// The paper's goalkeeper exchange, robot 2's side: go near the area, sense whether it is
/// free (non-inertial: robot 1 may leave at any time), enter, go to the goal position.
pub fn goalkeeper() -> Task {
    TaskBuilder::new(
        "goalkeeper-exchange",
        &["near-area", "area-free", "in-area", "at-goal-pos"],
    )
    .init(&["-near-area", "-in-area", "-at-goal-pos"])
    .non_inertial(&["area-free"])
    .action("go-near-area", &["-in-area"], &[&["near-area"]], &[])
    .action("sense-free-area", &["near-area"], &[], &["area-free"])
    .action(
        "enter-area",
        &["near-area", "area-free"],
        &[&["in-area", "-near-area"]],
        &[],
    )
    .action("go-to-goal-pos", &["in-area"], &[&["at-goal-pos"]], &[])
    .goal(&["at-goal-pos"])
    .build()
}

/// Sensing a fluent nothing can change: the door is open or not, for good. With one door there
/// is no strong plan, and no strong cyclic plan either (looping on the sensing is not fair).
pub fn locked_door() -> Task {
    TaskBuilder::new("locked-door", &["open", "inside"])
        .init(&["-inside"])
        .action("sense-door", &[], &[], &["open"])
        .action("enter", &["open"], &[&["inside"]], &[])
        .goal(&["inside"])
        .build()
}

/// Two doors, each sensed once: a strong conditional plan (the office robot of the TINO
/// papers). The task knows one of them is open.
pub fn two_doors() -> Task {
    let mut task = TaskBuilder::new("two-doors", &["open-a", "open-b", "at-a", "at-b", "inside"])
        .init(&["-at-a", "-at-b", "-inside"])
        .action("go-a", &["-inside"], &[&["at-a", "-at-b"]], &[])
        .action("go-b", &["-inside"], &[&["at-b", "-at-a"]], &[])
        .action("sense-a", &["at-a"], &[], &["open-a"])
        .action("sense-b", &["at-b"], &[], &["open-b"])
        .action("enter-a", &["at-a", "open-a"], &[&["inside"]], &[])
        .action("enter-b", &["at-b", "open-b"], &[&["inside"]], &[])
        .goal(&["inside"])
        .task;
    let (a, b) = (
        task.fluent_by_name("(open-a)").expect("a"),
        task.fluent_by_name("(open-b)").expect("b"),
    );
    task.clauses.push(epicycle_task::Clause {
        literals: vec![Literal::pos(a), Literal::pos(b)],
        kind: epicycle_task::ClauseKind::AtLeastOne,
        validity: None,
    });
    task.finalize().expect("consistent");
    task
}

/// A nondeterministic move that may fail and leave the robot where it was (FOND): strong
/// cyclic, no strong plan.
pub fn slippery() -> Task {
    TaskBuilder::new("slippery", &["at-a", "at-b"])
        .init(&["at-a", "-at-b"])
        .action("move", &["at-a"], &[&["at-b", "-at-a"], &[]], &[])
        .goal(&["at-b"])
        .build()
}

/// A two-road tireworld: the car goes from `a` to `b` to `c`, and a tyre may go flat on every
/// move; a spare lies at `c`, and at `b` when `spare_at_b`. Without the spare at `b`, a flat
/// tyre there is a dead end and no strong cyclic plan exists; with it the plan is strong.
pub fn tireworld(spare_at_b: bool) -> Task {
    TaskBuilder::new(
        "tires",
        &["at-a", "at-b", "at-c", "spare-b", "spare-c", "ok"],
    )
    .init(&[
        "at-a",
        "-at-b",
        "-at-c",
        if spare_at_b { "spare-b" } else { "-spare-b" },
        "spare-c",
        "ok",
    ])
    .action(
        "move-a-b",
        &["at-a", "ok"],
        &[&["at-b", "-at-a"], &["at-b", "-at-a", "-ok"]],
        &[],
    )
    .action(
        "move-b-c",
        &["at-b", "ok"],
        &[&["at-c", "-at-b"], &["at-c", "-at-b", "-ok"]],
        &[],
    )
    .action(
        "change-b",
        &["at-b", "spare-b"],
        &[&["ok", "-spare-b"]],
        &[],
    )
    .action(
        "change-c",
        &["at-c", "spare-c"],
        &[&["ok", "-spare-c"]],
        &[],
    )
    .goal(&["at-c"])
    .build()
}

/// Diagnosis by cases, the CLG benchmarks' medpks in small: the patient has exactly one of the
/// illnesses `0..=n` (0 is health); staining colours stain `k` for illness `k`, inspecting a
/// stain senses it, and medicating illness `k ≥ 1` needs knowing it. The colour depends on the
/// unknown illness, so only reasoning by cases ties a stain to its illness: the knowledge-level
/// search finds no plan, the by-cases search does.
pub fn diagnosis(n: usize) -> Task {
    let names: Vec<String> = (0..=n)
        .map(|k| format!("(ill {k})"))
        .chain((0..=n).map(|k| format!("(stain {k})")))
        .collect();
    let mut task = Task::new(format!("diagnosis-{n}"), names);
    let ill = |k: usize| FluentId(k as u32);
    let stain = |k: usize| FluentId((n + 1 + k) as u32);
    for k in 0..=n {
        task.initial.set(Literal::neg(stain(k)));
    }
    task.clauses.push(epicycle_task::Clause {
        literals: (0..=n).map(|k| Literal::pos(ill(k))).collect(),
        kind: epicycle_task::ClauseKind::ExactlyOne,
        validity: None,
    });
    task.actions.push(Action {
        name: "(stain)".into(),
        precondition: Condition::always(),
        outcomes: vec![Outcome {
            effects: (0..=n)
                .map(|k| ConditionalEffect {
                    condition: vec![Literal::pos(ill(k))],
                    literals: vec![Literal::pos(stain(k))],
                })
                .collect(),
        }],
        observes: vec![],
        resources: vec![],
    });
    for k in 0..=n {
        task.actions.push(Action {
            name: format!("(inspect {k})"),
            precondition: Condition::always(),
            outcomes: vec![Outcome::default()],
            observes: vec![stain(k)],
            resources: vec![],
        });
    }
    for k in 1..=n {
        task.actions.push(Action {
            name: format!("(medicate {k})"),
            precondition: Condition::all(vec![Literal::pos(ill(k))]),
            outcomes: vec![Outcome {
                effects: vec![ConditionalEffect {
                    condition: vec![],
                    literals: vec![Literal::pos(ill(0)), Literal::neg(ill(k))],
                }],
            }],
            observes: vec![],
            resources: vec![],
        });
    }
    task.goal = Condition::all(vec![Literal::pos(ill(0))]);
    task.finalize().expect("consistent");
    task
}
