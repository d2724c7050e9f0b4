//! epicycle-coord (placeholder until its issue lands).
