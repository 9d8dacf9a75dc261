//! The integration tests, built as one binary (one link instead of one
//! per file): a module per file, and the shared helpers in `support`.
//! Run them with `cargo test --release` (the README's test command).

mod support;

mod analytic;
mod bsdf;
mod camera_input;
mod cameras;
mod caustic;
mod cli;
mod defocus;
mod estimators;
mod exact_values;
mod geometry;
mod gltf;
mod gltf_errors;
mod gltf_transport;
mod input_errors;
mod layout;
mod lens_hits;
mod mis;
mod preview;
mod radiosity;
mod radiosity_cli;
mod robustness;
mod sensor_errors;
