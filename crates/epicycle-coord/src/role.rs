//! Roles, robot ids and the user's utility functions.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Identifies a robot of the team; every robot must have a distinct id.
///
/// Ties between equal utilities go to the lowest id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RobotId(pub u16);

impl fmt::Display for RobotId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "robot{}", self.0)
    }
}

/// Identifies a role by its position in a [`RoleSet`]: 0 is the highest priority.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RoleId(pub u8);

impl RoleId {
    /// Returns the role's position in its [`RoleSet`] (0 = highest priority).
    pub fn index(self) -> usize {
        usize::from(self.0)
    }
}

impl fmt::Display for RoleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "role{}", self.0)
    }
}

/// One role: its name and whether at most one robot may hold it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoleSpec {
    /// The role's name, for logs and reports (`"attacker"`).
    pub name: String,
    /// If true, at most one robot holds the role. If false, robots left over
    /// once every role has a holder may share it (several supporters).
    pub at_most_one: bool,
}

/// The team's roles in priority order: roles are handed out first to last.
///
/// Every robot of a team must use the same `RoleSet`, or they will not agree.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoleSet {
    roles: Vec<RoleSpec>,
}

/// The largest number of roles a [`RoleSet`] can hold (a [`RoleId`] is one byte).
pub const MAX_ROLES: usize = 255;

impl RoleSet {
    /// Returns an empty role set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Returns the soccer roles of the ART/SPQR teams: `attacker` and
    /// `defender` (at most one each), then `supporter` (shared by the robots left over).
    pub fn soccer() -> Self {
        Self::new()
            .with("attacker", true)
            .with("defender", true)
            .with("supporter", false)
    }

    /// Returns this set with one more role, of the lowest priority so far.
    ///
    /// # Panics
    /// If the set already holds [`MAX_ROLES`] roles.
    pub fn with(mut self, name: impl Into<String>, at_most_one: bool) -> Self {
        self.add(name, at_most_one);
        self
    }

    /// Adds a role of the lowest priority so far and returns its id.
    ///
    /// # Panics
    /// If the set already holds [`MAX_ROLES`] roles.
    pub fn add(&mut self, name: impl Into<String>, at_most_one: bool) -> RoleId {
        assert!(
            self.roles.len() < MAX_ROLES,
            "a RoleSet holds at most {MAX_ROLES} roles"
        );
        let id = RoleId(self.roles.len() as u8);
        self.roles.push(RoleSpec {
            name: name.into(),
            at_most_one,
        });
        id
    }

    /// Returns the number of roles.
    pub fn len(&self) -> usize {
        self.roles.len()
    }

    /// Returns true if there are no roles.
    pub fn is_empty(&self) -> bool {
        self.roles.is_empty()
    }

    /// Returns the role with this id, if it exists.
    pub fn get(&self, role: RoleId) -> Option<&RoleSpec> {
        self.roles.get(role.index())
    }

    /// Returns the name of a role, or `"?"` for an id outside the set.
    pub fn name(&self, role: RoleId) -> &str {
        self.get(role).map_or("?", |r| r.name.as_str())
    }

    /// Returns the id of the role with this name.
    pub fn find(&self, name: &str) -> Option<RoleId> {
        self.roles
            .iter()
            .position(|r| r.name == name)
            .map(|i| RoleId(i as u8))
    }

    /// Returns the roles in priority order, with their ids.
    pub fn iter(&self) -> impl Iterator<Item = (RoleId, &RoleSpec)> {
        self.roles
            .iter()
            .enumerate()
            .map(|(i, r)| (RoleId(i as u8), r))
    }

    /// Returns the role ids in priority order.
    pub fn ids(&self) -> impl Iterator<Item = RoleId> {
        (0..self.roles.len()).map(|i| RoleId(i as u8))
    }
}

/// A utility function for one role: how well suited this robot is for it now.
///
/// Returns a value in `[0, 1]` (higher is better); values outside are clamped
/// and NaN counts as 0. `W` is whatever the robot perceives (pose, ball, ...).
/// Any `Fn(&W) -> f32` closure is a `Utility`.
pub trait Utility<W: ?Sized> {
    /// Returns the robot's utility for the role given what it perceives.
    fn utility(&self, world: &W) -> f32;
}

impl<W: ?Sized, F: Fn(&W) -> f32> Utility<W> for F {
    fn utility(&self, world: &W) -> f32 {
        self(world)
    }
}

/// One utility function per role of a [`RoleSet`].
///
/// ```
/// use epicycle_coord::{RoleSet, UtilityTable};
/// let roles = RoleSet::soccer();
/// let attacker = roles.find("attacker").unwrap();
/// // The world here is just the distance to the ball, in metres.
/// let table = UtilityTable::new(&roles).with(attacker, |d: &f32| 1.0 - d / 10.0);
/// assert_eq!(table.evaluate(&2.0), vec![0.8, 0.0, 0.0]);
/// ```
pub struct UtilityTable<W: ?Sized> {
    functions: Vec<Option<Box<dyn Utility<W>>>>,
}

impl<W: ?Sized> UtilityTable<W> {
    /// Returns a table for these roles in which every utility is 0 until set.
    pub fn new(roles: &RoleSet) -> Self {
        Self {
            functions: (0..roles.len()).map(|_| None).collect(),
        }
    }

    /// Returns this table with the utility function of `role` set to `function`.
    ///
    /// A role outside the table's role set is ignored.
    pub fn with(mut self, role: RoleId, function: impl Utility<W> + 'static) -> Self {
        self.set(role, function);
        self
    }

    /// Sets the utility function of `role`; a role outside the table's role set is ignored.
    pub fn set(&mut self, role: RoleId, function: impl Utility<W> + 'static) {
        if let Some(slot) = self.functions.get_mut(role.index()) {
            *slot = Some(Box::new(function));
        }
    }

    /// Returns the utility of every role, in priority order, for what the robot perceives.
    pub fn evaluate(&self, world: &W) -> Vec<f32> {
        self.functions
            .iter()
            .map(|f| f.as_ref().map_or(0.0, |f| f.utility(world)))
            .collect()
    }
}

impl<W: ?Sized> fmt::Debug for UtilityTable<W> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UtilityTable")
            .field("roles", &self.functions.len())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_keep_priority_order_and_names() {
        let roles = RoleSet::soccer();
        let names: Vec<_> = roles.iter().map(|(_, r)| r.name.as_str()).collect();
        assert_eq!(names, ["attacker", "defender", "supporter"]);
        assert_eq!(roles.find("defender"), Some(RoleId(1)));
        assert_eq!(roles.find("goalkeeper"), None);
        assert_eq!(roles.name(RoleId(9)), "?");
        assert!(!roles.get(RoleId(2)).unwrap().at_most_one);
    }

    #[test]
    fn unset_utilities_are_zero() {
        let roles = RoleSet::soccer();
        let table = UtilityTable::<()>::new(&roles).with(RoleId(2), |_: &()| 0.5);
        assert_eq!(table.evaluate(&()), vec![0.0, 0.0, 0.5]);
    }
}
