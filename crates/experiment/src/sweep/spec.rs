//! The `[sweep]` table of a sweep configuration (docs/sweep.md): one or two axes, each
//! over one configuration key, and seeded Monte Carlo draws; and the key paths that
//! address a value in a configuration, e.g. `nac.output.kp[1]`.
//!
//! Everything here works on the configuration's TOML tree, so an axis can address any
//! key a configuration has; whether the result is a valid configuration is decided by
//! [`crate::settings`], which names the key it rejects.

use anyhow::{anyhow, bail, Result};
use fjr_controller::SplitMix64;
use serde::Deserialize;
use toml::{Table, Value};

/// The `[sweep]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepTable {
    /// One or two axes (`[[sweep.axis]]`); none with Monte Carlo draws only.
    #[serde(default)]
    pub axis: Vec<AxisTable>,
    /// Seeded draws of the parameter error and of V at every point of the axes.
    pub monte_carlo: Option<MonteCarloTable>,
}

/// One `[[sweep.axis]]`: a key and its values (a range, or a list).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisTable {
    /// The configuration key, e.g. `filter.lambda` or `nac.output.kp[1]`.
    pub key: String,
    /// First value of a range.
    pub from: Option<f64>,
    /// Last value of a range.
    pub to: Option<f64>,
    /// Number of values of a range (≥ 1).
    pub steps: Option<usize>,
    /// Spacing of a range; default linear.
    #[serde(default)]
    pub scale: Spacing,
    /// Whether the values replace the key's value or multiply it; default absolute.
    #[serde(default)]
    pub mode: Mode,
    /// The values themselves (numbers, strings or tables), instead of a range.
    pub values: Option<Vec<Value>>,
    /// A label per value of `values`, for the CSV, the summary and the maps.
    pub labels: Option<Vec<String>>,
}

/// How the values of a range are spaced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Equal differences.
    #[default]
    Linear,
    /// Equal ratios.
    Log,
}

/// What an axis value does to its key.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The value replaces the key's value.
    #[default]
    Absolute,
    /// The value multiplies the key's value in the configuration (every element of a
    /// list); the setting without the sweep is the factor 1.
    Scale,
}

/// `[sweep.monte_carlo]`: `draws` runs at every point of the axes, each with its own
/// seeds drawn from `seed`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloTable {
    /// Runs per point (≥ 1).
    pub draws: usize,
    /// Seed of the seeds; default 1.
    #[serde(default = "one")]
    pub seed: u64,
    /// Draws the plant's parameter error: every β, K, J, Fvm off by its own uniform
    /// factor in ± this fraction (`parameter_error = { uniform = { fraction, seed } }`).
    pub parameter_error: Option<f64>,
    /// Draws the seed of the NAC's V (`nac.v.seed`).
    #[serde(default)]
    pub v: bool,
}

fn one() -> u64 {
    1
}

/// One element of a key path: a table key or a 0-based array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Name(String),
    /// An array index.
    Index(usize),
}

/// A configuration key such as `nac.output.kp[1]` or `ann.q[2][0]`: dotted table
/// keys, each optionally followed by 0-based indices.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath {
    /// The key as written.
    pub text: String,
    /// Its segments.
    pub segments: Vec<Segment>,
}

