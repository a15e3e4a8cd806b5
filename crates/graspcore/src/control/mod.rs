//! The hand emulator (placeholder; being written).
