//! The web viewer: a self-contained replay page, and a tiny HTTP server (std::net only).
//!
//! The page (`viewer/index.html` + `viewer/viewer.js`, embedded with `include_str!`, no
//! JavaScript build step) draws the field, the goal areas, the robots with ids, roles and
//! headings, the ball, each robot's plan node and action, role changes and violations. It
//! replays the recording embedded in it, one fetched from the server, or a JSON-lines file
//! opened with its file button. Add `#t=9` to the address to open paused at 9 s.

use crate::record::Recording;
use crate::scenario::{simulate, ScenarioOptions};
use crate::SimError;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;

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
    let (_, recording) = simulate(scenario, seed, &ScenarioOptions::default())?;
    let listener = TcpListener::bind(("127.0.0.1", port))
        .map_err(|e| SimError::Io(format!("cannot listen on 127.0.0.1:{port}: {e}")))?;
    serve_recording(&recording, &listener, None)
}

/// Serves the viewer page (`/`), its script (`/viewer.js`) and `recording` as JSON lines
/// (`/recording.jsonl`) on `listener`, for `max_requests` requests or forever.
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
    let lines = recording.to_json_lines();
    let mut served = 0;
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        // A client that hangs up mid-request is its own problem, not the server's.
        let _ = answer(stream, &page, &lines);
        served += 1;
        if max_requests.is_some_and(|m| served >= m) {
            break;
        }
    }
    Ok(())
}

fn answer(mut stream: TcpStream, page: &str, lines: &str) -> std::io::Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request = String::new();
    reader.read_line(&mut request)?;
    // Drain the headers.
    let mut line = String::new();
    while reader.read_line(&mut line)? > 2 {
        line.clear();
    }
    let path = request.split_whitespace().nth(1).unwrap_or("/");
    let path = path.split(['?', '#']).next().unwrap_or("/");
    let (status, kind, body) = match path {
        "/" | "/index.html" => ("200 OK", "text/html; charset=utf-8", page),
        "/viewer.js" => ("200 OK", "text/javascript; charset=utf-8", VIEWER_JS),
        "/recording.jsonl" => ("200 OK", "application/x-ndjson", lines),
        _ => ("404 Not Found", "text/plain", "not found\n"),
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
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
