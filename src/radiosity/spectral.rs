//! Radiosity of a spectral scene (docs/radiosity.md, "Spectral scenes").
//! Each band is solved on its own, as a grey scene of band-averaged
//! reflectances and emission: the same band scenes the Monte Carlo
//! estimators run (src/spectral_run.rs). The sensors' channels are then
//! weighted sums of the band values (src/output/channels.rs). Every band
//! is meshed alike, so each band's discretisation error is an estimate on
//! the same mesh, and a channel's error is Σ_b |w_b| d_b, which bounds the
//! error rather than adding the bands' errors in quadrature. The form
//! factors depend on the geometry alone: band 0 computes them, the other
//! bands reuse them (`run_sharing`).

use super::{report, Error, Options, Outcome, Problem};
use crate::input::InputError;
use crate::output::channels::{channel_rows, BandRow};
use crate::output::Row;
use crate::scene::Scene;
use crate::sensor::response::Channel;
use crate::spectral_run::{band_labels, channels_of};

/// The solves of every band of a scene, and its sensors' channels.
pub struct SpectralOutcome {
    /// Per band, its solve.
    pub outcomes: Vec<Outcome>,
    /// Per group, its channels.
    pub channels: Vec<Vec<Channel>>,
    /// Per band, its rows in sensor-file and bin order.
    pub bands: Vec<Vec<BandRow>>,
    /// Per band, its label.
    pub labels: Vec<String>,
}

impl SpectralOutcome {
    /// The rows of `first`'s sensors (the band-0 scene the outcome was
    /// solved from): group, bin, channel, each with its discretisation
    /// error.
    pub fn rows<'a>(&'a self, first: &'a Scene) -> Vec<Row<'a>> {
        channel_rows(first, &self.channels, &self.bands, &self.labels)
    }

    /// The note on the bands, for the report.
    pub fn note(&self) -> String {
        format!(
            "spectral scene: {} bands ({}), each solved by its own radiosity system on the same mesh; every channel is a weighted sum of its sensor's band values, and its discretization_error is the weighted sum of the bands' (docs/radiosity.md, \"Spectral scenes\")",
            self.labels.len(),
            self.labels.join(", ")
        )
    }

    /// The largest residual over the bands' fine and coarse solves.
    pub fn residual(&self) -> f64 {
        self.outcomes
            .iter()
            .map(|o| o.residual.0.max(o.residual.1))
            .fold(0.0, f64::max)
    }

    /// The total solve time over the bands [s].
    pub fn seconds(&self) -> f64 {
        self.outcomes.iter().map(|o| o.seconds[3]).sum()
    }
}

/// Solve every band: `first` is the scene at band 0, `load(b)` loads
/// band b.
pub fn run_bands(
    first: &Scene,
    load: &(dyn Fn(usize) -> Result<Scene, InputError> + Sync),
    p: &Problem,
    o: &Options,
) -> Result<SpectralOutcome, Error> {
    let count = first.bands.len().max(1);
    let labels = band_labels(first);
    let mut outcomes = Vec::with_capacity(count);
    let mut bands = Vec::with_capacity(count);
    // The geometry is every band's: its form factors are computed once.
    let mut exchange = None;
    for b in 0..count {
        let loaded;
        let scene = if b == 0 {
            first
        } else {
            loaded = load(b).map_err(Error::Input)?;
            &loaded
        };
        let outcome = super::run_sharing(scene, p, o, &mut exchange)?;
        bands.push(
            report::rows(&outcome)
                .into_iter()
                .map(BandRow::of)
                .collect(),
        );
        outcomes.push(outcome);
    }
    Ok(SpectralOutcome {
        outcomes,
        channels: channels_of(first),
        bands,
        labels,
    })
}
