//! The `epicycle` binary.
fn main() {
    println!("epicycle {}", env!("CARGO_PKG_VERSION"));
}
