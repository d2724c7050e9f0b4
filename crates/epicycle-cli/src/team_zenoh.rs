//! `epicycle team --transport zenoh`: one OS process per robot over Zenoh on loopback.

use crate::exit::{self, Exit};
use crate::team::TeamArgs;
use epicycle_coord::RoleSet;

#[cfg(not(feature = "zenoh"))]
pub fn run(_args: &TeamArgs, _roles: RoleSet) -> Exit {
    eprintln!(
        "error: this epicycle was built without Zenoh\n  = help: build with `cargo build --release -p epicycle-cli --features zenoh`"
    );
    exit::UNSUPPORTED
}

#[cfg(feature = "zenoh")]
pub fn run(_args: &TeamArgs, _roles: RoleSet) -> Exit {
    // TODO(#6): spawn one `epicycle team-robot` process per robot over Zenoh.
    eprintln!("error: the Zenoh team runner is not written yet");
    exit::UNSUPPORTED
}
