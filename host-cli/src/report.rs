//! JSON renderings shared by the commands: numbers and metrics.

use std::io::Write as _;

use nartplan_core::Metrics;
use serde_json::{Map, Value};

/// Writes a command's output to stdout. A closed pipe (`nartplan ... | head`)
/// ends the output quietly instead of panicking as `println!` would.
pub fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::anyhow!("cannot write the output: {e}"))
        }
        _ => Ok(()),
    }
}

/// `n` things in a summary line: `1 chain`, `2 chains` (`word` singular, an
/// `s` added for any other count).
pub struct Count<'a>(pub u64, pub &'a str);

impl std::fmt::Display for Count<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Count(n, word) = *self;
        write!(f, "{n} {word}{}", if n == 1 { "" } else { "s" })
    }
}

/// A number for a message, as the user would write it: `{}` (`200`,
/// `-9.25`), but in scientific notation (`1e300`, `1e-300`) when it is
/// very large or very small, where `{}` would print hundreds of digits.
pub fn shown(x: f64) -> String {
    let a = x.abs();
    if x.is_finite() && x != 0.0 && !(1e-5..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// An `f32` as the `f64` of its shortest decimal form (`1e-3`, not
/// `0.0010000000474974513`; `1e-40`, not `9.99994610111476e-41`): the
/// number the user wrote, for a message or a bound computed from it.
pub fn decimal(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

/// An `f32` for a message: its shortest decimal form, in [`shown`]'s notation.
pub fn shown_f32(x: f32) -> String {
    shown(decimal(x))
}

/// An `f32` as a JSON number with its shortest decimal form (`0.648`, not
/// `0.6480000019073486`); NaN and infinities become `null`.
pub fn num(x: f32) -> Value {
    if !x.is_finite() {
        return Value::Null;
    }
    Value::from(decimal(x))
}

/// The metrics object of `eval` (and of a plan file's `"metrics"`):
/// `J`, `E`, `TPOC` (percent), `EP`, `ETR`, `EART` (steps), `ETAK`, `EIK`
/// (fractions), `lifetimes` (steps, per UAV), `energy_used` (units, per UAV),
/// plus `missed_rendezvous`, `penalty` and `reports` (per agent, mission order).
pub fn metrics_json(m: &Metrics) -> Map<String, Value> {
    let mut o = Map::new();
    o.insert("J".into(), num(m.j));
    o.insert("E".into(), num(m.e));
    o.insert("TPOC".into(), num(m.tpoc));
    o.insert("EP".into(), num(m.ep));
    o.insert("ETR".into(), Value::from(m.etr));
    o.insert("EART".into(), num(m.eart));
    o.insert("ETAK".into(), num(m.etak));
    o.insert("EIK".into(), num(m.eik));
    o.insert(
        "lifetimes".into(),
        Value::Array(m.lifetimes.iter().map(|&l| Value::from(l)).collect()),
    );
    o.insert(
        "energy_used".into(),
        Value::Array(m.energy_used.iter().map(|&e| num(e)).collect()),
    );
    o.insert("missed_rendezvous".into(), Value::from(m.missed_rendezvous));
    o.insert("penalty".into(), num(m.penalty));
    o.insert(
        "reports".into(),
        Value::Array(m.reports.iter().map(|&r| Value::from(r)).collect()),
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_form() {
        assert_eq!(num(0.648).to_string(), "0.648");
        assert_eq!(num(f32::NAN), Value::Null);
        assert_eq!(num(2.0).to_string(), "2.0");
    }

    #[test]
    fn huge_and_tiny_numbers_are_shown_in_scientific_notation() {
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-1e300), "-1e300");
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(2.5e15), "2.5e15");
        assert_eq!(shown(99999.0), "99999");
        assert_eq!(shown(-9.25), "-9.25");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(0.001), "0.001");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::INFINITY), "inf");
    }

    #[test]
    fn an_f32_is_shown_as_written() {
        assert_eq!(shown_f32(1e-40), "1e-40");
        assert_eq!(shown_f32(0.954), "0.954");
        assert_eq!(shown_f32(f32::MIN_POSITIVE), "1.1754944e-38");
        assert_eq!(decimal(1e-3), 0.001);
    }
}
