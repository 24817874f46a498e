//! CRC-16/XMODEM (polynomial 0x1021, initial value 0, no reflection, no final
//! XOR), the check VectorNav's `*XXXX` and HiPNUC's frames use. Bitwise: at
//! a few hundred frames a second a table buys nothing worth its 512 bytes.

/// Continues a CRC over `bytes` from `crc` (start with 0).
pub fn update(mut crc: u16, bytes: &[u8]) -> u16 {
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// CRC-16/XMODEM of `bytes`.
pub fn crc16(bytes: &[u8]) -> u16 {
    update(0, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_check_value_and_chaining() {
        // The catalogue check value of CRC-16/XMODEM.
        assert_eq!(crc16(b"123456789"), 0x31C3);
        assert_eq!(update(crc16(b"1234"), b"56789"), 0x31C3);
        assert_eq!(crc16(b""), 0);
    }
}
