//! Options a planner owns: declared in the planner's own file
//! ([`GlobalPlanner::own_options`](super::GlobalPlanner::own_options)),
//! carried by every query in [`OwnValues`], and read back by the planner
//! through its declaration. The wire layer decodes, range-checks and
//! documents them from the declarations alone, so a planner with options of
//! its own is still one file plus its line in the registry.

/// One option a planner owns: its name on the wire, its type and bounds,
/// its default, and what it does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnOption {
    /// The name under `options` (`"allow_corner_cutting"`).
    pub name: &'static str,
    /// One or two sentences on what it does, for the API's documentation.
    pub description: &'static str,
    pub kind: OwnKind,
}

/// An option's type, bounds and default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OwnKind {
    /// A switch.
    Flag { default: bool },
    /// A finite number in `[min, max]` (`(min, max]` unless
    /// `min_inclusive`); `default: None` means the planner works the value
    /// out itself when none is given.
    Number {
        min: f64,
        min_inclusive: bool,
        max: f64,
        default: Option<f64>,
    },
}

/// A value of an owned option.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OwnValue {
    Flag(bool),
    Number(f64),
}

/// Why a value does not fit its option.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OwnValueError {
    #[error("{name} must be {expected}")]
    WrongType {
        name: &'static str,
        expected: &'static str,
    },
    #[error("{name} must be a finite number in {}{min}, {max}], got {value}", if *min_inclusive { '[' } else { '(' })]
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        min_inclusive: bool,
        max: f64,
    },
}

impl OwnOption {
    /// A switch that is off unless `default`.
    pub const fn flag(name: &'static str, default: bool, description: &'static str) -> Self {
        Self {
            name,
            description,
            kind: OwnKind::Flag { default },
        }
    }

    /// A number in its bounds.
    pub const fn number(
        name: &'static str,
        (min, min_inclusive, max): (f64, bool, f64),
        default: Option<f64>,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            kind: OwnKind::Number {
                min,
                min_inclusive,
                max,
                default,
            },
        }
    }

    /// What a value of this option is: `"a boolean"` or `"a number"`.
    pub fn expects(&self) -> &'static str {
        match self.kind {
            OwnKind::Flag { .. } => "a boolean",
            OwnKind::Number { .. } => "a number",
        }
    }

    /// `value` when it has this option's type and lies in its bounds.
    pub fn check(&self, value: OwnValue) -> Result<OwnValue, OwnValueError> {
        match (self.kind, value) {
            (OwnKind::Flag { .. }, OwnValue::Flag(_)) => Ok(value),
            (
                OwnKind::Number {
                    min,
                    min_inclusive,
                    max,
                    ..
                },
                OwnValue::Number(v),
            ) => {
                let above = if min_inclusive { v >= min } else { v > min };
                if v.is_finite() && above && v <= max {
                    Ok(value)
                } else {
                    Err(OwnValueError::OutOfRange {
                        name: self.name,
                        value: v,
                        min,
                        min_inclusive,
                        max,
                    })
                }
            }
            _ => Err(OwnValueError::WrongType {
                name: self.name,
                expected: self.expects(),
            }),
        }
    }

    /// Whether `value` is what the option means when it is not given.
    pub fn is_default(&self, value: OwnValue) -> bool {
        match (self.kind, value) {
            (OwnKind::Flag { default }, OwnValue::Flag(v)) => v == default,
            (OwnKind::Number { default, .. }, OwnValue::Number(v)) => default == Some(v),
            _ => false,
        }
    }
}

/// The values of the owned options a query sets; an option not set has its
/// default. Built through [`OwnValues::set`], so every value fits its
/// option.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OwnValues(Vec<(&'static str, OwnValue)>);

impl OwnValues {
    /// Sets `option` to `value`, checked against its type and bounds.
    pub fn set(&mut self, option: &OwnOption, value: OwnValue) -> Result<(), OwnValueError> {
        let value = option.check(value)?;
        match self.0.iter_mut().find(|(name, _)| *name == option.name) {
            Some(slot) => slot.1 = value,
            None => self.0.push((option.name, value)),
        }
        Ok(())
    }

