//! Zenoh transport: peer mode on explicit endpoints, multicast scouting off.

use super::{Transport, TransportError};
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::{handlers::FifoChannelHandler, sample::Sample, Session, Wait};

/// Where a [`ZenohTransport`] listens and which peers it connects to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ZenohConfig {
    /// The key expression the team publishes on. Default `epicycle/coord`.
    pub key: String,
    /// Zenoh endpoints to listen on, such as `tcp/127.0.0.1:7447`.
    pub listen: Vec<String>,
    /// Zenoh endpoints of peers to connect to.
    pub connect: Vec<String>,
}

impl ZenohConfig {
    /// Returns a configuration that listens on loopback `port` and connects to the loopback `peers`.
    pub fn loopback(port: u16, peers: &[u16]) -> Self {
        Self {
            key: "epicycle/coord".to_owned(),
            listen: vec![format!("tcp/127.0.0.1:{port}")],
            connect: peers.iter().map(|p| format!("tcp/127.0.0.1:{p}")).collect(),
        }
    }
}

fn backend(error: impl std::fmt::Display) -> TransportError {
    TransportError::Backend(error.to_string())
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

/// A Zenoh session in peer mode that publishes and subscribes on one key.
///
/// Multicast scouting is off, so peers find each other only through the
/// configured endpoints. A robot may receive its own messages back;
/// [`Coordinator::receive`](crate::Coordinator::receive) ignores them.
pub struct ZenohTransport {
    // Dropped before the session, which closes when the last handle goes.
    publisher: Publisher<'static>,
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    _session: Session,
}

impl ZenohTransport {
    /// Opens a Zenoh session with this configuration.
    pub fn open(config: &ZenohConfig) -> Result<Self, TransportError> {
        let mut z = zenoh::Config::default();
        z.insert_json5("mode", "\"peer\"").map_err(backend)?;
        z.insert_json5("scouting/multicast/enabled", "false")
            .map_err(backend)?;
        z.insert_json5("listen/endpoints", &json_list(&config.listen))
            .map_err(backend)?;
        z.insert_json5("connect/endpoints", &json_list(&config.connect))
            .map_err(backend)?;
        let session = zenoh::open(z).wait().map_err(backend)?;
        let publisher = session
            .declare_publisher(config.key.clone())
            .wait()
            .map_err(backend)?;
        let subscriber = session
            .declare_subscriber(config.key.clone())
            .wait()
            .map_err(backend)?;
        Ok(Self {
            publisher,
            subscriber,
            _session: session,
        })
    }
}

impl std::fmt::Debug for ZenohTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ZenohTransport")
            .field("key", &self.publisher.key_expr().as_str())
            .finish()
    }
}

impl Transport for ZenohTransport {
    fn send(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        self.publisher.put(bytes.to_vec()).wait().map_err(backend)
    }

    fn receive(&mut self) -> Result<Vec<Vec<u8>>, TransportError> {
        let mut out = Vec::new();
        loop {
            match self.subscriber.try_recv() {
                Ok(Some(sample)) => out.push(sample.payload().to_bytes().into_owned()),
                Ok(None) => return Ok(out),
                Err(_) => return Err(TransportError::Closed),
            }
        }
    }
}
