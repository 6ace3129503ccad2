//! The C ABI (`tr_*`): thin adapters over the Rust core. See `include/tonge_ramesh.h`.
