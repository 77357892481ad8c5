//! What run `i` of a campaign is: its drawn values and its scenario, from `(seed, i)` alone.
//!
//! Run `i` draws from a ChaCha8 stream seeded by the campaign's `seed` on stream `i`; its grid
//! point is `i / runs`, the first axis varying slowest. So any run can be replayed alone, and
//! results do not depend on the order runs are done in.

use std::path::Path;

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml::Value;

use super::spec::{Campaign, Dist};
use crate::noise::standard_normal;
use crate::scenario::{self, Override, Scenario};

impl Campaign {
    /// The values of run `i` for each `[[vary]]` entry, and the seed of its random disturbance
    /// terms.
    pub fn values(&self, i: u64) -> (Vec<Value>, u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(i);
        let mut g = i / self.runs;
        let sizes: Vec<u64> = self
            .vary
            .iter()
            .map(|v| match &v.dist {
                Dist::Axis(values) => values.len() as u64,
                _ => 1,
            })
            .collect();
        let mut axis_index = vec![0u64; sizes.len()];
        for k in (0..sizes.len()).rev() {
            axis_index[k] = g % sizes[k];
            g /= sizes[k];
        }
        let values = self
            .vary
            .iter()
            .zip(axis_index)
            .map(|(v, a)| match &v.dist {
                Dist::Axis(values) => values[a as usize].clone(),
                Dist::Uniform { low, high } => {
                    Value::Float(low + (high - low) * rng.random::<f64>())
                }
                Dist::Normal {
                    mean,
                    sd,
                    low,
                    high,
                } => {
                    let mut x = *mean;
                    for _ in 0..10_000 {
                        x = mean + sd * standard_normal(&mut rng);
                        if (*low..=*high).contains(&x) {
                            break;
                        }
                    }
                    Value::Float(x.clamp(*low, *high))
                }
                Dist::Choice(values) => values[rng.random_range(0..values.len())].clone(),
            })
            .collect();
        (values, rng.next_u64())
    }

    /// The scenario of run `i`, or why its values make no valid scenario.
    pub fn scenario(&self, i: u64) -> (Vec<Value>, Result<Scenario, String>) {
        let (values, seed) = self.values(i);
        let mut table = self.base_table.clone();
        let mut d = scenario::Diagnostics::default();
        let sets_seed = self
            .vary
            .iter()
            .any(|v| v.keys.iter().any(|k| k == "simulation.seed"));
        if !sets_seed && self.base.has_random_terms() {
            let o = Override {
                path: "simulation.seed".into(),
                value: Value::Integer((seed >> 1) as i64),
                text: String::new(),
            };
            scenario::apply_override(&mut table, &o, &mut d);
        }
        for (v, value) in self.vary.iter().zip(&values) {
            for key in &v.keys {
                let o = Override {
                    path: key.clone(),
                    value: value.clone(),
                    text: String::new(),
                };
                scenario::apply_override(&mut table, &o, &mut d);
            }
        }
        let result = match scenario::from_table(&table, Path::new(".")) {
            Ok((s, _)) if d.errors.is_empty() => Ok(s),
            Ok(_) => Err(d.errors),
            Err(e) => Err(d.errors.into_iter().chain(e).collect()),
        };
        let result = result.map_err(|problems| {
            problems
                .iter()
                .map(|p| p.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        });
        (values, result)
    }
}
