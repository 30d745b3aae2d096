//! Scenario files: what to simulate, in TOML.
//!
//! ```toml
//! name = "Module: magnet 1 fails"
//! duration = 1.0            # s
//! dt = 1e-4                 # s, electrical step (currents, choppers, sensors)
//! mechanical_dt = 1e-3      # s, rapier step, a multiple of dt
//!
//! [vehicle]
//! kind = "module"           # "point" | "module" | "vehicle"
//! # params = "../assets/params/cms3-module.toml"  (relative to this file)
//! car = "body"              # module only: "body" (on air springs) | "load"
//! initial = "levitated"     # | "skids" (then initial_current, A)
//!
//! [controller]
//! gains = "seed001"         # | "seed000_original" | "seed000_optimized"
//! # file = "gains.toml"     # a controller file instead of gains
//! rate = 10000.0            # Hz, zero-order hold
//! # gap_reference = 0.008   # m; reference_ramp = 0.0 (s)
//!
//! [chopper]
//! model = "averaged"        # | "pwm" (carrier_frequency, Hz)
//! # dc_voltage = 330.0      # V, default from the parameter file
//!
//! [track]
//! profile = "flat"          # | "step" | "sine" | "random"
//! speed = 0.0               # m/s
//!
//! [[faults]]
//! time = 0.1                # s
//! magnet = 1                # 1..4 (1 for a point); or mode = 9 (a preset)
//! kind = "switch_open"      # magnet_open (coil break) | gate_drive_loss |
//!                           # switch_open | switch_short | bridge_short |
//!                           # chopper_gain_loss (fraction) | sensor_stuck |
//!                           # sensor_noise (std_dev, m; seed)
//! # bogie = 0, side = "left" (vehicle only, and there required)
//!
//! [output]
//! # csv = "run.csv"         # relative to the current directory
//! trace_rate = 1000.0       # Hz
//! ```
//!
//! Parsing checks the shape and the values that need nothing else
//! ([`Validate`]: every number against its documented [`Range`]);
//! [`ScenarioFile::resolve`] then loads the parameter and controller files,
//! checks what depends on them (bogie indices, the step against the current
//! loop) and the run's [`RunCost`] against the [`Limits`], all before it
//! allocates anything that grows with the input. Every error names the
//! file, the line, the field and the reason.
//!
//! The stages, one file each: `schema.rs` is the serde shape with every
//! field's documented range, `validate.rs` the checks of parsing,
//! `file.rs` the parsed [`ScenarioFile`] (its errors located by
//! [`config::find_line`]), `resolve.rs` its resolution into a [`Setup`]:
//! the files it names, the vehicle, law, chopper and faults, the track's
//! profile (`profile.rs`) and the checks that need them (`checks.rs`).
//!
//! [`Setup`]: crate::setup::Setup
//! [`config::find_line`]: maglev_model::config::find_line
//! [`Validate`]: maglev_model::config::Validate
//! [`Range`]: maglev_model::config::Range
//! [`RunCost`]: crate::cost::RunCost
//! [`Limits`]: crate::cost::Limits

mod checks;
mod file;
mod profile;
mod resolve;
mod schema;
mod validate;

#[cfg(test)]
mod tests;

pub use file::ScenarioFile;
pub use resolve::Overrides;
pub use schema::*;
