//! The scenarios of the seed paper's experiment, as data: each one's robots, ball, duration and
//! purpose. The simulation loop and the judge read these fields; no code matches a scenario's
//! name (a new scenario is a new row).

/// Where a robot starts, before the seed's spread ([`Start`](crate::params::Start)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Place {
    /// The goalkeeper's position in the own goal area.
    GoalPosition,
    /// A point of the field, metres (origin at the centre, the own goal at negative x).
    At(f64, f64),
}

/// One robot of a scenario's set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotSpec {
    /// Its number.
    pub id: u16,
    /// Its nominal start.
    pub place: Place,
    /// Factor on its walking speed (a slow goalkeeper leaves its area late).
    pub speed_factor: f64,
    /// It cannot leave the goal area.
    pub confined: bool,
    /// It runs the baseline goalkeeper plan, without `sense-free-area`.
    pub without_sensing: bool,
    /// The first time it gets this role it runs this plan instead of the role's own
    /// (`("attacker", "attacker-pass")`: pass to a teammate first).
    pub opening: Option<(&'static str, &'static str)>,
}

impl RobotSpec {
    const fn new(id: u16, place: Place) -> Self {
        RobotSpec {
            id,
            place,
            speed_factor: 1.0,
            confined: false,
            without_sensing: false,
            opening: None,
        }
    }
}

/// What a scenario must achieve to count as completed, with the robots it is about.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Purpose {
    /// The goalkeeper exchange: `old` becomes attacker after the ball is placed, then `new`
    /// reaches the goal position as goalkeeper.
    Exchange {
        /// The goalkeeper at the start.
        old: u16,
        /// The robot that takes the goalkeeper role.
        new: u16,
    },
    /// After `passer`'s first kick as attacker, `receiver` becomes attacker and kicks, and
    /// `passer` is back at the goal position as goalkeeper.
    PassBack {
        /// The robot that passes.
        passer: u16,
        /// The robot passed to.
        receiver: u16,
    },
    /// `stuck`'s attacker plan fails; `helper` takes the attacker role and kicks, and at the end
    /// `helper` is attacker and `stuck` goalkeeper.
    Stuck {
        /// The robot that cannot leave the area.
        stuck: u16,
        /// The robot that takes over the attack.
        helper: u16,
    },
    /// `offender` violates and is removed; one of `covers` reaches the goal position as
    /// goalkeeper before the penalty ends, and `offender` is back on the field with a role.
    Removal {
        /// The robot that violates the rule.
        offender: u16,
        /// The robots that may cover its role.
        covers: [u16; 2],
    },
}

/// One scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Its name (`epicycle sim --scenario NAME`).
    pub name: &'static str,
    /// Its set-up and purpose in one line.
    pub description: &'static str,
    /// The robots.
    pub robots: &'static [RobotSpec],
    /// Where the ball lies before it is placed, metres.
    pub ball: (f64, f64),
    /// Where the ball is placed (the experimenter's hand), relative to the first robot wherever
    /// it is then; the time and the exact offset are drawn from the seed.
    pub ball_drop: (f64, f64),
    /// Simulated seconds the scenario runs.
    pub duration: f64,
    /// When it counts as completed.
    pub purpose: Purpose,
}

/// The goalkeeper of the paper's Fig. 3a, slow to leave (robot 2 must wait for it).
const SLOW_GOALIE: RobotSpec = RobotSpec {
    speed_factor: 0.35,
    ..RobotSpec::new(1, Place::GoalPosition)
};
const SECOND: RobotSpec = RobotSpec::new(2, Place::At(-0.7, -0.9));
const EXCHANGE: Purpose = Purpose::Exchange { old: 1, new: 2 };

/// Every scenario, in the order of the seed paper.
pub const TABLE: [Scenario; 5] = [
    Scenario {
        name: "exchange",
        description: "goalkeeper exchange: robot 1 clears the ball and becomes attacker; robot 2 becomes goalkeeper and enters the area only after sensing it free",
        robots: &[SLOW_GOALIE, SECOND],
        ball: (0.4, -0.7),
        ball_drop: (0.3, 0.15),
        duration: 30.0,
        purpose: EXCHANGE,
    },
    Scenario {
        name: "exchange-no-sensing",
        description: "baseline: as exchange, but robot 2 enters the area without sensing (violates the two-defender rule)",
        robots: &[
            SLOW_GOALIE,
            RobotSpec {
                without_sensing: true,
                ..SECOND
            },
        ],
        ball: (0.4, -0.7),
        ball_drop: (0.3, 0.15),
        duration: 30.0,
        purpose: EXCHANGE,
    },
    Scenario {
        name: "pass-back",
        description: "robot 1 passes the ball to robot 2 (a planned pass whose arrival it observes), robot 2 becomes attacker; robot 1 returns to goal",
        robots: &[
            RobotSpec {
                opening: Some(("attacker", "attacker-pass")),
                ..RobotSpec::new(1, Place::GoalPosition)
            },
            RobotSpec::new(2, Place::At(-0.3, 0.9)),
        ],
        // Before it is placed the ball lies nearer robot 2, as in `exchange`: robot 1 starts as
        // goalkeeper (the paper's initial roles), not as an attacker walking out to a ball no
        // one is near.
        ball: (0.3, 0.5),
        ball_drop: (0.3, 0.15),
        duration: 30.0,
        purpose: Purpose::PassBack {
            passer: 1,
            receiver: 2,
        },
    },
    Scenario {
        name: "stuck",
        description: "robot 1 cannot leave the area: its attacker plan fails, robot 2 takes the attacker role, robot 1 returns to goal",
        robots: &[
            RobotSpec {
                confined: true,
                ..RobotSpec::new(1, Place::GoalPosition)
            },
            SECOND,
        ],
        ball: (0.4, -0.7),
        ball_drop: (0.3, 0.15),
        duration: 40.0,
        purpose: Purpose::Stuck {
            stuck: 1,
            helper: 2,
        },
    },
    Scenario {
        name: "removal",
        description: "three robots: robot 2 violates and is removed for the penalty; robot 3 takes the goalkeeper role; robot 2 rejoins",
        robots: &[
            SLOW_GOALIE,
            RobotSpec {
                without_sensing: true,
                ..SECOND
            },
            RobotSpec::new(3, Place::At(0.3, -1.0)),
        ],
        ball: (0.6, -0.7),
        ball_drop: (0.3, 0.15),
        duration: 50.0,
        // Robot 3 covers in the paper's run; with start positions drawn from the seed robot 1
        // is sometimes the nearer one.
        purpose: Purpose::Removal {
            offender: 2,
            covers: [3, 1],
        },
    },
];

/// The scenarios' names, in the order of [`TABLE`].
pub const SCENARIOS: [&str; TABLE.len()] = {
    let mut names = [""; TABLE.len()];
    let mut i = 0;
    while i < TABLE.len() {
        names[i] = TABLE[i].name;
        i += 1;
    }
    names
};

/// Returns the scenario called `name`.
pub fn find(name: &str) -> Option<&'static Scenario> {
    TABLE.iter().find(|s| s.name == name)
}

/// Returns a one-line description of a scenario's set-up and purpose.
pub fn describe(name: &str) -> Option<&'static str> {
    find(name).map(|s| s.description)
}
