//! The in-process bus: seeded loss, delay and partitions, for deterministic simulations.

use super::{Transport, TransportError};
use crate::rng::SplitMix64;
use crate::role::RobotId;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// How the [`MemoryBus`] mistreats messages; times are in seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MemoryBusConfig {
    /// Probability that a message is lost, drawn for each receiver separately. Default 0.
    pub loss: f64,
    /// Fixed delay before a message can be received. Default 0.
    pub delay: f64,
    /// Extra delay drawn uniformly from `[0, jitter)` per receiver; it can reorder messages. Default 0.
    pub jitter: f64,
    /// Seed of the bus's random draws. Default 0.
    pub seed: u64,
}

impl Default for MemoryBusConfig {
    fn default() -> Self {
        Self {
            loss: 0.0,
            delay: 0.0,
            jitter: 0.0,
            seed: 0,
        }
    }
}

/// What the bus has done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BusStats {
    /// Messages broadcast.
    pub sent: u64,
    /// Bytes broadcast (each broadcast counted once).
    pub bytes_sent: u64,
    /// Copies handed to a receiver.
    pub delivered: u64,
    /// Copies lost to the loss probability.
    pub lost: u64,
    /// Copies not sent because sender and receiver were in different partitions.
    pub blocked: u64,
}

#[derive(Debug)]
struct InFlight {
    deliver_at: f64,
    serial: u64,
    bytes: Arc<[u8]>,
}

#[derive(Debug, Default)]
struct Inbox {
    generation: u64,
    messages: Vec<InFlight>,
}

#[derive(Debug)]
struct Bus {
    config: MemoryBusConfig,
    rng: SplitMix64,
    now: f64,
    serial: u64,
    groups: BTreeMap<RobotId, u32>,
    inboxes: BTreeMap<RobotId, Inbox>,
    generation: u64,
    stats: BusStats,
}

/// An in-process broadcast bus: deterministic for a given seed and call order.
///
/// Time is set from outside with [`set_now`](Self::set_now). Each robot gets a
/// [`MemoryEndpoint`], which implements [`Transport`]. Cloning the bus gives
/// another handle to the same bus.
///
/// ```
/// use epicycle_coord::{MemoryBus, MemoryBusConfig, RobotId, Transport};
/// let bus = MemoryBus::new(MemoryBusConfig { delay: 0.1, ..Default::default() });
/// let (mut a, mut b) = (bus.endpoint(RobotId(1)), bus.endpoint(RobotId(2)));
/// a.send(b"hello").unwrap();
/// assert!(b.receive().unwrap().is_empty(), "not yet delivered");
/// bus.set_now(0.1);
/// assert_eq!(b.receive().unwrap(), vec![b"hello".to_vec()]);
/// assert!(a.receive().unwrap().is_empty(), "a broadcast does not echo");
/// ```
#[derive(Clone, Debug)]
pub struct MemoryBus {
    inner: Arc<Mutex<Bus>>,
}

