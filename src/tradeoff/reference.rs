//! The reference of `radsense tradeoff --reference R.json`: a measurement
//! vector as `radsense run -o` writes it (docs/formats.md), read for its
//! values by sensor and bin.

use crate::scene::InputError;
use std::collections::BTreeMap;
use std::path::Path;

/// Reference values by (sensor, bin, channel); the channel is `""` for a
/// measurement without one.
#[derive(Clone, Debug, Default)]
pub struct Reference {
    values: BTreeMap<(String, u32, String), f64>,
}

impl Reference {
    /// The values of group `sensor` at `keys` ((bin, channel) in the order
    /// of the group's rows), if the reference has them all.
    pub fn group(&self, sensor: &str, keys: &[(u32, String)]) -> Option<Vec<f64>> {
        keys.iter()
            .map(|(b, c)| {
                self.values
                    .get(&(sensor.to_string(), *b, c.clone()))
                    .copied()
            })
            .collect()
    }

    /// A reference from (sensor, bin, channel, value).
    pub fn from_values(values: impl IntoIterator<Item = (String, u32, String, f64)>) -> Self {
        Reference {
            values: values
                .into_iter()
                .map(|(s, b, c, v)| ((s, b, c), v))
                .collect(),
        }
    }
}

/// Read a measurement vector file. Measurements without a value
/// (unreachable) are left out.
pub fn read_reference(path: &Path) -> Result<Reference, InputError> {
    let file = path.display().to_string();
    let err = |field: String, message: String| InputError {
        file: file.clone(),
        field,
        message,
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| err(String::new(), format!("cannot read file: {e}")))?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| err(String::new(), format!("not a JSON measurement vector: {e}")))?;
    let list = doc
        .get("measurements")
        .and_then(|m| m.as_array())
        .ok_or_else(|| {
            err(
                "measurements".into(),
                "expected an array of measurements".into(),
            )
        })?;
    let mut values = Vec::new();
    for (i, m) in list.iter().enumerate() {
        let field = |k: &str| format!("measurements[{i}].{k}");
        let sensor = m
            .get("sensor")
            .and_then(|s| s.as_str())
            .ok_or_else(|| err(field("sensor"), "expected a string".into()))?;
        let bin = m
            .get("bin")
            .and_then(|b| b.as_u64())
            .and_then(|b| u32::try_from(b).ok())
            .ok_or_else(|| err(field("bin"), "expected a bin index".into()))?;
        let channel = match m.get("channel") {
            None | Some(serde_json::Value::Null) => String::new(),
            Some(c) => c
                .as_str()
                .ok_or_else(|| err(field("channel"), "expected a string".into()))?
                .to_string(),
        };
        match m.get("value") {
            Some(serde_json::Value::Null) => {}
            Some(v) => {
                let v = v
                    .as_f64()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| err(field("value"), "expected a finite number".into()))?;
                values.push((sensor.to_string(), bin, channel, v));
            }
            None => return Err(err(field("value"), "missing".into())),
        }
    }
    Ok(Reference::from_values(values))
}
