//! The SuperChip (SC) variants of F8, F6 and F4: 128 bytes of cartridge RAM, written at
//! $1000-$107F and read at $1080-$10FF, on top of the usual bank switching.
//!
//! As in Stella, reading the write port returns the ROM byte underneath (the RAM does not
//! drive the bus), writing the read port does nothing, and the RAM is refilled from the
//! system RNG at every console reset.

/// Offsets below this are the RAM ports.
pub const PORTS_END: u16 = 0x0100;

/// The offset of the read port, where the RAM shows.
pub const READ_PORT: usize = 0x0080;

/// The RAM cell a port offset addresses, and whether it is the write port.
pub fn port(offset: u16) -> (usize, bool) {
    ((offset & 0x7f) as usize, offset < 0x0080)
}
