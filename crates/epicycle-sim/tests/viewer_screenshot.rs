//! Renders the self-contained replay page in headless Chromium: the screenshot is not blank, and
//! the replay plays (its clock advances at the default speed). Skips (passing, with a `SKIPPED:` line)
//! when Chromium is not installed, unless `EPICYCLE_REQUIRE` names `chromium`.

use std::path::Path;
use std::process::Command;

const CHROMIUM: &str = "/usr/bin/chromium";

/// Decodes an 8-bit RGB or RGBA PNG (no interlacing) into its pixels, one `[r, g, b]` each.
fn decode_png(bytes: &[u8]) -> Vec<[u8; 3]> {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let (mut width, mut height, mut channels) = (0usize, 0usize, 0usize);
    let mut data = Vec::new();
    let mut at = 8;
    while at + 8 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let kind = &bytes[at + 4..at + 8];
        let body = &bytes[at + 8..at + 8 + len];
        match kind {
            b"IHDR" => {
                width = u32::from_be_bytes(body[0..4].try_into().unwrap()) as usize;
                height = u32::from_be_bytes(body[4..8].try_into().unwrap()) as usize;
                assert_eq!(body[8], 8, "8-bit depth");
                channels = match body[9] {
                    2 => 3,
                    6 => 4,
                    other => panic!("colour type {other}"),
                };
                assert_eq!(body[12], 0, "no interlacing");
            }
            b"IDAT" => data.extend_from_slice(body),
            _ => {}
        }
        at += 12 + len;
    }
    let raw = miniz_oxide::inflate::decompress_to_vec_zlib(&data).unwrap();
    let stride = width * channels;
    let mut prev = vec![0u8; stride];
    let mut pixels = Vec::with_capacity(width * height);
    for row in 0..height {
        let line = &raw[row * (stride + 1)..(row + 1) * (stride + 1)];
        let mut cur = line[1..].to_vec();
        for i in 0..stride {
            let a = if i >= channels {
                cur[i - channels] as i32
            } else {
                0
            };
            let b = prev[i] as i32;
            let c = if i >= channels {
                prev[i - channels] as i32
            } else {
                0
            };
            let predictor = match line[0] {
                0 => 0,
                1 => a,
                2 => b,
                3 => (a + b) / 2,
                4 => {
                    let p = a + b - c;
                    let (pa, pb, pc) = ((p - a).abs(), (p - b).abs(), (p - c).abs());
                    if pa <= pb && pa <= pc {
                        a
                    } else if pb <= pc {
                        b
                    } else {
                        c
                    }
                }
                f => panic!("filter {f}"),
            };
            cur[i] = cur[i].wrapping_add(predictor as u8);
        }
        for px in cur.chunks(channels) {
            pixels.push([px[0], px[1], px[2]]);
        }
        prev = cur;
    }
    pixels
}

/// Skips the calling test because `what` (a tool or feature) is missing: prints
/// `SKIPPED: <test>: <reason>` straight to stderr, past libtest's capture, so that a passing run
/// shows it and `scripts/test` counts it. When `EPICYCLE_REQUIRE` (comma-separated; `.ci/run`
/// sets it) names `what`, the missing tool is a failure instead.
fn skip(what: &str, reason: &str) {
    use std::io::Write;
    let required = std::env::var("EPICYCLE_REQUIRE").unwrap_or_default();
    if required
        .split(',')
        .any(|r| r.trim().eq_ignore_ascii_case(what))
    {
        panic!("{reason}, and EPICYCLE_REQUIRE={required} requires {what}");
    }
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let _ = writeln!(std::io::stderr(), "SKIPPED: {test}: {reason}");
}

/// Chromium's flags for a quiet, offline headless run with its own profile folder.
fn chromium(profile: &Path) -> Command {
    let mut command = Command::new(CHROMIUM);
    command
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.display()));
    command
}

/// Screenshots `url` at `width` × `height` into `png` (Chromium's profile in `dir`) and returns
/// its pixels.
fn screenshot(dir: &Path, png: &Path, url: &str, width: usize, height: usize) -> Vec<[u8; 3]> {
    let status = chromium(&dir.join("profile"))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("--window-size={width},{height}"))
        .arg(url)
        .output()
        .unwrap();
    assert!(
        png.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let pixels = decode_png(&std::fs::read(png).unwrap());
    assert_eq!(pixels.len(), width * height);
    pixels
}

/// Whether Chromium is here (otherwise the calling test is skipped, or fails under
/// `EPICYCLE_REQUIRE=chromium`).
fn have_chromium() -> bool {
    let here = Path::new(CHROMIUM).exists();
    if !here {
        skip(
            "chromium",
            &format!("{CHROMIUM} not found (apt-get install -y chromium)"),
        );
    }
    here
}

