//! What every decoder counts: frames that passed, and every byte it dropped,
//! under exactly one reason. Shared by all module families so that status
//! reports and tests read the same fields whatever the protocol.

/// Why bytes were dropped, and how many frames came through. Every field but
/// `frames` counts bytes; `dropped_bytes` is their sum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct DecodeCounters {
    /// Frames that passed every check.
    pub frames: u64,
    /// Bytes dropped because no frame could start there (not a sync byte).
    pub bad_header: u64,
    /// Bytes dropped because a frame start was followed by an unknown type
    /// (or a well-framed message this daemon does not use).
    pub unknown_type: u64,
    /// Bytes dropped because a candidate frame's check did not match.
    pub bad_checksum: u64,
    /// Bytes dropped because a candidate frame's length was impossible.
    pub bad_length: u64,
    /// Bytes dropped because a checked frame did not hold what its type says.
    pub malformed: u64,
}

impl DecodeCounters {
    /// All bytes dropped, whatever the reason.
    pub fn dropped_bytes(&self) -> u64 {
        self.bad_header + self.unknown_type + self.bad_checksum + self.bad_length + self.malformed
    }
}
