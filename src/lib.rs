//! headingd: the daemon around the pure core (`headingd-core`): the
//! configuration, the serial reader, the socket servers, the state file and
//! the capture, plus the harness that runs the lab's simulator through the
//! real daemon over a pty.
//!
//! # Data flow
//! ```text
//! serial read (time taken here) ─► headingd_core::pipeline::Pipeline ─► JSON/NMEA lines
//!   ─► daemon::hub (Unix socket clients) and daemon::nmea_server (TCP)
//! ```
//! Only the edges do I/O; everything between the read and the write is the
//! core's.

// `!(x > 0.0)` is how this crate refuses NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod baud;
pub mod capture;
pub mod client;
pub mod clock;
pub mod config;
pub mod daemon;
pub mod harness;
pub mod statefile;
pub mod sys;
