//! The per-sample `ATT` line written by hand: the same bytes serde_json
//! writes for [`Att`], at a fraction of the cost (field names are constants,
//! numbers rounded to at most six decimals are printed from integers).
//!
//! `ATT` is the one record sent per sample, so it is the hot path of the
//! whole daemon (`replay` spent ~40 % of its time in serde_json's generic
//! float and map code). Every other record still goes through serde. The
//! tests compare this writer with serde_json's output for many random
//! records, and a field added to [`Att`] does not compile until it is
//! written here.

use super::att::Att;
use std::sync::Arc;

/// A record's numbers and field names, gathered in a fixed buffer and
/// copied into the output once: one copy per run of fields instead of one
/// short copy per key, sign, digit group and point. The buffer is borrowed
/// ([`TailBuf`]), so a writer of many records zeroes it once, and the length
/// stays in a register (no store into the buffer can reach it).
pub(crate) struct Tail<'a> {
    b: &'a mut [u8; TAIL],
    n: usize,
}

/// The buffer a [`Tail`] gathers into. Bytes past what a record wrote are
/// never read, so one buffer serves record after record.
#[derive(Clone)]
pub struct TailBuf([u8; TAIL]);

impl Default for TailBuf {
    fn default() -> TailBuf {
        TailBuf([0u8; TAIL])
    }
}

impl std::fmt::Debug for TailBuf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TailBuf")
    }
}

/// Room for every field written between two flushes: a key is at most 24
/// bytes, a number at most 25 (serde_json's longest f64, or 17 on the fast
/// path), and no run holds more than 20 fields (the longest, an `ATT` line
/// with every field, reaches about 830 bytes). The fast paths of numbers and
/// times need [`WINDOW`] bytes free past the end; they, like `put`, refuse
/// rather than overflow.
const TAIL: usize = 1024;

impl<'a> Tail<'a> {
    pub(crate) fn new(buf: &'a mut TailBuf) -> Tail<'a> {
        Tail {
            b: &mut buf.0,
            n: 0,
        }
    }

    #[inline(always)]
    pub(crate) fn put(&mut self, s: &[u8]) {
        if let Some(dst) = self.b.get_mut(self.n..self.n + s.len()) {
            dst.copy_from_slice(s);
            self.n += s.len();
        }
    }

    #[inline(always)]
    fn byte(&mut self, c: u8) {
        if let Some(dst) = self.b.get_mut(self.n) {
            *dst = c;
            self.n += 1;
        }
    }

    /// Bytes gathered so far.
    pub(crate) fn len(&self) -> usize {
        self.n
    }

    /// The bytes gathered from position `start` on.
    pub(crate) fn since(&self, start: usize) -> &[u8] {
        self.b.get(start..self.n).unwrap_or_default()
    }

    /// Moves what was gathered to `out`.
    pub(crate) fn flush(&mut self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.b[..self.n]);
        self.n = 0;
    }

    /// `v` as serde_json prints it; see [`write_f64`]. Inlined, so the
    /// length stays in a register across a record's fields.
    #[inline(always)]
    pub(crate) fn num(&mut self, v: f64) {
        match micros(v) {
            Some(micros) => self.decimal(v, micros),
            None => self.n = general(self.b, self.n, v),
        }
    }

    /// `v`, whose `micros` are known, on the fast path.
    #[inline(always)]
    fn decimal(&mut self, v: f64, micros: u64) {
        // digits go straight into the buffer (a window that cannot be had
        // near its end, never reached by a record, refuses as `put`)
        if let Some(dst) = self
            .b
            .get_mut(self.n..self.n + WINDOW)
            .and_then(|w| <&mut [u8; WINDOW]>::try_from(w).ok())
        {
            self.n += decimal(dst, v.is_sign_negative(), micros);
        }
    }

