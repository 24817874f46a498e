//! A minimal client of the daemon's socket, as any program would write one:
//! connect, read newline-delimited JSON. Used by `watch`, `demo` and tests.

use std::io;
use std::path::Path;
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, BufReader, Lines};
use tokio::net::UnixStream;

pub struct Client {
    lines: Lines<BufReader<UnixStream>>,
}

impl Client {
    pub async fn connect(path: &Path) -> io::Result<Client> {
        let s = UnixStream::connect(path).await?;
        Ok(Client {
            lines: BufReader::new(s).lines(),
        })
    }

    /// The next record; `Ok(None)` when the daemon closed the connection,
    /// an error of kind `TimedOut` if nothing came within `timeout`.
    pub async fn next(&mut self, timeout: Duration) -> io::Result<Option<serde_json::Value>> {
        match tokio::time::timeout(timeout, self.lines.next_line()).await {
            Err(_) => Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "no record within the timeout",
            )),
            Ok(Err(e)) => Err(e),
            Ok(Ok(None)) => Ok(None),
            Ok(Ok(Some(l))) => serde_json::from_str(&l)
                .map(Some)
                .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("{e}: {l}"))),
        }
    }
}