impl KeyPath {
    /// Parses `text`; errors name the key.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| anyhow!("sweep key `{text}`: {why}");
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(bad("expected dotted names like `nac.output.kp` with optional indices `[0]`"));
            }
            segments.push(Segment::Name(name.to_string()));
            while !rest.is_empty() {
                let close = rest.find(']').filter(|_| rest.starts_with('[')).ok_or_else(|| bad("unbalanced `[`"))?;
                let index = rest[1..close].parse::<usize>().map_err(|_| bad("an index must be a whole number ≥ 0"))?;
                segments.push(Segment::Index(index));
                rest = &rest[close + 1..];
            }
        }
        Ok(Self { text: text.to_string(), segments })
    }

    /// The first table key (`nac` of `nac.output.kp`).
    pub fn head(&self) -> &str {
        match &self.segments[0] {
            Segment::Name(n) => n,
            Segment::Index(_) => unreachable!("a key path starts with a name"),
        }
    }

    /// The value at this path in `table`, if there is one.
    pub fn get<'a>(&self, table: &'a Table) -> Option<&'a Value> {
        let (first, rest) = self.segments.split_first()?;
        let Segment::Name(n) = first else { return None };
        rest.iter().try_fold(table.get(n)?, |v, s| match s {
            Segment::Name(n) => v.as_table()?.get(n),
            Segment::Index(i) => v.as_array()?.get(*i),
        })
    }

    /// Sets the value at this path in `table`, creating missing tables. Indexing a
    /// number expands it to one entry per joint (`joints`) first: in a configuration
    /// a number stands for every joint.
    pub fn set(&self, table: &mut Table, value: Value, joints: usize) -> Result<()> {
        let mut slot: &mut Value = match &self.segments[0] {
            Segment::Name(n) => table.entry(n.clone()).or_insert_with(|| Value::Table(Table::new())),
            Segment::Index(_) => unreachable!("a key path starts with a name"),
        };
        for (k, segment) in self.segments.iter().enumerate().skip(1) {
            let at = || self.prefix(k);
            slot = match segment {
                Segment::Name(n) => match slot {
                    Value::Table(t) => t.entry(n.clone()).or_insert_with(|| Value::Table(Table::new())),
                    _ => bail!("sweep key `{}`: `{}` is not a table", self.text, at()),
                },
                Segment::Index(i) => {
                    if let Some(x) = slot.as_float().or(slot.as_integer().map(|x| x as f64)) {
                        *slot = Value::Array(vec![Value::Float(x); joints]);
                    }
                    let Value::Array(a) = slot else {
                        bail!("sweep key `{}`: `{}` has no value to index in this configuration", self.text, at())
                    };
                    let len = a.len();
                    a.get_mut(*i).ok_or_else(|| {
                        anyhow!("sweep key `{}`: index {i} is out of range: `{}` has {len} entries (this robot has {joints} joints)", self.text, at())
                    })?
                }
            };
        }
        *slot = value;
        Ok(())
    }

    /// The path's text up to (not including) segment `k`.
    fn prefix(&self, k: usize) -> String {
        let mut s = String::new();
        for seg in &self.segments[..k] {
            match seg {
                Segment::Name(n) if s.is_empty() => s += n,
                Segment::Name(n) => s += &format!(".{n}"),
                Segment::Index(i) => s += &format!("[{i}]"),
            }
        }
        s
    }
}

/// One value of an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisValue {
    /// As printed in the CSV, the summary and on the maps.
    pub label: String,
    /// The number (absolute value or factor); `None` for a listed non-number.
    pub number: Option<f64>,
    /// What is written into the configuration (absolute mode), or the factor.
    pub value: Value,
}

/// An axis ready to apply: its key, its values, and where the configuration's own
/// setting lies on it.
#[derive(Debug, Clone)]
pub struct Axis {
    /// The key.
    pub key: KeyPath,
    /// Replace or multiply.
    pub mode: Mode,
    /// The spacing of its values (a listed axis is drawn evenly).
    pub spacing: Spacing,
    /// Whether its values were listed (`values`) rather than a range.
    pub listed: bool,
    /// The values in order.
    pub values: Vec<AxisValue>,
    /// The key's value in the configuration without the sweep (scale mode: the value
    /// the factors multiply).
    pub base: Option<Value>,
}

impl Axis {
    /// The axis of `table` over the effective configuration `effective` of a robot with
    /// `joints` joints; errors name the key: no values, a range that is not one, an
    /// index past its list, a factor of a value that is not there.
    pub fn new(table: &AxisTable, effective: &Table, joints: usize) -> Result<Self> {
        let key = KeyPath::parse(&table.key)?;
        // The path must be addressable (an index within its list) whatever the mode.
        key.set(&mut effective.clone(), Value::Float(0.0), joints)?;
        let name = &table.key;
        let base = key.get(effective).cloned();
        if table.labels.is_some() && table.values.is_none() {
            bail!("sweep axis `{name}`: `labels` go with `values`");
        }
        let values = match (&table.values, table.from, table.to, table.steps) {
            (Some(v), None, None, None) => {
                if v.is_empty() {
                    bail!("sweep axis `{name}`: `values` is empty");
                }
                let mut values = v.iter().map(|x| listed(name, x, table.mode)).collect::<Result<Vec<_>>>()?;
                if let Some(labels) = &table.labels {
                    if labels.len() != values.len() {
                        bail!("sweep axis `{name}`: {} labels for {} values", labels.len(), values.len());
                    }
                    values.iter_mut().zip(labels).for_each(|(v, l)| v.label = l.clone());
                }
                values
            }
            (None, Some(from), Some(to), Some(steps)) => range(name, from, to, steps, table.scale)?
                .into_iter()
                .map(|x| AxisValue { label: format!("{x}"), number: Some(x), value: Value::Float(x) })
                .collect(),
            (Some(_), ..) => bail!("sweep axis `{name}`: give either `values` or `from`, `to`, `steps`, not both"),
            _ => bail!("sweep axis `{name}`: give `from`, `to` and `steps` (or `values`)"),
        };
        if table.mode == Mode::Scale && !base.as_ref().is_some_and(is_numeric) {
            bail!(
                "sweep axis `{name}`: mode = \"scale\" multiplies the key's value, but this configuration has no number at `{name}` \
                 (give it in the configuration, or use mode = \"absolute\")"
            );
        }
        Ok(Self { key, mode: table.mode, spacing: table.scale, listed: table.values.is_some(), values, base })
    }

