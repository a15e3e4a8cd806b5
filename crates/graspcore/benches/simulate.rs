//! Criterion bench of the hand emulator (placeholder; being written).

fn main() {}
