//! Spectral values in scene files (docs/formats.md, "Spectra"): a
//! radiometric quantity or a reflectance given as one value per band, a
//! table of (wavelength, value) pairs, a blackbody or a CIE illuminant,
//! read at the band the scene is being built for.
//!
//! A spectral scene is read once per band: each band is a grey scene
//! whose values are the band averages of the spectra (docs/physics.md,
//! "Spectra"). So every spectral form reduces here to one number, the
//! spectral density averaged over the band [unit nm⁻¹]; the band scenes
//! are run one by one, or combined into the sampling scene whose paths
//! they share (`scene/bands.rs`).

use super::json::{describe, quote, BandAt, Node, Result};
use super::limits::MAX_RADIOMETRIC;
use crate::spectrum::{blackbody, cie, Band, Table};
use serde_json::Value;

/// What a spectral value is, which decides the forms it may take and its
/// range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// An emitted quantity (radiance, intensity, irradiance): ≥ 0; also
    /// a blackbody or an illuminant.
    Emission,
    /// A reflectance or transmittance: in [0, 1], numbers or a table.
    Reflectance,
}

/// Temperatures a blackbody may have [K]: below 100 K a scene's visible
/// bands receive nothing representable, above 1e6 K the spectrum in the
/// visible is its Rayleigh–Jeans tail.
pub(crate) const BLACKBODY_RANGE_K: (f64, f64) = (100.0, 1e6);

/// The forms a spectral value may take, for error messages.
const FORMS: &str = "a number, an array with one value per band of bands_nm, {\"nm\": [...], \"values\": [...]}, {\"blackbody_k\": T, \"scale\": S} or {\"illuminant\": NAME, \"scale\": S}";

impl Node<'_, '_> {
    /// Reads a radiometric magnitude `what` (radiance, intensity,
    /// irradiance): a finite number in [0, [`MAX_RADIOMETRIC`]], or in a
    /// spectral scene a spectrum read at the node's band
    /// (`input/spectral.rs`).
    pub(crate) fn radiometric(&self, what: &str) -> Result<f64> {
        let x = if self.value().is_number() {
            self.non_negative(what)?
        } else {
            at_band(self, what, Kind::Emission)?
        };
        if x > MAX_RADIOMETRIC {
            return Err(self.err(format!(
                "{what} too large: {x} exceeds the limit of {MAX_RADIOMETRIC:e} (docs/formats.md, \"Limits\")"
            )));
        }
        Ok(x)
    }

    /// Reads a reflectance (or transmittance): a number in [0, 1], or in a
    /// spectral scene a spectrum of such numbers read at the node's band.
    pub(crate) fn reflectance(&self, what: &str) -> Result<f64> {
        if self.value().is_number() {
            self.in_range(0.0, 1.0)
        } else {
            at_band(self, what, Kind::Reflectance)
        }
    }
}

/// The value of the spectral `node` (not a number) at the node's band.
pub(crate) fn at_band(node: &Node<'_, '_>, what: &str, kind: Kind) -> Result<f64> {
    let Some(at) = node.band() else {
        return Err(node.err(format!(
            "{what}: expected a number, got {}; a spectrum needs the scene's \"bands_nm\" (the wavelength bands it is measured in, docs/formats.md, \"Spectra\")",
            describe(node.value())
        )));
    };
    match node.value() {
        Value::Array(_) => per_band(node, what, kind, at),
        Value::Object(_) => object(node, what, kind, at),
        _ => Err(node.err(format!(
            "{what}: expected {FORMS}; got {}",
            describe(node.value())
        ))),
    }
}

/// One value per band: every element is checked, whatever the band.
fn per_band(node: &Node<'_, '_>, what: &str, kind: Kind, at: BandAt) -> Result<f64> {
    let mut out = 0.0;
    let mut n = 0;
    for (i, e) in node.elems()?.enumerate() {
        let x = number(&e, what, kind)?;
        if i == at.index {
            out = x;
        }
        n += 1;
    }
    if n != at.count {
        return Err(node.err(format!(
            "{what}: {n} values for {} bands: an array gives one value per band of bands_nm",
            at.count
        )));
    }
    Ok(out)
}

/// A number of a spectrum: finite, ≥ 0, and ≤ 1 for a reflectance.
fn number(node: &Node<'_, '_>, what: &str, kind: Kind) -> Result<f64> {
    match kind {
        Kind::Reflectance => node.in_range(0.0, 1.0),
        Kind::Emission => node.non_negative(what),
    }
}