    /// Writes value `i` of the axis into `table`.
    pub fn apply(&self, i: usize, table: &mut Table, joints: usize) -> Result<()> {
        let v = &self.values[i];
        let value = match (self.mode, &self.base) {
            (Mode::Scale, Some(base)) => scaled(base, v.number.unwrap_or(1.0)),
            _ => match (v.number, &self.base) {
                // An integer key (a seed) stays an integer.
                (Some(x), Some(Value::Integer(_))) if x.fract() == 0.0 && x.abs() < 9e15 => Value::Integer(x as i64),
                _ => v.value.clone(),
            },
        };
        self.key.set(table, value, joints)
    }

    /// Where the configuration's own setting lies on the axis, in value steps from the
    /// first value (0 at the first, n − 1 at the last; between for a value between
    /// two): `None` when it is not on the axis.
    pub fn base_position(&self) -> Option<f64> {
        let base = match self.mode {
            Mode::Scale => 1.0,
            Mode::Absolute => match &self.base {
                Some(v) if v.as_float().is_some() || v.as_integer().is_some() => v.as_float().unwrap_or_else(|| v.as_integer().unwrap_or(0) as f64),
                Some(v) => return self.values.iter().position(|a| &a.value == v).map(|i| i as f64),
                None => return None,
            },
        };
        let t = |x: f64| if self.spacing == Spacing::Log { x.ln() } else { x };
        let numbers: Option<Vec<f64>> = self.values.iter().map(|v| v.number).collect();
        let numbers = numbers?;
        if numbers.len() == 1 {
            return (numbers[0] == base).then_some(0.0);
        }
        numbers.windows(2).enumerate().find_map(|(i, w)| {
            let (a, b, x) = (t(w[0]), t(w[1]), t(base));
            let f = (x - a) / (b - a);
            ((0.0..=1.0).contains(&f)).then_some(i as f64 + f)
        })
    }

    /// The axis title: the key, "× factor" in scale mode.
    pub fn title(&self) -> String {
        match self.mode {
            Mode::Scale => format!("{} (× factor)", self.key.text),
            Mode::Absolute => self.key.text.clone(),
        }
    }
}

/// A listed value of axis `name`.
fn listed(name: &str, x: &Value, mode: Mode) -> Result<AxisValue> {
    let number = x.as_float().or(x.as_integer().map(|i| i as f64));
    if mode == Mode::Scale && number.is_none() {
        bail!("sweep axis `{name}`: mode = \"scale\" needs numbers, got {x}");
    }
    if number.is_some_and(|n| !n.is_finite()) {
        bail!("sweep axis `{name}`: values must be finite, got {x}");
    }
    let label = match (x, number) {
        (_, Some(n)) => format!("{n}"),
        (Value::String(s), _) => s.clone(),
        (other, _) => other.to_string(),
    };
    Ok(AxisValue { label, number, value: x.clone() })
}

/// The `steps` values from `from` to `to` of axis `name`.
pub fn range(name: &str, from: f64, to: f64, steps: usize, spacing: Spacing) -> Result<Vec<f64>> {
    if !(from.is_finite() && to.is_finite()) {
        bail!("sweep axis `{name}`: `from` and `to` must be finite, got {from} and {to}");
    }
    if steps == 0 {
        bail!("sweep axis `{name}`: the range is empty (steps = 0)");
    }
    if steps == 1 && from != to {
        bail!("sweep axis `{name}`: steps = 1 needs from = to (got {from} and {to})");
    }
    if spacing == Spacing::Log && !(from > 0.0 && to > 0.0) {
        bail!("sweep axis `{name}`: a log range needs from > 0 and to > 0, got {from} and {to}");
    }
    let at = |i: usize| {
        let f = if steps == 1 { 0.0 } else { i as f64 / (steps - 1) as f64 };
        let x = match spacing {
            Spacing::Linear => from + (to - from) * f,
            Spacing::Log => from * (to / from).powf(f),
        };
        // Rounded to 12 significant digits: 10, not 9.999999999999998.
        format!("{x:.11e}").parse().unwrap_or(x)
    };
    // The ends exactly as written.
    Ok((0..steps).map(|i| if i == 0 { from } else if i + 1 == steps { to } else { at(i) }).collect())
}

