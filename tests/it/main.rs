//! The integration tests: one binary, shared support, real parts (a pty,
//! real sockets and files, the real binary and the real programs on the
//! other end). Helpers: [`support`] (a daemon on a pty, clients, children
//! that die with the test) and [`common`] (scenario runs and assertions).

// `!(x > 0.0)` is how these tests refuse NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod accel_timing;
mod align;
mod attitude;
mod baud_auto;
mod broad;
mod broad_bundled;
mod broad_kinematics;
mod broad_real;
mod calibration;
mod capture;
mod churn;
mod cli;
mod client_limits;
mod clients;
mod common;
mod config_ecosystem;
mod config_file;
mod config_ranges;
mod data_safety;
mod decoder_garbage;
mod decoder_props;
mod docs;
mod end_to_end;
mod estimator_guard;
mod fanout;
mod faults;
mod first_outlier;
mod golden;
mod gpsd;
mod gpsd_json;
mod layout;
mod live_counters;
mod lost_time_frame;
mod mounting;
mod mqtt;
mod network_startup;
mod nmea;
mod nmea_udp;
mod pacing;
mod package;
mod protocols;
mod replay_stream;
mod restored_state;
mod service;
mod settling;
mod signalk;
mod startup_hang;
mod support;
mod symlink_repoint;
mod timebase;
mod tools;
mod true_heading;
mod unplug;
mod vouch;
mod witmotion_setup;