    /// `key` then `v`, for a present number; nothing for `None`. On the
    /// fast path the key and the digits share one window: one bounds check.
    #[inline(always)]
    pub(crate) fn field(&mut self, key: &[u8], v: Option<f64>) {
        let Some(v) = v else {
            return;
        };
        match micros(v) {
            Some(micros) if key.len() > KEY_MAX => {
                self.put(key);
                self.decimal(v, micros);
            }
            Some(micros) => {
                if let Some(w) = self
                    .b
                    .get_mut(self.n..self.n + KEY_MAX + WINDOW)
                    .and_then(|w| <&mut [u8; KEY_MAX + WINDOW]>::try_from(w).ok())
                {
                    let (k, rest) = w.split_at_mut(key.len());
                    k.copy_from_slice(key);
                    if let Some(dst) = rest.first_chunk_mut::<WINDOW>() {
                        self.n += key.len() + decimal(dst, v.is_sign_negative(), micros);
                    }
                }
            }
            None => {
                self.put(key);
                self.n = general(self.b, self.n, v);
            }
        }
    }

    /// [`Self::field`], its bytes copied from `memo` when the value is the
    /// one it holds, and kept there when it is not.
    #[inline(always)]
    fn field_kept(&mut self, key: &[u8], v: Option<f64>, memo: &mut FieldMemo) {
        let Some(x) = v else {
            return;
        };
        if memo.len != 0 && memo.bits == x.to_bits() {
            if let Some(w) = self
                .b
                .get_mut(self.n..self.n + MEMO)
                .and_then(|w| <&mut [u8; MEMO]>::try_from(w).ok())
            {
                // bytes past the field's are scratch, as the window's are
                *w = memo.bytes;
                self.n += memo.len;
            }
            return;
        }
        let start = self.n;
        self.field(key, v);
        *memo = FieldMemo::NONE;
        if let Some(bytes) = self.b.get(start..self.n).filter(|b| b.len() <= MEMO) {
            memo.bytes[..bytes.len()].copy_from_slice(bytes);
            memo.len = bytes.len();
            memo.bits = x.to_bits();
        }
    }

    /// `[a,b,c]`.
    pub(crate) fn array3(&mut self, v: &[f64; 3]) {
        self.byte(b'[');
        self.num(v[0]);
        self.byte(b',');
        self.num(v[1]);
        self.byte(b',');
        self.num(v[2]);
        self.byte(b']');
    }

    /// A decimal integer.
    pub(crate) fn uint(&mut self, mut n: u64) {
        let mut d = [0u8; 20];
        let mut i = d.len();
        loop {
            i -= 1;
            d[i] = b'0' + (n % 10) as u8;
            n /= 10;
            if n == 0 {
                break;
            }
        }
        self.put(&d[i..]);
    }

    /// `Timestamp`'s Display (ISO 8601, milliseconds) in quotes, without
    /// the formatter machinery: from integers for times from 1970 to 2255,
    /// where they round as `Display`'s floating-point division does;
    /// anything else through `Display` itself.
    #[inline(always)]
    pub(crate) fn time(&mut self, t: crate::time::Timestamp) {
        let mut date = Date::NONE;
        self.time_on(t, &mut date);
    }

    /// [`Self::time`], the date's bytes taken from `date` when the day is
    /// the one it holds (and kept there for the next time).
    #[inline(always)]
    fn time_on(&mut self, t: crate::time::Timestamp, date: &mut Date) {
        let window = self
            .b
            .get_mut(self.n..self.n + WINDOW)
            .and_then(|w| <&mut [u8; WINDOW]>::try_from(w).ok());
        match (window, u64::try_from(t.0)) {
            (Some(dst), Ok(us)) if us < EXACT_US => {
                iso_time(dst, us, date);
                self.n += 26;
            }
            _ => self.n = general_time(self.b, self.n, t),
        }
    }
}

// The slow paths take the buffer and the length, not the `Tail`: a tail
// whose address is never taken stays in registers, and stores into its
// buffer cannot be taken to reach its length.

/// `v` through serde_json's own formatter at `n` in `b` (not a short
/// decimal, or not finite: serde_json's choice then is `null`); the length
/// after it.
#[cold]
#[inline(never)]
fn general(b: &mut [u8; TAIL], n: usize, v: f64) -> usize {
    let mut d = [0u8; 32];
    let mut w = &mut d[..];
    let mut t = Tail { b, n };
    if serde_json::to_writer(&mut w, &v).is_ok() {
        let len = 32 - w.len();
        t.put(&d[..len]);
    }
    t.n
}

