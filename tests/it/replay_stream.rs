//! `headingd replay` streams: a file far larger than the memory it may use
//! goes through in constant memory, every record written as it comes.

use headingd::harness::TempDir;
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};

/// A raw stream of `copies` × the tumble scenario (2000 cycles, 55 bytes
/// each), written piece by piece.
fn big_stream(dir: &std::path::Path, copies: usize) -> std::path::PathBuf {
    let one = dir.join("one.bin");
    let st = Command::new(env!("CARGO_BIN_EXE_headingd"))
        .args(["sim", "--scenario", "tumble", "--speed", "0", "--output"])
        .arg(&one)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let bytes = std::fs::read(&one).unwrap();
    let big = dir.join("big.bin");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&big).unwrap());
    for _ in 0..copies {
        f.write_all(&bytes).unwrap();
    }
    f.flush().unwrap();
    big
}

/// Peak RSS of a live process from /proc, KiB.
fn hwm_kib(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

#[test]
fn a_file_larger_than_50_mb_replays_in_flat_memory_with_every_record() {
    let dir = TempDir::new("replay-big").unwrap();
    let copies = 500; // 55 MB, a million samples
    let big = big_stream(&dir.0, copies);
    let size = std::fs::metadata(&big).unwrap().len();
    assert!(size > 50 << 20, "{size} bytes");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_headingd"));
    cmd.args(["replay", "--progress"])
        .arg(&big)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: prctl is async-signal-safe and touches only the child: it
    // dies with the test's thread.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    let pid = child.id();
    let stderr = child.stderr.take().unwrap();
    let err = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
    // the records, read as they come; peak RSS looked at on the way
    let (mut att, mut lines, mut hwm) = (0usize, 0usize, 0u64);
    for l in BufReader::new(child.stdout.take().unwrap()).lines() {
        let l = l.unwrap();
        lines += 1;
        att += usize::from(l.starts_with("{\"class\":\"ATT\""));
        if lines % 20_000 == 0 {
            hwm = hwm.max(hwm_kib(pid).unwrap_or(0));
        }
    }
    // at the end of the output, if it is still there (VmHWM only grows;
    // it is the peak of the program itself, not of the forked test before
    // exec, which wait4's ru_maxrss would include)
    hwm = hwm.max(hwm_kib(pid).unwrap_or(0));
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    let err = err.join().unwrap();
    assert_eq!(att, 2000 * copies, "every sample gives its ATT");
    let peak_kib = hwm;
    assert!(hwm > 0, "no RSS read from /proc");
    // the whole file would be 53,711 KiB, the records several times that
    assert!(
        peak_kib < 32 * 1024,
        "peak RSS {peak_kib} KiB for a {size}-byte file"
    );
    // --progress: the final figures on stderr, then the summary
    assert!(
        err.lines()
            .any(|l| l.contains("samples/s, 100 % of") && l.contains("ETA 0 s")),
        "{err}"
    );
    assert!(
        err.lines()
            .last()
            .unwrap_or("")
            .starts_with("replay: 55000000 bytes, 1000000 samples"),
        "{err}"
    );
}

#[test]
fn without_a_terminal_or_the_flag_stderr_has_the_summary_alone() {
    let dir = TempDir::new("replay-quiet").unwrap();
    let big = big_stream(&dir.0, 3);
    let out = Command::new(env!("CARGO_BIN_EXE_headingd"))
        .arg("replay")
        .arg(&big)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("replay: 330000 bytes, 6000 samples"),
        "{err}"
    );
    let att = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("{\"class\":\"ATT\""))
        .count();
    assert_eq!(att, 6000);
}
