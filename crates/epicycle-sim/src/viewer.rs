//! The web viewer: a self-contained replay page, and a small HTTP server (std::net, a thread
//! per connection, bounded).
//!
//! The page (`viewer/index.html` + `viewer/viewer.js`, embedded with `include_str!`, no
//! JavaScript build step) draws the field, the goal areas, the robots with ids, roles and
//! headings, the ball, each robot's plan node and action, role changes and violations. It
//! replays the recording embedded in it, one fetched from the server, or a JSON-lines file
//! opened with its file button. Add `#t=9` to the address to open paused at 9 s.

use crate::record::Recording;
use crate::scenario::{simulate, ScenarioOptions};
use crate::SimError;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The page's HTML, with `<!--RECORDING-->` and `<!--VIEWER_JS-->` placeholders.
pub const INDEX_HTML: &str = include_str!("../viewer/index.html");
/// The viewer's script.
pub const VIEWER_JS: &str = include_str!("../viewer/viewer.js");

/// Returns a self-contained replay page: the script and the recording embedded.
pub fn replay_html(recording: &Recording) -> String {
    // `</` cannot appear inside a <script> element; in JSON it is only ever inside strings,
    // where `<\/` means the same.
    let lines = recording.to_json_lines().replace("</", "<\\/");
    let data = format!("<script id=\"recording\" type=\"application/x-ndjson\">\n{lines}</script>");
    INDEX_HTML.replace("<!--RECORDING-->", &data).replace(
        "<!--VIEWER_JS-->",
        &format!("<script>\n{}</script>", VIEWER_JS.replace("</", "<\\/")),
    )
}

/// Writes the self-contained replay page (e.g. `demo.html`) for `recording` to `path`.
pub fn write_replay_html(recording: &Recording, path: &Path) -> Result<(), SimError> {
    std::fs::write(path, replay_html(recording))
        .map_err(|e| SimError::Io(format!("cannot write {}: {e}", path.display())))
}

/// Runs the `exchange` scenario (seed 1) and writes its self-contained replay page to `path`
/// (what `epicycle demo` shows). Returns the run's report.
pub fn write_demo(path: &Path) -> Result<crate::ScenarioReport, SimError> {
    let (report, recording) = simulate("exchange", 1, &ScenarioOptions::default())?;
    write_replay_html(&recording, path)?;
    Ok(report)
}

/// Runs `scenario` with `seed`, then serves the viewer and the recording on
/// `http://127.0.0.1:port/` until the process is stopped.
pub fn serve(scenario: &str, seed: u64, port: u16) -> Result<(), SimError> {
    let options = ScenarioOptions::default();
    serve_on(
        scenario,
        seed,
        &options,
        (std::net::Ipv4Addr::LOCALHOST, port).into(),
    )
}

/// Like [`serve`], with the run's `options` (the parameters, domains and duration of the run it
/// replays), on `addr` (`epicycle sim --serve --bind ADDR --port PORT`).
pub fn serve_on(
    scenario: &str,
    seed: u64,
    options: &ScenarioOptions,
    addr: std::net::SocketAddr,
) -> Result<(), SimError> {
    let (_, recording) = simulate(scenario, seed, options)?;
    let listener = TcpListener::bind(addr)
        .map_err(|e| SimError::Io(format!("cannot listen on {addr}: {e}")))?;
    serve_recording(&recording, &listener, None)
}

/// How long a client may take to send a request's head, in one read and in all.
const READ_TIMEOUT: Duration = Duration::from_secs(5);
const HEAD_DEADLINE: Duration = Duration::from_secs(10);
/// How long a client may take to read the answer.
const WRITE_TIMEOUT: Duration = Duration::from_secs(30);
/// The largest request head (request line and headers) accepted.
const MAX_HEAD: usize = 8 * 1024;
/// Connections served at once; more are answered 503 at once.
const MAX_CONNECTIONS: usize = 128;

/// What the server hands out.
struct Content {
    page: String,
    lines: String,
}