/// `t` through `Display`, quoted, at `n` in `b`; the length after it.
#[cold]
#[inline(never)]
fn general_time(b: &mut [u8; TAIL], n: usize, t: crate::time::Timestamp) -> usize {
    let text = format!("\"{t}\"");
    let mut t = Tail { b, n };
    t.put(text.as_bytes());
    t.n
}

/// Below 2⁵³ µs (the year 2255) a time's microseconds are exact as f64 and
/// `us / 1000.0` is within 2⁻¹⁰ ms of the true quotient, closer than any
/// quotient of an integer by 1000 comes to a half millisecond without
/// being one: `Display`'s `round(us / 1000.0)` is `(us + 500) / 1000`.
const EXACT_US: u64 = 1 << 53;

/// The first eleven bytes of a time, `"YYYY-MM-DD`, of one day after the
/// epoch: the date changes once a day, the rest of a time every line.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Date {
    day: u64,
    /// `"YYYY-MM` and `-DD`, as [`iso_time`] stores them.
    words: [u64; 2],
}

impl Date {
    /// No day: the next time makes its date.
    const NONE: Date = Date {
        day: u64::MAX,
        words: [0; 2],
    };

    /// The date of `day` days after the epoch (1970 to 2255).
    #[cold]
    fn of(day: u64) -> Date {
        let (y, mo, d) = crate::time::civil_from_days(day as i64);
        // every field is in range here: y in 1970..=2255, the rest by construction
        let y = y as u32;
        let year =
            u64::from(DIGITS3[(y / 10) as usize % 1000]) | u64::from(b'0' + (y % 10) as u8) << 24;
        Date {
            day,
            words: [
                u64::from(b'"') | year << 8 | u64::from(b'-') << 40 | two_digits(mo) << 48,
                u64::from(b'-') | two_digits(d) << 8,
            ],
        }
    }
}

/// `v` (below 100) as two ASCII digits, the first in the lowest byte.
#[inline(always)]
fn two_digits(v: u32) -> u64 {
    u64::from(DIGITS3[v as usize % 1000] >> 8)
}

/// `"YYYY-MM-DDThh:mm:ss.mmmZ"` (26 bytes, quotes included) of `us`
/// microseconds after the epoch (below [`EXACT_US`]) into `dst`, as eight-
/// byte stores each of which overwrites only the scratch the one before
/// left; the date from `date`, made again there when the day is another.
#[inline(always)]
fn iso_time(dst: &mut [u8; WINDOW], us: u64, date: &mut Date) {
    let ms_total = (us + 500) / 1000;
    let secs = ms_total / 1000;
    let ms = (ms_total % 1000) as usize;
    let day = secs / 86_400;
    let sod = (secs % 86_400) as u32;
    if date.day != day {
        *date = Date::of(day);
    }
    let two = two_digits;
    let c = |b: u8| u64::from(b);
    store(dst, 0, date.words[0]);
    store(
        dst,
        8,
        date.words[1] | c(b'T') << 24 | two(sod / 3600) << 32 | c(b':') << 48,
    );
    store(
        dst,
        15,
        two(sod / 60 % 60) | c(b':') << 16 | two(sod % 60) << 24 | c(b'.') << 40,
    );
    store(
        dst,
        21,
        u64::from(DIGITS3[ms % 1000]) | c(b'Z') << 24 | c(b'"') << 32,
    );
}

/// Appends `v` as serde_json would print it (shortest round-trip form).
///
/// Fast path: a finite value in [1e-5, 1e9) in magnitude (or zero) that is exactly a
/// decimal with at most six fractional digits (every rounded quantity here)
/// is printed from integers, trailing zeros trimmed, keeping one (`1.0`).
/// Doubles that close are spaced far below 1e-6, so no shorter decimal maps
/// to the same double and this is the shortest form. Anything else goes to
/// serde_json's own formatter.
pub fn write_f64(out: &mut Vec<u8>, v: f64) {
    let mut buf = TailBuf::default();
    let mut t = Tail::new(&mut buf);
    t.num(v);
    t.flush(out);
}