impl MemoryBus {
    /// Returns a bus with no endpoints, at time 0.
    pub fn new(config: MemoryBusConfig) -> Self {
        Self {
            inner: Arc::new(Mutex::new(Bus {
                config,
                rng: SplitMix64::new(config.seed),
                now: 0.0,
                serial: 0,
                groups: BTreeMap::new(),
                inboxes: BTreeMap::new(),
                generation: 0,
                stats: BusStats::default(),
            })),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Bus> {
        lock(&self.inner)
    }

    /// Connects `robot` to the bus and returns its endpoint.
    ///
    /// Connecting a robot again replaces its earlier endpoint, whose undelivered messages are lost.
    pub fn endpoint(&self, robot: RobotId) -> MemoryEndpoint {
        let mut bus = self.lock();
        bus.generation += 1;
        let generation = bus.generation;
        bus.inboxes.insert(
            robot,
            Inbox {
                generation,
                messages: Vec::new(),
            },
        );
        MemoryEndpoint {
            robot,
            generation,
            bus: Arc::clone(&self.inner),
        }
    }

    /// Sets the bus's time; messages whose delay has passed become receivable.
    pub fn set_now(&self, now: f64) {
        self.lock().now = now;
    }

    /// Returns the bus's time.
    pub fn now(&self) -> f64 {
        self.lock().now
    }

    /// Changes the loss probability from now on.
    pub fn set_loss(&self, loss: f64) {
        self.lock().config.loss = loss;
    }

    /// Puts `robot` in partition `group`: messages pass only within a group. All robots start in group 0.
    pub fn set_group(&self, robot: RobotId, group: u32) {
        self.lock().groups.insert(robot, group);
    }

    /// Puts every robot back in group 0.
    pub fn heal(&self) {
        self.lock().groups.clear();
    }

    /// Disconnects `robot`: it receives nothing more and what it had in flight is lost.
    pub fn disconnect(&self, robot: RobotId) {
        self.lock().inboxes.remove(&robot);
    }

    /// Returns what the bus has done so far.
    pub fn stats(&self) -> BusStats {
        self.lock().stats
    }
}

impl Bus {
    fn is_open(&self, robot: RobotId, generation: u64) -> bool {
        self.inboxes
            .get(&robot)
            .is_some_and(|i| i.generation == generation)
    }
}

fn lock(bus: &Mutex<Bus>) -> MutexGuard<'_, Bus> {
    // A panic while holding the lock leaves plain data behind; keep using it.
    bus.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// One robot's connection to a [`MemoryBus`]; dropping it disconnects the robot.
#[derive(Debug)]
pub struct MemoryEndpoint {
    robot: RobotId,
    generation: u64,
    bus: Arc<Mutex<Bus>>,
}

impl MemoryEndpoint {
    /// Returns the robot this endpoint belongs to.
    pub fn robot(&self) -> RobotId {
        self.robot
    }
}

impl Transport for MemoryEndpoint {
    fn send(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        let mut guard = lock(&self.bus);
        let bus = &mut *guard;
        if !bus.is_open(self.robot, self.generation) {
            return Err(TransportError::Closed);
        }
        bus.stats.sent += 1;
        bus.stats.bytes_sent += bytes.len() as u64;
        let bytes: Arc<[u8]> = bytes.into();
        let group = bus.groups.get(&self.robot).copied().unwrap_or(0);
        for (&robot, inbox) in bus.inboxes.iter_mut() {
            if robot == self.robot {
                continue;
            }
            if bus.groups.get(&robot).copied().unwrap_or(0) != group {
                bus.stats.blocked += 1;
                continue;
            }
            // Draw loss before jitter, so changing the jitter leaves the losses unchanged.
            if bus.rng.chance(bus.config.loss) {
                bus.stats.lost += 1;
                continue;
            }
            let jitter = if bus.config.jitter > 0.0 {
                bus.rng.range(0.0, bus.config.jitter)
            } else {
                0.0
            };
            bus.serial += 1;
            inbox.messages.push(InFlight {
                deliver_at: bus.now + bus.config.delay + jitter,
                serial: bus.serial,
                bytes: Arc::clone(&bytes),
            });
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Vec<Vec<u8>>, TransportError> {
        let mut guard = lock(&self.bus);
        let bus = &mut *guard;
        let now = bus.now;
        if !bus.is_open(self.robot, self.generation) {
            return Err(TransportError::Closed);
        }
        let inbox = &mut bus
            .inboxes
            .get_mut(&self.robot)
            .ok_or(TransportError::Closed)?
            .messages;
        // Tolerance so a delay that is a whole number of ticks is not missed by rounding.
        let (mut ready, waiting): (Vec<_>, Vec<_>) =
            inbox.drain(..).partition(|m| m.deliver_at <= now + 1e-9);
        *inbox = waiting;
        ready.sort_by(|a, b| {
            a.deliver_at
                .total_cmp(&b.deliver_at)
                .then(a.serial.cmp(&b.serial))
        });
        bus.stats.delivered += ready.len() as u64;
        Ok(ready.into_iter().map(|m| m.bytes.to_vec()).collect())
    }
}

impl Drop for MemoryEndpoint {
    fn drop(&mut self) {
        let mut bus = lock(&self.bus);
        // Only remove the inbox if no newer endpoint replaced this one.
        if bus.is_open(self.robot, self.generation) {
            bus.inboxes.remove(&self.robot);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bus(loss: f64, seed: u64) -> MemoryBus {
        MemoryBus::new(MemoryBusConfig {
            loss,
            seed,
            ..Default::default()
        })
    }

    #[test]
    fn loss_rate_matches_the_configuration_and_repeats_with_the_seed() {
        let run = |seed| {
            let b = bus(0.3, seed);
            let mut tx = b.endpoint(RobotId(1));
            let mut rx = b.endpoint(RobotId(2));
            let mut got = Vec::new();
            for i in 0..2000u32 {
                tx.send(&i.to_le_bytes()).unwrap();
                got.extend(rx.receive().unwrap());
            }
            got
        };
        let a = run(5);
        assert_eq!(a, run(5));
        assert_ne!(a, run(6));
        let rate = 1.0 - a.len() as f64 / 2000.0;
        assert!((rate - 0.3).abs() < 0.04, "loss rate {rate}");
    }

    #[test]
    fn partitions_block_messages_until_healed() {
        let b = bus(0.0, 0);
        let (mut x, mut y, mut z) = (
            b.endpoint(RobotId(1)),
            b.endpoint(RobotId(2)),
            b.endpoint(RobotId(3)),
        );
        b.set_group(RobotId(3), 1);
        x.send(b"a").unwrap();
        assert_eq!(y.receive().unwrap().len(), 1);
        assert!(z.receive().unwrap().is_empty());
        assert_eq!(b.stats().blocked, 1);
        b.heal();
        x.send(b"b").unwrap();
        assert_eq!(z.receive().unwrap(), vec![b"b".to_vec()]);
    }

    #[test]
    fn jitter_can_reorder_but_receive_hands_oldest_first() {
        let b = MemoryBus::new(MemoryBusConfig {
            delay: 0.05,
            jitter: 0.1,
            seed: 3,
            ..Default::default()
        });
        let (mut x, mut y) = (b.endpoint(RobotId(1)), b.endpoint(RobotId(2)));
        for i in 0..20u8 {
            x.send(&[i]).unwrap();
        }
        b.set_now(0.049);
        assert!(y.receive().unwrap().is_empty());
        b.set_now(0.2);
        let got: Vec<u8> = y.receive().unwrap().into_iter().map(|m| m[0]).collect();
        assert_eq!(got.len(), 20);
        assert_ne!(got, (0..20).collect::<Vec<_>>(), "jitter reorders");
    }

    #[test]
    fn a_disconnected_robot_is_closed() {
        let b = bus(0.0, 0);
        let (mut x, mut y) = (b.endpoint(RobotId(1)), b.endpoint(RobotId(2)));
        b.disconnect(RobotId(2));
        x.send(b"a").unwrap();
        assert!(matches!(y.receive(), Err(TransportError::Closed)));
        assert!(matches!(y.send(b"a"), Err(TransportError::Closed)));
        drop(x);
        assert_eq!(b.stats().sent, 1);
    }

    #[test]
    fn reconnecting_replaces_the_old_endpoint() {
        let b = bus(0.0, 0);
        let mut x = b.endpoint(RobotId(1));
        let old = b.endpoint(RobotId(2));
        let mut new = b.endpoint(RobotId(2));
        drop(old);
        x.send(b"a").unwrap();
        assert_eq!(new.receive().unwrap().len(), 1);
    }
}
