//! Load figures of the live daemon (a measurement, not a test): the
//! `headingd` binary on a pty fed at `--rate` Hz × `--speed`, `--clients`
//! clients on its socket (default 1). Reports the daemon's CPU (% of one
//! core, from /proc/PID/stat), its RSS over the run (from /proc/PID/status)
//! and the latency from the last byte of a cycle written into the pty master
//! to its ATT line read by a client (p50/p99/max), for the first client the
//! daemon writes to and the last, and the worst p99 of all of them.
//!
//! ```text
//! cargo build --release && cargo run --release --example live_load -- --rate 200 --speed 1 --seconds 60
//! cargo run --release --example live_load -- --rate 1000 --speed 2.1 --clients 64 --batch-ms 1
//! cargo run --release --example live_load -- --absent 60     # CPU while the device is missing
//! cargo run --release --example live_load -- --bin /path/to/other/headingd ...   # another build
//! ```

use headingd_core::protocol::witmotion::{encoder, Scales};
use headingd_core::time::Timestamp;
use headingd_lab::sim::link::{write_all_patiently, PtyLink};
use headingd_lab::sim::{generate, stream, Scenario};
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

struct Args {
    rate: f64,
    speed: f64,
    seconds: f64,
    absent: Option<f64>,
    clients: usize,
    batch_ms: Option<f64>,
    bin: Option<PathBuf>,
}

fn args() -> Args {
    let mut a = Args {
        rate: 200.0,
        speed: 1.0,
        seconds: 60.0,
        absent: None,
        clients: 1,
        batch_ms: None,
        bin: None,
    };
    let v: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i + 1 < v.len() {
        if v[i] == "--bin" {
            a.bin = Some(PathBuf::from(&v[i + 1]));
            i += 2;
            continue;
        }
        let x: f64 = v[i + 1].parse().expect("a number");
        match v[i].as_str() {
            "--clients" => a.clients = (x as usize).max(1),
            "--batch-ms" => a.batch_ms = Some(x),
            "--rate" => a.rate = x,
            "--speed" => a.speed = x,
            "--seconds" => a.seconds = x,
            "--absent" => a.absent = Some(x),
            other => panic!("unknown flag {other}"),
        }
        i += 2;
    }
    a
}

fn headingd_bin() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/release/examples/live_load -> target/release/headingd
    exe.parent().unwrap().parent().unwrap().join("headingd")
}

/// CPU seconds (user, system) of a process.
fn cpu_us(pid: u32) -> (f64, f64) {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let after = &s[s.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let tck = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    (
        f[11].parse::<f64>().unwrap() / tck,
        f[12].parse::<f64>().unwrap() / tck,
    )
}

/// CPU seconds (user + system) of a process: the scheduler's run time of
/// each of its threads (/proc/PID/task/*/schedstat, nanoseconds), finer than
/// the clock ticks of /proc/PID/stat. Threads that ended are not counted;
/// the daemon's threads live as long as it does.
fn cpu_s(pid: u32) -> f64 {
    let mut ns = 0u64;
    if let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
        for t in tasks.flatten() {
            if let Ok(s) = std::fs::read_to_string(t.path().join("schedstat")) {
                ns += s
                    .split_whitespace()
                    .next()
                    .and_then(|v| v.parse::<u64>().ok())
                    .unwrap_or(0);
            }
        }
    }
    ns as f64 / 1e9
}