/// A scratch folder named after `tag` holding `demo.html`, the replay page of the `exchange`
/// scenario (seed 1, default options); returns the folder, the page and the recording.
fn exchange_page(
    tag: &str,
) -> (
    std::path::PathBuf,
    std::path::PathBuf,
    epicycle_sim::record::Recording,
) {
    let dir = std::env::temp_dir().join(format!("epicycle-viewer-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let html = dir.join("demo.html");
    let (_, recording) =
        epicycle_sim::simulate("exchange", 1, &epicycle_sim::ScenarioOptions::default()).unwrap();
    epicycle_sim::write_replay_html(&recording, &html).unwrap();
    (dir, html, recording)
}

/// The replay must play on its own at the default speed: after 4 s of (virtual) browser time the
/// clock shown under the field has moved well past the first recorded frame. The viewer used to
/// rebuild its clock from the current frame's time at every tick, and a tick is shorter than a
/// recorded step, so the page stayed at the first frame.
#[test]
fn replay_clock_advances_at_default_speed() {
    if !have_chromium() {
        return;
    }
    let (dir, html, recording) = exchange_page("clock");
    let output = chromium(&dir.join("profile"))
        .arg("--virtual-time-budget=4000")
        .arg("--dump-dom")
        .arg(format!("file://{}", html.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&output.stdout);
    let shown = dom
        .split("<span id=\"time\">")
        .nth(1)
        .and_then(|rest| rest.split(" s<").next())
        .unwrap_or_else(|| panic!("no clock in the page: {dom:.400}"));
    let seconds: f64 = shown.parse().unwrap();
    // The default speed is 2x: 4 s of browser time replay about 8 recorded seconds (timer
    // granularity aside), or the whole recording when it is shorter.
    let recorded = recording.to_json_lines();
    let last_t = recorded
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v.get("t").and_then(serde_json::Value::as_f64))
        .fold(0.0_f64, f64::max);
    let expected = f64::min(6.0, last_t - 0.5);
    assert!(
        seconds >= expected,
        "the replay did not play: the clock shows {seconds} s after 4 s at 2x (expected >= {expected} s)"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn replay_page_renders_in_headless_chromium() {
    if !have_chromium() {
        return;
    }
    let (dir, html, _) = exchange_page("screenshot");
    let png = dir.join("out.png");
    let pixels = screenshot(
        &dir,
        &png,
        &format!("file://{}#t=7", html.display()),
        1000,
        700,
    );
    let mut colours: Vec<[u8; 3]> = pixels.clone();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "blank page: {} colours", colours.len());
    // The field is drawn: a good share of the pixels are the pitch green.
    let green = pixels
        .iter()
        .filter(|p| {
            i32::from(p[1]) > i32::from(p[0]) + 40 && i32::from(p[1]) > i32::from(p[2]) + 40
        })
        .count();
    assert!(
        green > pixels.len() / 10,
        "field not drawn ({green} green pixels)"
    );
    if let Ok(target) = std::env::var("EPICYCLE_SCREENSHOT") {
        std::fs::copy(&png, target).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The side panel shows what the paper is about: each robot's belief of its plan's fluents
/// (known true, known false, unknown), the radio's sent and lost messages, and the sensing
/// results. Opened paused at robot 2's first `sense-free-area` reading, the page's DOM has a belief
/// chip for `(area-free)` and the screenshot has the chips' colours in the side panel.
#[test]
fn replay_panel_shows_beliefs_messages_and_sensing() {
    if !Path::new(CHROMIUM).exists() {
        eprintln!("SKIPPED: {CHROMIUM} not found (apt-get install -y chromium)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("epicycle-viewer-panel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let html = dir.join("demo.html");
    let png = dir.join("panel.png");
    let options = epicycle_sim::ScenarioOptions {
        config: epicycle_sim::field::SimConfig {
            message_loss: 0.2,
            ..Default::default()
        },
        ..Default::default()
    };
    let (_, recording) = epicycle_sim::simulate("exchange", 1, &options).unwrap();
    let sensed = recording
        .frames
        .iter()
        .find(|f| f.events.iter().any(|e| e.kind == "sensed"))
        .expect("robot 2 senses the area")
        .t;
    epicycle_sim::write_replay_html(&recording, &html).unwrap();
    let url = format!("file://{}#t={sensed:.2}", html.display());
    let output = chromium(&dir.join("profile"))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&output.stdout);
    let belief = dom
        .split("<td class=\"belief\">")
        .nth(2)
        .unwrap_or_else(|| panic!("no belief cell for robot 2: {dom:.600}"));
    assert!(
        belief.starts_with("<span class=\"b-true\">area-free</span>")
            || belief.starts_with("<span class=\"b-false\">area-free</span>"),
        "robot 2's sensed (area-free) is known right after the reading: {belief:.200}"
    );
    assert!(
        dom.contains("senses (area-free): "),
        "sensing results listed"
    );
    let radio = dom.split("<div id=\"radio\">").nth(1).unwrap_or("");
    assert!(
        radio.starts_with("messages sent ") && !radio.starts_with("messages sent 0,"),
        "radio counters: {radio:.80}"
    );
    assert!(radio.contains("loss 0.2"), "{radio:.80}");
    let pixels = screenshot(&dir, &png, &url, 1200, 700);
    // The belief chips' fills (viewer/index.html): known true #2b8a3e, known false #862e2e,
    // counted in the side panel only (x > 660), where the pitch green is not drawn.
    let chip = |rgb: [u8; 3]| {
        pixels
            .iter()
            .enumerate()
            .filter(|(i, p)| i % 1200 > 660 && **p == rgb)
            .count()
    };
    let (known_true, known_false) = (chip([0x2b, 0x8a, 0x3e]), chip([0x86, 0x2e, 0x2e]));
    assert!(
        known_true > 300 && known_false > 300,
        "belief chips not drawn: {known_true} true, {known_false} false pixels"
    );
    if let Ok(target) = std::env::var("EPICYCLE_PANEL_SCREENSHOT") {
        std::fs::copy(&png, target).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
