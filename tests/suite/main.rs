//! The integration tests, built as one binary (one link instead of one
//! per file): a module per file, and the shared helpers in `support`.
//! Run them with `cargo test --release` (the README's test command).

mod support;

mod analytic;
mod bsdf;
mod camera_input;
mod cameras;
mod caustic;
mod checkpoint;
mod cli;
mod coverage;
mod defocus;
mod estimators;
mod exact_values;
mod extremes;
mod flags;
mod fuzz;
mod geometry;
mod gltf;
mod gltf_errors;
mod gltf_normals;
mod gltf_surfaces;
mod gltf_textures;
mod gltf_transport;
mod goniometric;
mod goniometric_errors;
mod input_errors;
mod inspect;
mod layout;
mod lens_hits;
mod mis;
mod outputs;
mod plots;
mod preview;
mod preview_look;
mod radiosity;
mod radiosity_cli;
mod robust;
mod robustness;
mod sensor_errors;
mod shards;
mod spectral;
mod spectral_inputs;
mod spectral_shared;
mod spectral_signals;
mod spectral_states;
mod stopping;
mod sweeps;
mod terminal;
mod tradeoff;