fn rss_kib(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    s.lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn spawn(dir: &std::path::Path, device: &std::path::Path, rate: f64, a: &Args) -> Child {
    let cfg = dir.join("h.toml");
    let batch = a
        .batch_ms
        .map(|b| format!("batch_ms = {b:?}\n"))
        .unwrap_or_default();
    std::fs::write(
        &cfg,
        format!(
            "[device]\npath = \"{}\"\nbaud = 921600\nrate_hz = {rate}\n[output]\nsocket = \"{}\"\nmax_clients = {}\n{batch}",
            device.display(),
            dir.join("s.sock").display(),
            a.clients.max(64),
        ),
    )
    .unwrap();
    let bin = a.bin.clone().unwrap_or_else(headingd_bin);
    let mut child = Command::new(bin)
        .arg("run")
        .arg("--config")
        .arg(&cfg)
        .env("RUST_LOG", "info")
        .stderr(Stdio::piped())
        .spawn()
        .expect("build the binary first: cargo build --release");
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains("headingd serving") {
        line.clear();
        assert!(err.read_line(&mut line).unwrap() > 0, "daemon exited");
    }
    std::thread::spawn(move || for _ in err.lines() {});
    child
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let a = args();
    let dir = headingd::harness::TempDir::new("live-load").unwrap();
    if let Some(secs) = a.absent {
        let mut child = spawn(&dir.0, &dir.0.join("missing"), 10.0, &a);
        let (c0, t0) = (cpu_s(child.id()), Instant::now());
        std::thread::sleep(Duration::from_secs_f64(secs));
        let cpu = (cpu_s(child.id()) - c0) / t0.elapsed().as_secs_f64() * 100.0;
        println!(
            "| device absent, waiting | {secs:.0} s | CPU {cpu:.3} % of a core | RSS {} KiB |",
            rss_kib(child.id())
        );
        let _ = child.kill();
        let _ = child.wait();
        return;
    }
    let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
    let mut child = spawn(&dir.0, link.path(), a.rate, &a);
    let pid = child.id();

    // 60 s of scenario at the rate, repeated; each cycle carries its own
    // module time (0x50), so its ATT names it: cycle i has time start + i/rate
    let mut sc = Scenario::tumble();
    sc.rate_hz = a.rate;
    sc.duration_s = 60.0;
    let sim = generate(&sc, 1);
    let bodies: Vec<Vec<u8>> = sim
        .iter()
        .map(|s| {
            let mut b = Vec::new();
            stream::encode_sample(s, false, &Scales::default(), &mut b);
            b
        })
        .collect();
    let total = (a.seconds * a.rate * a.speed) as usize;
    let start = Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 0).unwrap();
    let time_of = |i: usize| Timestamp(start.0 + (i as f64 * 1e6 / a.rate).round() as i64);
    let index: HashMap<String, usize> = (0..total).map(|i| (time_of(i).to_string(), i)).collect();
    // nanoseconds from t0 at which cycle i was written; 0 = not yet
    let written: Arc<Vec<AtomicU64>> = Arc::new((0..total).map(|_| AtomicU64::new(0)).collect());
    let t0 = Instant::now();

    let sock = dir.0.join("s.sock");
    let index = Arc::new(index);
    let (connected_tx, connected) = std::sync::mpsc::channel();
    let readers: Vec<_> = (0..a.clients)
        .map(|k| {
            let (written, index, sock) = (written.clone(), index.clone(), sock.clone());
            let connected_tx = connected_tx.clone();
            std::thread::spawn(move || {
                // connected one after the other: the hub writes to them in
                // this order, so client 0 is the first served and the last
                // the last
                let s = std::os::unix::net::UnixStream::connect(&sock).unwrap();
                let mut lines = BufReader::new(s.try_clone().unwrap()).lines();
                let _version = lines.next();
                connected_tx.send(k).unwrap();
                // the writer has finished when nothing came for this long
                s.set_read_timeout(Some(Duration::from_secs(3))).unwrap();
                let mut lat_us = Vec::with_capacity(total);
                while lat_us.len() < total {
                    let Some(Ok(l)) = lines.next() else { break };
                    if l.starts_with("{\"class\":\"ATT\"") {
                        let now = t0.elapsed().as_nanos() as u64;
                        // the time field without a JSON parser: 64 readers
                        // at 2,100 lines/s share the daemon's two cores
                        let Some(t) = l
                            .split_once("\"time\":\"")
                            .and_then(|(_, r)| r.split_once('"'))
                            .map(|(t, _)| t)
                        else {
                            continue;
                        };
                        let Some(&i) = index.get(t) else { continue };
                        let w = written[i].load(Ordering::Acquire);
                        lat_us.push(now.saturating_sub(w) as f64 / 1e3);
                    }
                }
                lat_us
            })
        })
        .collect();
    // each client is connected (has its VERSION) before the next connects
    for _ in 0..a.clients {
        connected.recv_timeout(Duration::from_secs(10)).unwrap();
    }
    // let the client connect before the first cycle
    std::thread::sleep(Duration::from_millis(200));

    let mut master = link.master().try_clone_native().unwrap();
    let stop = AtomicBool::new(false);
    let period = Duration::from_secs_f64(1.0 / (a.rate * a.speed));
    let (c0, w0) = (cpu_s(pid), Instant::now());
    let (u0, s0) = cpu_us(pid);
    let mut rss = Vec::new();
    let mut next_rss = w0;
    let mut cycle = Vec::with_capacity(64);
    for i in 0..total {
        let due = w0 + period * i as u32;
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        cycle.clear();
        cycle.extend_from_slice(&encoder::time(time_of(i)));
        cycle.extend_from_slice(&bodies[i % bodies.len()]);
        written[i].store(t0.elapsed().as_nanos() as u64, Ordering::Release);
        write_all_patiently(&mut master, &cycle, &stop).unwrap();
        if Instant::now() >= next_rss {
            rss.push(rss_kib(pid));
            next_rss += Duration::from_secs(10);
        }
    }
    let elapsed = w0.elapsed().as_secs_f64();
    let cpu = (cpu_s(pid) - c0) / elapsed * 100.0;
    let (u1, s1) = cpu_us(pid);
    rss.push(rss_kib(pid));
    let mut lats: Vec<Vec<f64>> = readers.into_iter().map(|r| r.join().unwrap()).collect();
    let _ = child.kill();
    let _ = child.wait();
    let (first, last, max) = (rss[0], *rss.last().unwrap(), *rss.iter().max().unwrap());
    let got = lats.iter().map(Vec::len).min().unwrap_or(0);
    let worst_p99 = lats
        .iter_mut()
        .filter(|l| !l.is_empty())
        .map(|l| pct(l, 0.99))
        .fold(0.0, f64::max);
    let summary = |l: &mut Vec<f64>| {
        if l.is_empty() {
            return "none received".to_string();
        }
        format!(
            "p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs",
            pct(l, 0.5),
            pct(l, 0.99),
            pct(l, 1.0)
        )
    };
    let first_lat = summary(&mut lats[0]);
    let last_lat = summary(lats.last_mut().unwrap());
    println!(
        "| {:.0} Hz × {} | {} client{} | batch_ms {} | {:.0} s | {} samples | CPU {:.2} % of a core (user {:.2}, system {:.2}) | RSS {} → {} KiB (max {}) | latency first client {first_lat}; last client {last_lat}; worst p99 {worst_p99:.0} µs |",
        a.rate,
        a.speed,
        a.clients,
        if a.clients == 1 { "" } else { "s" },
        a.batch_ms.unwrap_or(0.0),
        elapsed,
        got,
        cpu,
        (u1 - u0) / elapsed * 100.0,
        (s1 - s0) / elapsed * 100.0,
        first,
        last,
        max,
    );
    if got < total {
        println!("warning: {got} of {total} ATT records received by the client that got fewest");
    }
}
