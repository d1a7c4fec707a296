//! The normative mean curves of Schwartz, Rozumalski & Trost (2008), *The effect of walking
//! speed on the gait of typically developing children*, J Biomech 41(8):1639-1650, free speed
//! (`data/normative/Schwartz2008_free.json`, CC-BY-SA), and how the default model's outputs
//! compare with them.
//!
//! Sign mapping of the sagittal internal joint moments (Schwartz: +X is hip and knee extensor
//! and ankle plantarflexor, N mm/kg) from the model's `moment.<joint>.x` (the proximal segment's
//! moment on the distal one about the distal X axis, right-handed, X to the right): a hip
//! extensor turns the thigh backwards (negative X), a knee extensor turns the shank forwards
//! (positive X), a plantarflexor turns the foot toes-down (negative X). So hip extensor =
//! `-moment.right_hip.x`, knee extensor = `moment.right_knee.x`, ankle plantarflexor =
//! `-moment.right_ankle.x`.

/// The shipped data.
pub const SCHWARTZ_2008_FREE: &str = include_str!("../data/normative/Schwartz2008_free.json");

/// One normative curve: mean and ±1 SD at 0, 2, ..., 100 % of the cycle (51 values).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub percent: Vec<f64>,
    pub mean: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// A curve of the shipped data (`variable` e.g. `AnkleMoment`, `axis` `X`, `Y` or `Z`), in the
/// data's units scaled by `scale`.
pub fn curve(variable: &str, axis: &str, scale: f64) -> Result<Curve, String> {
    let data: serde_json::Value =
        serde_json::from_str(SCHWARTZ_2008_FREE).map_err(|e| format!("normative data: {e}"))?;
    let rows = data["Schwartz2008"]["Free"][variable][axis]
        .as_array()
        .ok_or_else(|| format!("no normative curve {variable}.{axis}"))?;
    let mut c = Curve {
        percent: Vec::new(),
        mean: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
    };
    for r in rows {
        let v = |k: usize| {
            r.get(k)
                .and_then(serde_json::Value::as_f64)
                .ok_or_else(|| format!("normative curve {variable}.{axis}: a row is not 3 numbers"))
        };
        let (p, lo, hi) = (v(0)?, v(1)? * scale, v(2)? * scale);
        c.percent.push(p);
        c.lower.push(lo);
        c.upper.push(hi);
        c.mean.push((lo + hi) / 2.0);
    }
    Ok(c)
}

/// The sagittal moment comparisons: (joint of the model, Schwartz variable, sign from
/// `moment.<joint>.x` to the Schwartz convention, name in tables).
pub const SAGITTAL_MOMENTS: [(&str, &str, f64, &str); 3] = [
    ("right_hip", "HipMoment", -1.0, "hip extensor"),
    ("right_knee", "KneeMoment", 1.0, "knee extensor"),
    ("right_ankle", "AnkleMoment", -1.0, "ankle plantarflexor"),
];

/// Pearson's correlation coefficient.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// Pearson's r over the entries where `keep` is true.
pub fn pearson_where(a: &[f64], b: &[f64], keep: &[bool]) -> f64 {
    let pick = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(x, _)| *x)
            .collect()
    };
    pearson(&pick(a), &pick(b))
}

/// A model curve (one value per sample, samples evenly spread over the cycle from 0) at the
/// normative curve's percentages (0, 2, ..., 98: the last row repeats the first), by linear
/// interpolation.
pub fn at_percents(samples: &[f64], percents: &[f64]) -> Vec<f64> {
    let n = samples.len() as f64;
    percents
        .iter()
        .map(|p| {
            let x = (p / 100.0 * n).rem_euclid(n);
            let i = x.floor() as usize % samples.len();
            let j = (i + 1) % samples.len();
            let f = x - x.floor();
            samples[i] * (1.0 - f) + samples[j] * f
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_of_a_line_and_its_mirror() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert!((pearson(&a, &[2.0, 4.0, 6.0, 8.0]) - 1.0).abs() < 1e-15);
        assert!((pearson(&a, &[-1.0, -2.0, -3.0, -4.0]) + 1.0).abs() < 1e-15);
    }

    #[test]
    fn curves_load_with_51_rows_and_interpolation_hits_samples() {
        let c = curve("AnkleMoment", "X", 1e-3).unwrap();
        assert_eq!(c.mean.len(), 51);
        assert_eq!(c.percent[50], 100.0);
        let s: Vec<f64> = (0..100).map(f64::from).collect();
        assert_eq!(
            at_percents(&s, &[0.0, 2.0, 49.5, 99.5]),
            [0.0, 2.0, 49.5, 49.5]
        );
        assert!(curve("Nothing", "X", 1.0).is_err());
    }
}