/// `|v| · 10⁶` when `v` takes the fast path of [`write_f64`]: finite, zero
/// or in [1e-5, 1e9) in magnitude, and `n / 10⁶` rounded is `|v|` for the
/// integer `n` nearest `|v| · 10⁶`.
#[inline(always)]
fn micros(v: f64) -> Option<u64> {
    let a = v.abs();
    // serde_json switches to exponent notation below 1e-5; positive
    // doubles order as their bit patterns, so one unsigned comparison
    // tests the range (NaN and infinities lie above it)
    let bits = a.to_bits();
    if bits.wrapping_sub(MIN_FAST) >= MAX_FAST - MIN_FAST {
        return (bits == 0).then_some(0);
    }
    // the nearest integer: below 2⁵², `x + 2⁵²` lands where doubles are
    // the integers, its low bits the integer (ties to even; a tie is no
    // six-place decimal and fails the check below). The division is the
    // cheapest exact test measured (an integer comparison of the scaled
    // significands costs more).
    let shifted = a * 1e6 + TWO_52;
    let n = shifted.to_bits() - TWO_52.to_bits();
    ((shifted - TWO_52) / 1e6 == a).then_some(n)
}

/// The bit patterns of 1e-5 and 1e9, the ends of the fast path.
const MIN_FAST: u64 = 1e-5f64.to_bits();
const MAX_FAST: u64 = 1e9f64.to_bits();

/// 2⁵²: above it every double is an integer (and `10⁹ · 10⁶` is below it).
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// The widest number [`decimal`] writes (17 bytes) plus the slack of its
/// whole-word stores.
const WINDOW: usize = 32;

/// The longest key [`Tail::field`] writes in the window of its number.
const KEY_MAX: usize = 24;

/// `-` if `neg`, then `micros / 10⁶` (below 10¹⁵) with its integer part and
/// one to six decimals, trailing zeros trimmed (`12.5`, `-0.0`, `3.0`),
/// into `dst`; the bytes written. Digits come three at a time from
/// [`DIGITS3`] and are stored as whole words; bytes past the returned
/// length are scratch.
#[inline(always)]
fn decimal(dst: &mut [u8; WINDOW], neg: bool, micros: u64) -> usize {
    dst[0] = b'-';
    let mut p = usize::from(neg);
    let int = micros / 1_000_000;
    let frac = (micros % 1_000_000) as u32;
    if int < 1000 {
        p = leading3(dst, p, int as u32);
    } else if int < 1_000_000 {
        p = leading3(dst, p, int as u32 / 1000);
        store(dst, p, u64::from(DIGITS3[(int % 1000) as usize]));
        p += 3;
    } else {
        p = long_int(dst, p, int);
    }
    let w = u64::from(DIGITS3[(frac / 1000) as usize])
        | (u64::from(DIGITS3[(frac % 1000) as usize]) << 24);
    // trailing '0's are the high bytes of the six that xor to zero; at
    // least one decimal stays
    let zeros = (((w ^ 0x3030_3030_3030) << 16).leading_zeros() / 8).min(5) as usize;
    store(dst, p, u64::from(b'.') | (w << 8));
    p + 7 - zeros
}

/// `x` (below 1000) without leading zeros at `p`; the position after it.
#[inline(always)]
fn leading3(dst: &mut [u8; WINDOW], p: usize, x: u32) -> usize {
    let d = LEADING3[x as usize % 1000];
    // the length byte lands past the digits, where the next store writes
    store(dst, p, u64::from(d));
    // the mask tells the compiler what the table holds (1 to 3)
    p + (d >> 24 & 3) as usize
}

/// "0" to "999" as ASCII without leading zeros, the first digit in the
/// lowest byte, the number of digits in the highest.
static LEADING3: [u32; 1000] = {
    let mut t = [0u32; 1000];
    let mut i = 0;
    while i < 1000 {
        let len = 1 + (i >= 10) as u32 + (i >= 100) as u32;
        t[i] = DIGITS3[i] >> (8 * (3 - len)) | len << 24;
        i += 1;
    }
    t
};

