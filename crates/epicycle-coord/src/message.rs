//! The message each robot broadcasts, its quantised utilities and its wire encoding.

use crate::role::{RobotId, RoleId};
use serde::{Deserialize, Serialize};

/// A quantised utility: one byte, so a message grows by one byte per role.
///
/// [`PENALISED`] (0) marks a role the robot must not be given while another
/// robot can take it; real utilities in `[0, 1]` map to `1..=255`.
pub type Quantised = u8;

/// The quantised utility of a role the robot failed in and gave up for a while.
pub const PENALISED: Quantised = 0;

/// The number of quantisation steps between utility 0 and utility 1.
pub const STEPS: f32 = 254.0;

/// Quantises a utility in `[0, 1]` to `1..=255`; values outside are clamped and NaN is 0.
pub fn quantise(utility: f32) -> Quantised {
    let u = if utility.is_nan() {
        0.0
    } else {
        utility.clamp(0.0, 1.0)
    };
    1 + (u * STEPS).round() as u8
}

/// Returns the utility a quantised value stands for, or `None` for [`PENALISED`].
pub fn dequantise(value: Quantised) -> Option<f32> {
    (value != PENALISED).then(|| f32::from(value - 1) / STEPS)
}

/// What one robot broadcasts every period: enough for every teammate to run
/// the same assignment.
///
/// Encoded with postcard ([`Message::encode`]), a message takes
/// `5 + roles` bytes at the smallest, `7 + roles` in steady play and
/// `11 + roles` at the largest
/// (robot id < 128, fewer than 128 roles); see the crate docs.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Message {
    /// The sender.
    pub robot: RobotId,
    /// Counts the sender's messages from 1; receivers drop one that is not newer than the last.
    pub sequence: u32,
    /// The role the sender holds now, if any.
    pub role: Option<RoleId>,
    /// The sender's quantised utility for every role, in priority order.
    pub utilities: Vec<Quantised>,
    /// The role the sender most recently gave up by failing in it, while its
    /// penalty lasts.
    pub failed_role: Option<RoleId>,
}

/// Why bytes could not be decoded into a [`Message`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("malformed coordination message: {0}")]
pub struct DecodeError(#[from] postcard::Error);

impl Message {
    /// Encodes the message with postcard.
    pub fn encode(&self) -> Vec<u8> {
        // Serialising plain integers and vectors into a Vec cannot fail.
        postcard::to_allocvec(self).expect("a Message always serialises")
    }

    /// Decodes a message encoded by [`Message::encode`].
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        Ok(postcard::from_bytes(bytes)?)
    }

    /// Returns the sender's utility for `role` as it was sent, or `None` if the
    /// role is penalised or missing.
    pub fn utility(&self, role: RoleId) -> Option<f32> {
        self.utilities
            .get(role.index())
            .copied()
            .and_then(dequantise)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(sequence: u32, role: Option<RoleId>, failed: Option<RoleId>) -> Message {
        Message {
            robot: RobotId(3),
            sequence,
            role,
            utilities: vec![quantise(0.9), PENALISED, quantise(0.25)],
            failed_role: failed,
        }
    }

    #[test]
    fn quantise_maps_range_and_keeps_penalty_apart() {
        assert_eq!(quantise(0.0), 1);
        assert_eq!(quantise(1.0), 255);
        assert_eq!(quantise(-3.0), 1);
        assert_eq!(quantise(7.0), 255);
        assert_eq!(quantise(f32::NAN), 1);
        assert_eq!(dequantise(PENALISED), None);
        assert_eq!(dequantise(quantise(0.5)), Some(0.5));
        for i in 0..=100 {
            let u = i as f32 / 100.0;
            let back = dequantise(quantise(u)).unwrap();
            assert!((back - u).abs() <= 0.5 / STEPS + 1e-6, "{u} -> {back}");
        }
    }

    #[test]
    fn round_trips_through_postcard() {
        let m = message(1234, Some(RoleId(2)), Some(RoleId(1)));
        assert_eq!(Message::decode(&m.encode()).unwrap(), m);
        assert_eq!(m.utility(RoleId(0)), Some((0.9f32 * STEPS).round() / STEPS));
        assert_eq!(m.utility(RoleId(1)), None);
        assert_eq!(m.utility(RoleId(7)), None);
    }

    #[test]
    fn size_is_as_documented_for_three_roles() {
        // Smallest: id 1 + sequence 1 + no role 1 + (length 1 + 3) + no failure 1.
        assert_eq!(message(5, None, None).encode().len(), 5 + 3);
        // Steady play (sequence 128..16383, under 55 minutes at 5 Hz): a role, no failure.
        assert_eq!(message(300, Some(RoleId(0)), None).encode().len(), 7 + 3);
        // Largest: 5-byte sequence, role and failure set.
        assert_eq!(
            message(u32::MAX, Some(RoleId(0)), Some(RoleId(1)))
                .encode()
                .len(),
            11 + 3
        );
        // Each extra role costs one byte.
        let mut m = message(5, None, None);
        m.utilities.push(quantise(0.1));
        assert_eq!(m.encode().len(), 5 + 4);
    }

    #[test]
    fn decode_rejects_truncated_bytes() {
        let bytes = message(9, Some(RoleId(1)), None).encode();
        assert!(Message::decode(&bytes[..bytes.len() - 2]).is_err());
        assert!(Message::decode(&[]).is_err());
    }
}