/// Whether `v` is a number or (nested) lists of numbers.
fn is_numeric(v: &Value) -> bool {
    match v {
        Value::Float(_) | Value::Integer(_) => true,
        Value::Array(a) => !a.is_empty() && a.iter().all(is_numeric),
        _ => false,
    }
}

/// `v` × `factor`, element by element.
fn scaled(v: &Value, factor: f64) -> Value {
    match v {
        Value::Float(x) => Value::Float(x * factor),
        Value::Integer(x) => Value::Float(*x as f64 * factor),
        Value::Array(a) => Value::Array(a.iter().map(|x| scaled(x, factor)).collect()),
        other => other.clone(),
    }
}

/// The seeds of one Monte Carlo draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Draw {
    /// Seed of the plant's parameter error, when it is drawn.
    pub parameter_error_seed: Option<u64>,
    /// Seed of V, when it is drawn.
    pub v_seed: Option<u64>,
}

impl MonteCarloTable {
    /// The draws' seeds: a SplitMix64 stream from `seed`, two numbers per draw
    /// (parameter error, V), kept below 2⁶³ so that they fit a TOML integer.
    pub fn draws(&self) -> Result<Vec<Draw>> {
        if self.draws == 0 {
            bail!("sweep.monte_carlo: draws must be at least 1");
        }
        if self.parameter_error.is_none() && !self.v {
            bail!("sweep.monte_carlo: nothing to draw: set `parameter_error = FRACTION` and/or `v = true`");
        }
        if let Some(f) = self.parameter_error {
            if !(f.is_finite() && (0.0..1.0).contains(&f)) {
                bail!("sweep.monte_carlo.parameter_error: a fraction in [0, 1), got {f}");
            }
        }
        let mut rng = SplitMix64::new(self.seed);
        Ok((0..self.draws)
            .map(|_| {
                let (p, v) = (rng.next_u64() >> 1, rng.next_u64() >> 1);
                Draw { parameter_error_seed: self.parameter_error.map(|_| p), v_seed: self.v.then_some(v) }
            })
            .collect())
    }