/// A table, a blackbody or an illuminant.
fn object(node: &Node<'_, '_>, what: &str, kind: Kind, at: BandAt) -> Result<f64> {
    let obj = node.obj()?;
    if obj.get("nm").is_some() || obj.get("values").is_some() {
        obj.allow(&["nm", "values"])?;
        let table = table(&obj.req("nm")?, &obj.req("values")?, what, kind)?;
        return band_average(node, &table, at.band, "the table");
    }
    if kind == Kind::Reflectance {
        return Err(node.err(format!(
            "{what}: a reflectance is a number in [0, 1], an array with one value per band or a table {{\"nm\": [...], \"values\": [...]}} (a blackbody or an illuminant is an emitted spectrum)"
        )));
    }
    if let Some(t) = obj.get("blackbody_k") {
        obj.allow(&["blackbody_k", "scale"])?;
        let (lo, hi) = BLACKBODY_RANGE_K;
        let t_k = t.num()?;
        if !(lo..=hi).contains(&t_k) {
            return Err(t.err(format!(
                "a blackbody temperature in [{lo}, {hi:e}] K, got {t_k}"
            )));
        }
        let scale = obj.req("scale")?.non_negative("scale")?;
        return Ok(blackbody::band_average(t_k, scale, at.band));
    }
    if let Some(name_node) = obj.get("illuminant") {
        obj.allow(&["illuminant", "scale"])?;
        let name = name_node.str()?;
        let Some(spd) = cie::illuminant(name) else {
            return Err(name_node.err(format!(
                "unknown illuminant {}: expected one of {}",
                quote(name),
                cie::ILLUMINANTS.join(", ")
            )));
        };
        let scale = obj.req("scale")?.non_negative("scale")?;
        let (lo, hi) = spd.range();
        // `scale` is the illuminant's total over its table (docs/formats.md).
        let total = spd.integral(lo, hi);
        let table = spd.scaled(if total > 0.0 { scale / total } else { 0.0 });
        return band_average(node, &table, at.band, &format!("illuminant {name}"));
    }
    Err(node.err(format!(
        "{what}: expected {FORMS}; this object has none of the keys nm, blackbody_k, illuminant"
    )))
}

/// A table from its `nm` and `values` nodes.
pub(crate) fn table(
    nm: &Node<'_, '_>,
    values: &Node<'_, '_>,
    what: &str,
    kind: Kind,
) -> Result<Table> {
    let wavelengths: Vec<f64> = nm.elems()?.map(|e| e.num()).collect::<Result<_>>()?;
    let vals: Vec<f64> = values
        .elems()?
        .map(|e| number(&e, what, kind))
        .collect::<Result<_>>()?;
    let nv = vals.len();
    Table::new(wavelengths, vals).map_err(|e| {
        use crate::spectrum::TableError;
        match e {
            TableError::LengthMismatch { .. } => values.err(format!("{e} ({nv} values)")),
            _ => nm.err(e.to_string()),
        }
    })
}

/// A table's average over `band`; a band outside the table is an error
/// (no spectrum is extrapolated: docs/formats.md, "Spectra").
fn band_average(node: &Node<'_, '_>, table: &Table, band: Band, what: &str) -> Result<f64> {
    let (lo, hi) = table.range();
    table.band_average(band).ok_or_else(|| {
        node.err(format!(
            "{what} covers {lo}–{hi} nm, but the band {} is outside it: a spectrum must cover every band of bands_nm (nothing is extrapolated)",
            band.label()
        ))
    })
}

/// The most bands a scene may declare: each band is one run of the
/// estimator (docs/physics.md, "Spectra").
pub(crate) const MAX_BANDS: usize = 256;

/// The scene's `bands_nm`: band edges [nm], each band [lo, hi) with
/// 0 < lo < hi, in increasing order and not overlapping.
pub(crate) fn bands(node: &Node<'_, '_>) -> Result<Vec<Band>> {
    let mut out: Vec<Band> = Vec::new();
    for e in node.nonempty_elems("bands")? {
        let pair: Vec<f64> = e.elems()?.map(|x| x.num()).collect::<Result<_>>()?;
        let [lo, hi] = pair[..] else {
            return Err(e.err(format!(
                "a band is [lo_nm, hi_nm], two wavelengths; got {} numbers",
                pair.len()
            )));
        };
        if lo <= 0.0 || hi <= lo {
            return Err(e.err(format!(
                "a band needs 0 < lo_nm < hi_nm; got [{lo}, {hi}] (negative, zero or non-increasing wavelengths)"
            )));
        }
        if let Some(prev) = out.last() {
            if lo < prev.hi_nm {
                return Err(e.err(format!(
                    "bands must increase and not overlap: [{lo}, {hi}] starts below the previous band's end {} nm",
                    prev.hi_nm
                )));
            }
        }
        out.push(Band {
            lo_nm: lo,
            hi_nm: hi,
        });
    }
    if out.len() > MAX_BANDS {
        return Err(node.err(format!(
            "{} bands: at most {MAX_BANDS} (each band is one run of the estimator)",
            out.len()
        )));
    }
    Ok(out)
}

