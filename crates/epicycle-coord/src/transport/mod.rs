//! Transports: how encoded messages travel between robots.
//!
//! [`MemoryBus`] is the deterministic in-process bus for simulations and tests.
//! With the cargo feature `zenoh`, `ZenohTransport` carries the same bytes over
//! Zenoh (peer mode, multicast scouting off, explicit endpoints).

mod memory;
#[cfg(feature = "zenoh")]
mod zenoh;

#[cfg(feature = "zenoh")]
pub use self::zenoh::{ZenohConfig, ZenohTransport};
pub use memory::{BusStats, MemoryBus, MemoryBusConfig, MemoryEndpoint};

/// Why a transport could not send or receive.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// The transport was closed or its bus is gone.
    #[error("transport closed")]
    Closed,
    /// The underlying middleware reported an error.
    #[error("transport backend error: {0}")]
    Backend(String),
}

/// Broadcasts bytes to the team and hands over the bytes that arrived.
///
/// A transport may lose, delay or reorder messages; the protocol tolerates all three.
pub trait Transport {
    /// Broadcasts `bytes` to every other robot reachable on this transport.
    fn send(&mut self, bytes: &[u8]) -> Result<(), TransportError>;

    /// Returns every message that arrived since the last call, oldest first.
    fn receive(&mut self) -> Result<Vec<Vec<u8>>, TransportError>;
}