    /// Writes draw `d` into `table`.
    pub fn apply(&self, d: &Draw, table: &mut Table) {
        if let (Some(fraction), Some(seed)) = (self.parameter_error, d.parameter_error_seed) {
            let mut uniform = Table::new();
            uniform.insert("fraction".into(), Value::Float(fraction));
            uniform.insert("seed".into(), Value::Integer(seed as i64));
            let mut pe = Table::new();
            pe.insert("uniform".into(), Value::Table(uniform));
            table.insert("parameter_error".into(), Value::Table(pe));
        }
        if let Some(seed) = d.v_seed {
            crate::settings::overlay(table, &crate::settings::nested(&["nac", "v", "seed"], Value::Integer(seed as i64)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{range, Axis, AxisTable, KeyPath, Mode, Segment, Spacing};
    use toml::{Table, Value};

    fn table(text: &str) -> Table {
        text.parse().unwrap()
    }

    fn axis(text: &str) -> AxisTable {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn key_paths_parse_names_and_indices() {
        let k = KeyPath::parse("ann.q[2][0]").unwrap();
        assert_eq!(k.segments, vec![Segment::Name("ann".into()), Segment::Name("q".into()), Segment::Index(2), Segment::Index(0)]);
        for bad in ["", "nac..kp", "nac.kp[", "nac.kp[x]", "nac.kp]1[", "nac.kp[-1]", "[0]"] {
            let e = KeyPath::parse(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("`{bad}`")), "{bad}: {e}");
        }
    }

    #[test]
    fn an_element_of_a_number_expands_it_to_every_joint_and_an_index_past_the_joints_is_refused() {
        let mut t = table("[effects.coulomb]\nlink = 0.01\n");
        KeyPath::parse("effects.coulomb.link[1]").unwrap().set(&mut t, Value::Float(0.5), 2).unwrap();
        assert_eq!(t["effects"]["coulomb"]["link"], Value::Array(vec![Value::Float(0.01), Value::Float(0.5)]));
        let e = KeyPath::parse("effects.coulomb.link[5]").unwrap().set(&mut t, Value::Float(0.5), 2).unwrap_err().to_string();
        assert!(e.contains("`effects.coulomb.link[5]`") && e.contains("index 5 is out of range") && e.contains("2 entries"), "{e}");
        // Missing tables are created.
        KeyPath::parse("filter.lambda").unwrap().set(&mut t, Value::Float(30.0), 2).unwrap();
        assert_eq!(t["filter"]["lambda"], Value::Float(30.0));
    }

    #[test]
    fn ranges_are_linear_or_log_with_exact_ends_and_empty_ones_are_errors() {
        assert_eq!(range("k", 10.0, 30.0, 3, Spacing::Linear).unwrap(), vec![10.0, 20.0, 30.0]);
        let log = range("k", 0.5, 2.0, 3, Spacing::Log).unwrap();
        assert_eq!((log[0], log[2]), (0.5, 2.0));
        assert!((log[1] - 1.0).abs() < 1e-12, "{log:?}");
        for (from, to, steps, spacing, why) in [
            (1.0, 2.0, 0, Spacing::Linear, "empty"),
            (1.0, 2.0, 1, Spacing::Linear, "steps = 1"),
            (0.0, 2.0, 5, Spacing::Log, "log range"),
            (f64::NAN, 2.0, 5, Spacing::Linear, "finite"),
        ] {
            let e = range("filter.lambda", from, to, steps, spacing).unwrap_err().to_string();
            assert!(e.contains("`filter.lambda`") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn a_scale_axis_multiplies_the_configured_value_and_needs_one() {
        let effective = table("[dcbd]\nkp_zeta = [2.0, 4.0]\n");
        let a = Axis::new(&axis("key = 'dcbd.kp_zeta'\nmode = 'scale'\nfrom = 0.5\nto = 2.0\nsteps = 3\nscale = 'log'\n"), &effective, 2).unwrap();
        let mut t = effective.clone();
        a.apply(0, &mut t, 2).unwrap();
        assert_eq!(t["dcbd"]["kp_zeta"], Value::Array(vec![Value::Float(1.0), Value::Float(2.0)]));
        assert_eq!(a.base_position(), Some(1.0));
        let e = Axis::new(&axis("key = 'dcbd.kd_zeta'\nmode = 'scale'\nfrom = 0.5\nto = 2.0\nsteps = 3\n"), &effective, 2).unwrap_err().to_string();
        assert!(e.contains("`dcbd.kd_zeta`") && e.contains("no number"), "{e}");
        let e = Axis::new(&axis("key = 'dcbd.kp_zeta'\nvalues = []\n"), &effective, 2).unwrap_err().to_string();
        assert!(e.contains("`dcbd.kp_zeta`") && e.contains("empty"), "{e}");
        let e = Axis::new(&axis("key = 'dcbd.kp_zeta'\nvalues = [1.0, 2.0]\nlabels = ['a']\n"), &effective, 2).unwrap_err().to_string();
        assert!(e.contains("`dcbd.kp_zeta`") && e.contains("1 labels for 2 values"), "{e}");
    }

    #[test]
    fn the_configurations_own_setting_is_found_on_the_axis() {
        let effective = table("seed = 1\n[filter]\nlambda = 10.0\ndiscretization = 'zoh'\n");
        let lambda = Axis::new(&axis("key = 'filter.lambda'\nfrom = 5.0\nto = 20.0\nsteps = 3\nscale = 'log'\n"), &effective, 2).unwrap();
        assert!((lambda.base_position().unwrap() - 1.0).abs() < 1e-12);
        let outside = Axis::new(&axis("key = 'filter.lambda'\nfrom = 30.0\nto = 70.0\nsteps = 3\n"), &effective, 2).unwrap();
        assert_eq!(outside.base_position(), None);
        let listed = Axis::new(&axis("key = 'filter.discretization'\nvalues = ['tustin', 'zoh']\n"), &effective, 2).unwrap();
        assert_eq!(listed.base_position(), Some(1.0));
        // A seed stays an integer.
        let seeds = Axis::new(&axis("key = 'seed'\nfrom = 1.0\nto = 5.0\nsteps = 5\n"), &effective, 2).unwrap();
        let mut t = effective.clone();
        seeds.apply(2, &mut t, 2).unwrap();
        assert_eq!(t["seed"], Value::Integer(3));
        assert_eq!(seeds.mode, Mode::Absolute);
    }
}
