//! maglev-sim: the rapier3d world of modules, car body and track, the time
//! loop, faults and the [`recorder::Recorder`] interface.

pub mod recorder;
