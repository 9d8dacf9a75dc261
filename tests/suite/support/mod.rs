//! Helpers shared by the integration tests.

pub mod aperture;
pub mod geometry;
pub mod gltf_builder;
pub mod gltf_files;
pub mod input;
