//! The viewer's HTTP server survives its clients: idle and slow connections delay no one,
//! oversized heads and other methods are refused, an idle client is dropped.

use epicycle_sim::viewer::serve_recording;
use epicycle_sim::{simulate, ScenarioOptions};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::{Duration, Instant};

fn server() -> SocketAddr {
    let (_, recording) = simulate(
        "exchange",
        1,
        &ScenarioOptions {
            duration: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || serve_recording(&recording, &listener, None));
    addr
}

fn send(addr: SocketAddr, request: &[u8]) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(request).unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    out
}

fn get(addr: SocketAddr, path: &str) -> String {
    send(
        addr,
        format!("GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n").as_bytes(),
    )
}

#[test]
fn twenty_idle_and_twenty_slow_clients_delay_no_one() {
    let addr = server();
    // Idle: connected, silent.
    let idle: Vec<TcpStream> = (0..20).map(|_| TcpStream::connect(addr).unwrap()).collect();
    // Slow: half a request line, then nothing.
    let slow: Vec<TcpStream> = (0..20)
        .map(|_| {
            let mut s = TcpStream::connect(addr).unwrap();
            s.write_all(b"GET / HT").unwrap();
            s
        })
        .collect();
    let start = Instant::now();
    assert!(get(addr, "/").contains("RECORDING_URL"));
    let lines = get(addr, "/recording.jsonl");
    assert!(lines.starts_with("HTTP/1.1 200"), "{lines:.80}");
    assert!(lines.contains("\"type\":\"frame\""));
    assert!(get(addr, "/viewer.js").starts_with("HTTP/1.1 200"));
    // Well within the idle clients' read timeout: they held up nothing.
    assert!(
        start.elapsed() < Duration::from_secs(3),
        "{:?}",
        start.elapsed()
    );
    drop((idle, slow));
}

#[test]
fn only_get_of_known_paths_with_a_bounded_head() {
    let addr = server();
    assert!(get(addr, "/nope").starts_with("HTTP/1.1 404"));
    let post = send(addr, b"POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
    assert!(post.starts_with("HTTP/1.1 405"), "{post}");
    let huge = format!("GET / HTTP/1.1\r\nX-Big: {}\r\n\r\n", "a".repeat(64 * 1024));
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    // The server may close before taking it all: what it answers is what matters.
    let _ = s.write_all(huge.as_bytes());
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    assert!(
        String::from_utf8_lossy(&out).starts_with("HTTP/1.1 431"),
        "{}",
        String::from_utf8_lossy(&out)
    );
}

#[test]
fn an_idle_client_is_dropped_after_the_read_timeout() {
    let addr = server();
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(15))).unwrap();
    let start = Instant::now();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let waited = start.elapsed();
    assert!(out.starts_with("HTTP/1.1 408"), "{out}");
    assert!(
        waited >= Duration::from_secs(4) && waited < Duration::from_secs(12),
        "{waited:?}"
    );
}