/// An integer part of a million or more (below 10⁹), digit by digit.
#[cold]
#[inline(never)]
fn long_int(dst: &mut [u8; WINDOW], p: usize, mut int: u64) -> usize {
    let mut d = [0u8; 20];
    let mut i = d.len();
    loop {
        i -= 1;
        d[i] = b'0' + (int % 10) as u8;
        int /= 10;
        if int == 0 {
            break;
        }
    }
    let len = d.len() - i;
    if let Some(w) = dst.get_mut(p..p + len) {
        w.copy_from_slice(&d[i..]);
    }
    // at most ten (a sign and nine digits): saying so spares the caller
    // a bounds check
    (p + len).min(WINDOW - 8)
}

/// The low bytes of `word` at `at` (eight bytes stored, the window's slack
/// taking what lies past the number).
#[inline(always)]
fn store(dst: &mut [u8; WINDOW], at: usize, word: u64) {
    if let Some(d) = dst.get_mut(at..at + 8) {
        d.copy_from_slice(&word.to_le_bytes());
    }
}

/// "000" to "999" as ASCII, the first digit in the lowest byte.
static DIGITS3: [u32; 1000] = {
    let mut t = [0u32; 1000];
    let mut i = 0;
    while i < 1000 {
        let d = [i / 100, i / 10 % 10, i % 10];
        t[i] = (b'0' as u32 + d[0] as u32)
            | ((b'0' as u32 + d[1] as u32) << 8)
            | ((b'0' as u32 + d[2] as u32) << 16);
        i += 1;
    }
    t
};

#[cfg(test)]
fn write_time(out: &mut Vec<u8>, t: crate::time::Timestamp) {
    let mut buf = TailBuf::default();
    let mut b = Tail::new(&mut buf);
    b.time(t);
    // without the quotes
    out.extend_from_slice(&b.b[1..b.n - 1]);
}

/// Whether `s` is printable ASCII without `"` and `\\`: JSON that needs no
/// escape. Every byte is tested (no early exit), so the loop is vectorised.
#[inline]
fn plain(s: &str) -> bool {
    s.bytes().fold(true, |ok, b| ok & plain_byte(b))
}

/// Whether `b` is printable ASCII other than `"` and `\\`.
#[inline(always)]
fn plain_byte(b: u8) -> bool {
    (b.wrapping_sub(0x20) < 0x5F) & (b != b'"') & (b != b'\\')
}

/// A JSON string: as is when it needs no escape, else through serde_json.
pub(crate) fn write_str(out: &mut Vec<u8>, s: &str) {
    if plain(s) {
        out.push(b'"');
        out.extend_from_slice(s.as_bytes());
        out.push(b'"');
    } else {
        let _ = serde_json::to_writer(&mut *out, s);
    }
}

/// A string known to need no escape (a `&'static str` of the core's own),
/// into the tail; anything else is flushed and goes through [`write_str`].
/// Inlined, so the tail's address is never taken.
#[inline(always)]
pub(crate) fn tail_str(t: &mut Tail<'_>, out: &mut Vec<u8>, s: &str) {
    if s.len() <= 32 && plain(s) {
        t.byte(b'"');
        t.put(s.as_bytes());
        t.byte(b'"');
    } else {
        t.flush(out);
        write_str(out, s);
    }
}

/// What a writer of many `ATT` lines keeps from one to the next: the buffer
/// they are gathered in (zeroed once), and which device's line start the
/// buffer still holds from the last line.
#[derive(Clone, Debug)]
pub struct AttWriter {
    buf: TailBuf,
    /// The device, and the length of `{"class":"ATT","device":…,"time":`
    /// at the start of `buf`, when the last line was gathered whole.
    head: Option<(Arc<str>, usize)>,
    /// The date of the last line's time.
    date: Date,
    /// The two fields that seldom change from one line to the next: the
    /// heading's uncertainty (it follows the calibration, once a second)
    /// and the temperature.
    unc: FieldMemo,
    temp: FieldMemo,
}

