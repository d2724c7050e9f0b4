//! epicycle-task (placeholder until its issue lands).