    /// These values with `option` set to `value`.
    ///
    /// # Panics
    /// If the value does not fit the option (a constant in code).
    pub fn with(mut self, option: &OwnOption, value: OwnValue) -> Self {
        if let Err(e) = self.set(option, value) {
            panic!("{e}");
        }
        self
    }

    /// The value set for `option`, if any.
    pub fn get(&self, option: &OwnOption) -> Option<OwnValue> {
        self.0
            .iter()
            .find(|(name, _)| *name == option.name)
            .map(|(_, v)| *v)
    }

    /// A switch's value, its default when not set.
    pub fn flag(&self, option: &OwnOption) -> bool {
        match (self.get(option), option.kind) {
            (Some(OwnValue::Flag(v)), _) => v,
            (_, OwnKind::Flag { default }) => default,
            (_, OwnKind::Number { .. }) => panic!("{} is a number, not a switch", option.name),
        }
    }

    /// A number's value, its default (if it has one) when not set.
    pub fn number(&self, option: &OwnOption) -> Option<f64> {
        match (self.get(option), option.kind) {
            (Some(OwnValue::Number(v)), _) => Some(v),
            (_, OwnKind::Number { default, .. }) => default,
            (_, OwnKind::Flag { .. }) => panic!("{} is a switch, not a number", option.name),
        }
    }

    /// The names of the options set to other than their defaults.
    /// (`declared` finds an option's declaration by name).
    pub fn changed(
        &self,
        declared: impl Fn(&str) -> Option<&'static OwnOption>,
    ) -> Vec<&'static str> {
        self.0
            .iter()
            .filter_map(|&(name, value)| match declared(name) {
                Some(option) if option.is_default(value) => None,
                _ => Some(name),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUT: OwnOption = OwnOption::flag("cut", false, "Cut corners.");
    const RATE: OwnOption = OwnOption::number("rate", (0.0, false, 1.0), Some(0.05), "A rate.");
    const WEIGHT: OwnOption = OwnOption::number("weight", (0.0, true, 10.0), None, "A weight.");

    #[test]
    fn unset_options_read_their_defaults_and_set_ones_their_values() {
        let none = OwnValues::default();
        assert!(!none.flag(&CUT));
        assert_eq!(none.number(&RATE), Some(0.05));
        assert_eq!(none.number(&WEIGHT), None);
        let some = none
            .with(&CUT, OwnValue::Flag(true))
            .with(&WEIGHT, OwnValue::Number(0.0))
            .with(&WEIGHT, OwnValue::Number(2.5));
        assert!(some.flag(&CUT));
        assert_eq!(some.number(&WEIGHT), Some(2.5));
        assert_eq!(some.number(&RATE), Some(0.05));
    }

    #[test]
    fn values_outside_their_bounds_or_of_the_wrong_type_are_refused() {
        let mut values = OwnValues::default();
        assert_eq!(
            values
                .set(&RATE, OwnValue::Number(0.0))
                .unwrap_err()
                .to_string(),
            "rate must be a finite number in (0, 1], got 0"
        );
        assert_eq!(
            values
                .set(&WEIGHT, OwnValue::Number(f64::NAN))
                .unwrap_err()
                .to_string(),
            "weight must be a finite number in [0, 10], got NaN"
        );
        assert_eq!(
            values
                .set(&CUT, OwnValue::Number(1.0))
                .unwrap_err()
                .to_string(),
            "cut must be a boolean"
        );
        assert_eq!(values, OwnValues::default());
    }

    #[test]
    fn only_values_other_than_the_default_count_as_changed() {
        let values = OwnValues::default()
            .with(&CUT, OwnValue::Flag(false))
            .with(&RATE, OwnValue::Number(0.05))
            .with(&WEIGHT, OwnValue::Number(1.0));
        let declared = |name: &str| [&CUT, &RATE, &WEIGHT].into_iter().find(|o| o.name == name);
        assert_eq!(values.changed(declared), ["weight"]);
    }
}