/// A field's bytes (key and number) for the bit pattern of its last value.
#[derive(Clone, Copy, Debug)]
struct FieldMemo {
    bits: u64,
    /// 0: nothing kept.
    len: usize,
    bytes: [u8; MEMO],
}

/// Room for a kept field: the longest key (24 bytes) and a fast-path
/// number (17) fit.
const MEMO: usize = 48;

impl FieldMemo {
    const NONE: FieldMemo = FieldMemo {
        bits: 0,
        len: 0,
        bytes: [0; MEMO],
    };
}

impl Default for AttWriter {
    fn default() -> AttWriter {
        AttWriter {
            buf: TailBuf::default(),
            head: None,
            date: Date::NONE,
            unc: FieldMemo::NONE,
            temp: FieldMemo::NONE,
        }
    }
}

/// Appends `a` as one JSON object (no newline), byte for byte what
/// `serde_json::to_writer(out, a)` writes, through `w`, which a writer of
/// many records keeps: a line of the same device as the last starts from
/// the bytes it left (one record alone: `Record::write_json`).
pub fn write_att_with(a: &Att, out: &mut Vec<u8>, w: &mut AttWriter) {
    // exhaustive on purpose: a field added to Att does not compile here
    // until it is written
    let Att {
        class,
        device,
        time,
        heading,
        mag_st,
        mheading,
        heading_unc_deg,
        pitch,
        roll,
        rot,
        dip,
        mag_len,
        mag_x,
        mag_y,
        mag_z,
        acc_len,
        acc_x,
        acc_y,
        acc_z,
        gyro_x,
        gyro_y,
        gyro_z,
        temp,
    } = a;
    out.reserve(512 + device.len());
    let start = out.len();
    let att = *class == "ATT";
    let kept = w.head.take().filter(|(d, _)| att && Arc::ptr_eq(d, device));
    let mut t = Tail::new(&mut w.buf);
    if let Some((_, len)) = kept {
        t.n = len;
    } else {
        // the class every ATT has, and one-letter statuses, as constant-length
        // stores; any other string as `tail_str`
        if att {
            t.put(b"{\"class\":\"ATT\",\"device\":");
        } else {
            t.put(b"{\"class\":");
            tail_str(&mut t, out, class);
            t.put(b",\"device\":");
        }
        tail_str(&mut t, out, device);
        t.put(b",\"time\":");
    }
    let head = t.n;
    t.time_on(*time, &mut w.date);
    t.field(b",\"heading\":", *heading);
    t.put(b",\"mag_st\":");
    match mag_st.as_bytes() {
        &[c] if plain_byte(c) => t.put(&[b'"', c, b'"']),
        _ => tail_str(&mut t, out, mag_st),
    }
    t.field(b",\"mheading\":", *mheading);
    t.field_kept(b",\"heading_unc_deg\":", *heading_unc_deg, &mut w.unc);
    t.field(b",\"pitch\":", *pitch);
    t.field(b",\"roll\":", *roll);
    t.field(b",\"rot\":", *rot);
    t.field(b",\"dip\":", *dip);
    t.field(b",\"mag_len\":", *mag_len);
    t.field(b",\"mag_x\":", *mag_x);
    t.field(b",\"mag_y\":", *mag_y);
    t.field(b",\"mag_z\":", *mag_z);
    t.field(b",\"acc_len\":", *acc_len);
    t.field(b",\"acc_x\":", *acc_x);
    t.field(b",\"acc_y\":", *acc_y);
    t.field(b",\"acc_z\":", *acc_z);
    t.field(b",\"gyro_x\":", *gyro_x);
    t.field(b",\"gyro_y\":", *gyro_y);
    t.field(b",\"gyro_z\":", *gyro_z);
    t.field_kept(b",\"temp\":", *temp, &mut w.temp);
    t.byte(b'}');
    // nothing flushed before the end: the line's start stays in the buffer
    if att && out.len() == start {
        w.head = Some((device.clone(), head));
    }
    t.flush(out);
}

#[cfg(test)]
mod tests;
