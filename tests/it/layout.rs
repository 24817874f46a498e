//! The walls between the wings, checked: the core depends on no I/O crate
//! and names no I/O module; the daemon's path never uses the lab.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_core_depends_on_computation_only() {
    let text = std::fs::read_to_string(root().join("crates/core/Cargo.toml")).unwrap();
    let manifest: toml::Table = toml::from_str(&text).unwrap();
    let deps = manifest["dependencies"].as_table().unwrap();
    let allowed = [
        "nalgebra",
        "serde",
        "serde_json",
        "world_magnetic_model",
        "vqf-rs",
    ];
    for name in deps.keys() {
        assert!(
            allowed.contains(&name.as_str()),
            "headingd-core depends on {name}: the core does no I/O"
        );
    }
}

#[test]
fn the_core_names_no_io_module() {
    let mut files = Vec::new();
    rust_files(&root().join("crates/core/src"), &mut files);
    assert!(files.len() > 20, "core sources not found");
    let banned = [
        "std::fs",
        "std::net",
        "std::os",
        "std::process",
        "std::thread",
        "std::io::stdin",
        "std::io::stdout",
        "SystemTime",
        "Instant",
        "tokio",
        "serialport",
        "libc",
    ];
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for b in banned {
                assert!(
                    !code.contains(b),
                    "{}:{}: the core names {b}",
                    f.display(),
                    n + 1
                );
            }
        }
    }
}

#[test]
fn the_daemon_path_never_uses_the_lab() {
    let mut files = Vec::new();
    for d in ["src/daemon", "src/config"] {
        rust_files(&root().join(d), &mut files);
    }
    for f in ["baud.rs", "clock.rs", "statefile.rs", "sys.rs", "client.rs"] {
        files.push(root().join("src").join(f));
    }
    rust_files(&root().join("src/capture"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            !text.contains("headingd_lab"),
            "{} uses the lab: the daemon's path must not",
            f.display()
        );
    }
}
