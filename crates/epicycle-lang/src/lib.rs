//! epicycle-lang (placeholder until its issue lands).
