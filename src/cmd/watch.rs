//! `headingd watch`: the live stream, for people.

use headingd::client::Client;
use serde_json::Value;
use std::path::PathBuf;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The daemon's socket.
    #[arg(
        long,
        value_name = "PATH",
        default_value = "/run/headingd/headingd.sock"
    )]
    pub socket: PathBuf,
}

fn num(v: &Value, k: &str, w: usize) -> String {
    match v.get(k).and_then(Value::as_f64) {
        Some(x) => format!("{x:>w$.1}"),
        None => format!("{:>w$}", "-"),
    }
}

pub fn line_for(v: &Value) -> Option<String> {
    let s = |k: &str| v.get(k).and_then(Value::as_str).unwrap_or("");
    match s("class") {
        "ATT" => Some(format!(
            "{}  heading {}  mheading {}  pitch {}  roll {}  [{}]",
            s("time"),
            num(v, "heading", 6),
            num(v, "mheading", 6),
            num(v, "pitch", 6),
            num(v, "roll", 6),
            s("mag_st")
        )),
        "CAL" => Some(format!(
            "{}  CAL {} {}  learned {}  coverage {}%  residual {}%",
            s("time"),
            s("estimator"),
            s("state"),
            v.get("learned").and_then(Value::as_u64).unwrap_or(0),
            v.get("coverage")
                .and_then(Value::as_f64)
                .map_or("-".into(), |c| format!("{:.0}", c * 100.0)),
            v.get("residual_pct")
                .and_then(Value::as_f64)
                .map_or("-".into(), |r| format!("{r:.2}")),
        )),
        "VERSION" => Some(format!("connected to {} {}", s("daemon"), s("release"))),
        _ => None,
    }
}

pub fn run(a: Args) -> Result<(), String> {
    super::runtime()?.block_on(async {
        let mut c = Client::connect(&a.socket)
            .await
            .map_err(|e| format!("{}: {e}", a.socket.display()))?;
        loop {
            match c.next(Duration::from_secs(3600)).await {
                Ok(Some(v)) => {
                    if let Some(l) = line_for(&v) {
                        println!("{l}");
                    }
                }
                Ok(None) => return Err("the daemon closed the connection".to_string()),
                Err(e) => return Err(e.to_string()),
            }
        }
    })
}