/// Serves the viewer page (`/`), its script (`/viewer.js`) and `recording` as JSON lines
/// (`/recording.jsonl`) on `listener`, for `max_requests` connections or forever.
///
/// Each connection is answered on its own thread, so a client that connects and sends nothing
/// delays no one: it is dropped after [`READ_TIMEOUT`] of silence (or [`HEAD_DEADLINE`] in all),
/// a head over [`MAX_HEAD`] bytes is refused (431), anything but `GET` is refused (405), and
/// past [`MAX_CONNECTIONS`] open ones a client is told to come back later (503). std's threads
/// rather than an HTTP crate: tiny_http 0.12 sets no read timeout and reads header lines
/// without a bound, the two things this server must not lack.
pub fn serve_recording(
    recording: &Recording,
    listener: &TcpListener,
    max_requests: Option<usize>,
) -> Result<(), SimError> {
    let page = INDEX_HTML
        .replace(
            "<!--RECORDING-->",
            "<script>window.RECORDING_URL = \"recording.jsonl\";</script>",
        )
        .replace("<!--VIEWER_JS-->", "<script src=\"viewer.js\"></script>");
    let content = Arc::new(Content {
        page,
        lines: recording.to_json_lines(),
    });
    let open = Arc::new(AtomicUsize::new(0));
    let mut handlers = Vec::new();
    let mut accepted = 0;
    for stream in listener.incoming() {
        let Ok(mut stream) = stream else { continue };
        accepted += 1;
        if open.load(Ordering::Relaxed) >= MAX_CONNECTIONS {
            let _ = respond(
                &mut stream,
                "503 Service Unavailable",
                "text/plain",
                "busy\n",
            );
        } else {
            open.fetch_add(1, Ordering::Relaxed);
            let (content, count) = (Arc::clone(&content), Arc::clone(&open));
            let handler = std::thread::Builder::new()
                .name("viewer-client".into())
                .spawn(move || {
                    // A client that hangs up mid-request is its own problem, not the server's.
                    let _ = answer(stream, &content);
                    count.fetch_sub(1, Ordering::Relaxed);
                });
            match handler {
                Ok(h) if max_requests.is_some() => handlers.push(h),
                Ok(_) => {}
                Err(_) => {
                    open.fetch_sub(1, Ordering::Relaxed);
                }
            }
        }
        if max_requests.is_some_and(|m| accepted >= m) {
            break;
        }
    }
    for h in handlers {
        let _ = h.join();
    }
    Ok(())
}

/// Reads a request head of at most [`MAX_HEAD`] bytes; `Err(status)` says why not.
fn read_head(stream: &mut TcpStream) -> Result<String, &'static str> {
    let start = Instant::now();
    let mut head = Vec::with_capacity(1024);
    let mut buf = [0u8; 1024];
    while !head.windows(4).any(|w| w == b"\r\n\r\n") {
        if head.len() > MAX_HEAD {
            return Err("431 Request Header Fields Too Large");
        }
        if start.elapsed() > HEAD_DEADLINE {
            return Err("408 Request Timeout");
        }
        match stream.read(&mut buf) {
            Ok(0) => return Err(""),
            Ok(n) => head.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return Err("408 Request Timeout")
            }
            Err(_) => return Err(""),
        }
    }
    if head.len() > MAX_HEAD {
        return Err("431 Request Header Fields Too Large");
    }
    Ok(String::from_utf8_lossy(&head).into_owned())
}

fn answer(mut stream: TcpStream, content: &Content) -> std::io::Result<()> {
    stream.set_read_timeout(Some(READ_TIMEOUT))?;
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    let head = match read_head(&mut stream) {
        Ok(head) => head,
        Err("") => return Ok(()),
        Err(status) => return respond(&mut stream, status, "text/plain", "\n"),
    };
    let mut request = head.lines().next().unwrap_or("").split_whitespace();
    let (method, target) = (request.next().unwrap_or(""), request.next().unwrap_or("/"));
    if method != "GET" {
        return respond(
            &mut stream,
            "405 Method Not Allowed",
            "text/plain",
            "only GET\n",
        );
    }
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let (status, kind, body) = match path {
        "/" | "/index.html" => ("200 OK", "text/html; charset=utf-8", content.page.as_str()),
        "/viewer.js" => ("200 OK", "text/javascript; charset=utf-8", VIEWER_JS),
        "/recording.jsonl" => ("200 OK", "application/x-ndjson", content.lines.as_str()),
        _ => ("404 Not Found", "text/plain", "not found\n"),
    };
    respond(&mut stream, status, kind, body)
}

fn respond(stream: &mut TcpStream, status: &str, kind: &str, body: &str) -> std::io::Result<()> {
    let allow = if status.starts_with("405") {
        "Allow: GET\r\n"
    } else {
        ""
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n{allow}Connection: close\r\n\r\n{body}",
        body.len()
    )?;
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn get(addr: std::net::SocketAddr, path: &str) -> String {
        let mut s = TcpStream::connect(addr).unwrap();
        write!(s, "GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    }

    #[test]
    fn serves_page_script_and_recording_over_http() {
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
        let server = std::thread::spawn(move || serve_recording(&recording, &listener, Some(4)));
        assert!(get(addr, "/").contains("RECORDING_URL"));
        assert!(get(addr, "/viewer.js").contains("setTimeout(tick"));
        let lines = get(addr, "/recording.jsonl");
        assert!(lines.contains("\"type\":\"header\"") && lines.contains("\"type\":\"frame\""));
        assert!(get(addr, "/nope").starts_with("HTTP/1.1 404"));
        server.join().unwrap().unwrap();
    }

    #[test]
    fn replay_page_embeds_script_and_frames() {
        let (_, recording) = simulate(
            "exchange",
            1,
            &ScenarioOptions {
                duration: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap();
        let html = replay_html(&recording);
        assert!(html.contains("id=\"recording\""));
        assert!(!html.contains("<!--VIEWER_JS-->"));
        assert_eq!(
            html.matches("\"type\":\"frame\"").count(),
            recording.frames.len()
        );
    }
}
