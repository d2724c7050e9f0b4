//! `epicycle robot`'s command line: a bad endpoint or a missing one is a usage error that
//! names the flag and what is wrong (exit 30), with or without the `zenoh` feature.

mod common;
use common::epicycle;

fn stderr_of(args: &[&str]) -> (Option<i32>, String) {
    let out = epicycle(args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_bad_endpoint_names_the_flag_and_the_problem() {
    for (flag, value, why) in [
        ("--connect", "tcp/10.0.0.2", "no port after the host"),
        ("--connect", "10.0.0.2:7447", "no protocol"),
        ("--listen", "udp/0.0.0.0:7447", "tcp only"),
        (
            "--listen",
            "tcp/0.0.0.0:99999",
            "not a port from 1 to 65535",
        ),
        ("--connect", "tcp/::1:7447", "in brackets"),
    ] {
        let (code, err) = stderr_of(&["robot", "--id", "1", flag, value]);
        assert_eq!(code, Some(30), "{flag} {value}: {err}");
        assert!(
            err.contains(&format!("'{value}' for '{flag} <ENDPOINT>'")),
            "{err}"
        );
        assert!(err.contains(why), "{flag} {value}: {err}");
        assert!(err.contains("expected tcp/HOST:PORT"), "{err}");
    }
}

#[test]
fn a_robot_without_endpoints_or_outside_its_team_is_refused() {
    let (code, err) = stderr_of(&["robot", "--id", "1"]);
    assert_eq!(code, Some(30), "{err}");
    assert!(err.contains("needs --listen or --connect"), "{err}");
    let (code, err) = stderr_of(&[
        "robot",
        "--id",
        "4",
        "--robots",
        "3",
        "--listen",
        "tcp/127.0.0.1:7447",
    ]);
    assert_eq!(code, Some(30), "{err}");
    assert!(
        err.contains("--id 4 is not in the team of --robots 3"),
        "{err}"
    );
    let (code, err) = stderr_of(&["robot", "--id", "0", "--listen", "tcp/127.0.0.1:7447"]);
    assert_eq!(code, Some(30), "{err}");
    assert!(err.contains("--id <ID>"), "{err}");
}

#[cfg(not(feature = "zenoh"))]
#[test]
fn without_zenoh_a_valid_robot_says_how_to_build_it() {
    let (code, err) = stderr_of(&["robot", "--id", "1", "--listen", "tcp/127.0.0.1:7447"]);
    assert_eq!(code, Some(31), "{err}");
    assert!(err.contains("--features zenoh"), "{err}");
}
