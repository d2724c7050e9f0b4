//! The RoboCup legged-league soccer simulator of epicycle (work in progress).

pub mod field;
pub mod physics;
pub mod referee;
