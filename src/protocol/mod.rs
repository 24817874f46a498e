//! Module wire protocols. Each family has a sans-IO decoder: push bytes in,
//! pull packets out, count every byte dropped and why. No decoder reads a
//! clock or a file.

pub mod witmotion;