/// The watts per lumen, in the node's band, of a photometric quantity
/// (a luminaire's candela) whose light has the spectrum `spectrum`
/// (`None`: CIE illuminant A, an incandescent lamp): S_b / (K_m ∫ V S dλ)
/// [per nm], so that the bands' photopic sum gives back the photometric
/// value (docs/physics.md, "Spectra"). `at` is the band read, `bands`
/// all of the scene's.
pub(crate) fn watts_per_lumen(
    spectrum: Option<&Node<'_, '_>>,
    at: BandAt,
    bands: &[Band],
) -> Result<f64> {
    let v = cie::photopic();
    let (vlo, vhi) = v.range();
    let ratio = |s_b: f64, lumens_per_unit: f64| {
        if lumens_per_unit > 0.0 {
            s_b / (cie::K_M * lumens_per_unit)
        } else {
            0.0
        }
    };
    let table_ratio = |node: Option<&Node<'_, '_>>, t: &Table| -> Result<f64> {
        let s_b = match node {
            Some(n) => band_average(n, t, at.band, "the lamp spectrum")?,
            None => t.band_average(at.band).unwrap_or(0.0),
        };
        Ok(ratio(
            s_b,
            crate::spectrum::integral_of_product(t, v, vlo, vhi),
        ))
    };
    let Some(node) = spectrum else {
        return match cie::illuminant("A") {
            Some(a) => table_ratio(None, a),
            None => Ok(ratio(1.0, v.integral(vlo, vhi))),
        };
    };
    match node.value() {
        Value::Number(_) => {
            node.non_negative("spectrum")?;
            Ok(ratio(1.0, v.integral(vlo, vhi)))
        }
        Value::Array(_) => {
            // One value per band: S is constant over each band (and 0
            // between bands).
            let s_b = per_band(node, "spectrum", Kind::Emission, at)?;
            let values: Vec<f64> = node.elems()?.map(|e| e.num()).collect::<Result<_>>()?;
            let lumens: f64 = values
                .iter()
                .zip(bands)
                .map(|(s, b)| s * v.integral(b.lo_nm, b.hi_nm))
                .sum();
            Ok(ratio(s_b, lumens))
        }
        Value::Object(_) => {
            let obj = node.obj()?;
            if let Some(t) = obj.get("blackbody_k") {
                obj.allow(&["blackbody_k"])?;
                let (lo, hi) = BLACKBODY_RANGE_K;
                let t_k = t.num()?;
                if !(lo..=hi).contains(&t_k) {
                    return Err(t.err(format!(
                        "a blackbody temperature in [{lo}, {hi:e}] K, got {t_k}"
                    )));
                }
                // Normalised to a total of 1: ∫ V S dλ = η(T)/K_m.
                let s_b = blackbody::band_average(t_k, 1.0, at.band);
                let eta = blackbody::luminous_efficacy(t_k);
                return Ok(if eta > 0.0 { s_b / eta } else { 0.0 });
            }
            if let Some(name_node) = obj.get("illuminant") {
                obj.allow(&["illuminant"])?;
                let name = name_node.str()?;
                let spd = cie::illuminant(name).ok_or_else(|| {
                    name_node.err(format!(
                        "unknown illuminant {}: expected one of {}",
                        quote(name),
                        cie::ILLUMINANTS.join(", ")
                    ))
                })?;
                return table_ratio(Some(node), spd);
            }
            obj.allow(&["nm", "values"])?;
            let t = table(&obj.req("nm")?, &obj.req("values")?, "spectrum", Kind::Emission)?;
            table_ratio(Some(node), &t)
        }
        _ => Err(node.err(format!(
            "spectrum: expected a number, an array with one value per band, {{\"nm\", \"values\"}}, {{\"blackbody_k\": T}} or {{\"illuminant\": NAME}}; got {}",
            describe(node.value())
        ))),
    }
}
