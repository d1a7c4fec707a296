//! Gait-lab data for gaitgen: the files a lab has and the signal processing they need before
//! inverse dynamics. Independent of the model: these modules know nothing of skeletons.
//!
//! * [`storage`]: OpenSim `.mot` / `.sto` (read and write) and `.trc` (read);
//! * [`c3d`]: C3D files: points, analog channels, force platforms, events, subject data;
//! * [`signal`]: zero-lag Butterworth filtering, derivatives, resampling, gait events,
//!   normalisation to the gait cycle.

pub mod c3d;
pub mod signal;
pub mod storage;
