//! Planner options as clients give them, and their validation into the
//! core's [`PlanOptions`].

use std::collections::BTreeMap;
use std::fmt;

use serde::de::value::MapAccessDeserializer;
use serde::de::{DeserializeSeed, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use super::error::{check_range, ErrorKind, RequestError};
use super::grid::MAX_TOLERANCE_CELLS;
use crate::plan::kind::own_option;
use crate::plan::travel::{Objective, PowerModel, DEFAULT_CRUISE_SPEED_MPS};
use crate::plan::{Heuristic, OwnValue, OwnValueError, OwnValues, PlanOptions, PlannerKind};

/// Largest accepted smoothing clearance, in cells (`clearance_m / resolution_m`);
/// it bounds the cost of each line-of-sight check.
pub const MAX_CLEARANCE_CELLS: f64 = 32.0;

/// Planner options; every field optional, `null` meaning the default.
/// Besides the options every planner reads, `own` holds the options a
/// registered planner declares as its own ([`crate::plan::own`]), by name,
/// as the client gave them.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, remote = "Self")]
pub struct OptionsInput {
    #[serde(default)]
    pub heuristic: Option<Heuristic>,
    #[serde(default)]
    pub smoothing: Option<bool>,
    #[serde(default)]
    pub clearance_m: Option<f64>,
    /// Also return the expanded cells of each planner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub return_expanded: Option<bool>,
    /// Plan for a round hull of this radius, m (default 0: a point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_radius_m: Option<f64>,
    /// Clearance beyond the hull's radius, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_margin_m: Option<f64>,
    /// Soft clearance cost weight (default 0: off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_weight: Option<f64>,
    /// Distance over which the soft cost falls to zero, m (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_decay_m: Option<f64>,
    /// A start or goal on a blocked cell moves to the nearest free cell
    /// centre within this distance, m (default 0: it is refused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endpoint_tolerance_m: Option<f64>,
    /// What the planners minimise (default `distance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<Objective>,
    /// Speed through the water for travel times, m/s (default 1; a
    /// simulation's is its vehicle's `max_surge_mps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cruise_speed_mps: Option<f64>,
    /// Hotel load for energies, W (a simulation's is its vehicle's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hotel_power_w: Option<f64>,
    /// Propulsion power at 1 m/s for energies, W (a simulation's is its
    /// vehicle's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_power_w_at_1mps: Option<f64>,
    /// The planners' own options, by name (decoded through the registry).
    #[serde(skip)]
    pub own: BTreeMap<String, Value>,
}

/// Reads the options object: a key some registered planner owns goes to
/// `own`, every other key to the fields above (an unknown one is an error
/// at its key, as for any other object).
impl<'de> Deserialize<'de> for OptionsInput {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Options;
        impl<'de> Visitor<'de> for Options {
            type Value = OptionsInput;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object of options")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<OptionsInput, A::Error> {
                let mut own = BTreeMap::new();
                let mut input = OptionsInput::deserialize(MapAccessDeserializer::new(Diverting {
                    map,
                    own: &mut own,
                }))?;
                input.own = own;
                Ok(input)
            }
        }
        d.deserialize_map(Options)
    }
}

/// A map whose planner-owned entries are set aside as they are read.
struct Diverting<'o, A> {
    map: A,
    own: &'o mut BTreeMap<String, Value>,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Diverting<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        mut seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        loop {
            // The key is read inside the map's own key, so an error in it
            // (an unknown or repeated field) points at that key.
            let key = Key {
                seed,
                seen: self.own,
            };
            match self.map.next_key_seed(key)? {
                None => return Ok(None),
                Some(Keyed::Common(key)) => return Ok(Some(key)),
                Some(Keyed::Own(name, unused)) => {
                    let value = self.map.next_value::<Value>()?;
                    self.own.insert(name, value);
                    seed = unused;
                }
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// A key: a planner's own option (with the common fields' key seed handed
/// back), or a common field's.
enum Keyed<K, V> {
    Own(String, K),
    Common(V),
}

/// Reads a key, and hands it to the common fields' seed unless a planner
/// owns it.
struct Key<'o, K> {
    seed: K,
    seen: &'o BTreeMap<String, Value>,
}

impl<'de, K: DeserializeSeed<'de>> DeserializeSeed<'de> for Key<'_, K> {
    type Value = Keyed<K, K::Value>;
    fn deserialize<D: Deserializer<'de>>(self, de: D) -> Result<Self::Value, D::Error> {
        de.deserialize_str(self)
    }
}

impl<'de, K: DeserializeSeed<'de>> Visitor<'de> for Key<'_, K> {
    type Value = Keyed<K, K::Value>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an option's name")
    }
    fn visit_str<E: serde::de::Error>(self, key: &str) -> Result<Self::Value, E> {
        use serde::de::IntoDeserializer;
        if own_option(key).is_none() {
            // Reading a key can only fail on a name no field has.
            return self
                .seed
                .deserialize(key.into_deserializer())
                .map(Keyed::Common)
                .map_err(|e: E| {
                    let owned: Vec<String> = PlannerKind::all()
                        .flat_map(|k| k.planner().own_options())
                        .map(|o| format!("`{}`", o.name))
                        .collect();
                    E::custom(format_args!(
                        "{e}, or a planner's own: {}",
                        owned.join(", ")
                    ))
                });
        }
        if self.seen.contains_key(key) {
            return Err(E::custom(format_args!("duplicate field `{key}`")));
        }
        Ok(Keyed::Own(key.to_string(), self.seed))
    }
}

/// Writes the options as one object, the planners' own among the rest.
impl Serialize for OptionsInput {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        struct Common<'a>(&'a OptionsInput);
        impl Serialize for Common<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                OptionsInput::serialize(self.0, s)
            }
        }
        #[derive(Serialize)]
        struct Both<'a> {
            #[serde(flatten)]
            common: Common<'a>,
            #[serde(flatten)]
            own: &'a BTreeMap<String, Value>,
        }
        Both {
            common: Common(self),
            own: &self.own,
        }
        .serialize(s)
    }
}

/// Fastest accepted cruise speed, m/s (an AUV cruises at 1–2.5 m/s).
pub const MAX_CRUISE_SPEED_MPS: f64 = 10.0;
/// Slowest `cruise_speed_mps`: 1 cm/s (slower, the times of a large map
/// stop meaning anything: a 1200 km crossing already takes four years).
pub const MIN_CRUISE_SPEED_MPS: f64 = 0.01;
/// Largest accepted power of the power model, W.
pub const MAX_POWER_W: f64 = 1.0e4;

/// Largest soft clearance cost weight.
pub const MAX_CLEARANCE_WEIGHT: f64 = 100.0;

impl OptionsInput {
    /// The validated `endpoint_tolerance_m`, at most
    /// [`MAX_TOLERANCE_CELLS`] cells.
    pub fn endpoint_tolerance_m(&self, resolution_m: f64) -> Result<f64, RequestError> {
        let max_m = MAX_TOLERANCE_CELLS * resolution_m;
        self.endpoint_tolerance_m
            .map(|t| check_range(t, "/options/endpoint_tolerance_m", 0.0, max_m, true))
            .transpose()
            .map(|t| t.unwrap_or(0.0))
    }

    /// Validated core options; `resolution_m` is needed to bound the clearance.
    pub fn to_options(&self, resolution_m: f64) -> Result<PlanOptions, RequestError> {
        // Distances in metres, bounded by 32 cells at this resolution.
        let max_m = MAX_CLEARANCE_CELLS * resolution_m;
        let metres = |value: Option<f64>, name: &str, default: f64, lo_inclusive: bool| {
            value
                .map(|v| check_range(v, &format!("/options/{name}"), 0.0, max_m, lo_inclusive))
                .transpose()
                .map(|v| v.unwrap_or(default))
        };
        let clearance_m = metres(self.clearance_m, "clearance_m", 0.0, true)?;
        let vehicle_radius_m = metres(self.vehicle_radius_m, "vehicle_radius_m", 0.0, true)?;
        let safety_margin_m = metres(self.safety_margin_m, "safety_margin_m", 0.0, true)?;
        if vehicle_radius_m + safety_margin_m > max_m {
            return Err(RequestError::new(
                ErrorKind::InvalidOption,
                "/options/safety_margin_m",
                format!(
                    "vehicle_radius_m + safety_margin_m must be at most {MAX_CLEARANCE_CELLS} \
                     cells ({max_m} m at this resolution), got {}",
                    vehicle_radius_m + safety_margin_m
                ),
            ));
        }
        let clearance_weight = self
            .clearance_weight
            .map(|w| {
                check_range(
                    w,
                    "/options/clearance_weight",
                    0.0,
                    MAX_CLEARANCE_WEIGHT,
                    true,
                )
            })
            .transpose()?
            .unwrap_or(0.0);
        let clearance_decay_m = metres(
            self.clearance_decay_m,
            "clearance_decay_m",
            crate::plan::DEFAULT_CLEARANCE_DECAY_M.min(max_m),
            false,
        )?;
        let cruise_speed_mps = self
            .cruise_speed_mps
            .map(|v| {
                check_range(
                    v,
                    "/options/cruise_speed_mps",
                    MIN_CRUISE_SPEED_MPS,
                    MAX_CRUISE_SPEED_MPS,
                    true,
                )
            })
            .transpose()?
            .unwrap_or(DEFAULT_CRUISE_SPEED_MPS);
        let watts = |value: Option<f64>, name: &str, default: f64| {
            value
                .map(|w| check_range(w, &format!("/options/{name}"), 0.0, MAX_POWER_W, true))
                .transpose()
                .map(|w| w.unwrap_or(default))
        };
        let defaults = PowerModel::default();
        let power = PowerModel {
            hotel_power_w: watts(self.hotel_power_w, "hotel_power_w", defaults.hotel_power_w)?,
            drag_power_w_at_1mps: watts(
                self.drag_power_w_at_1mps,
                "drag_power_w_at_1mps",
                defaults.drag_power_w_at_1mps,
            )?,
        };
        Ok(PlanOptions {
            objective: self.objective.unwrap_or_default(),
            current: None,
            cruise_speed_mps,
            power,
            vehicle_radius_m,
            safety_margin_m,
            clearance_weight,
            clearance_decay_m,
            heuristic: self.heuristic.unwrap_or_default(),
            smoothing: self.smoothing,
            clearance_m,
            return_expanded: self.return_expanded.unwrap_or(false),
            own: self.own_values()?,
        })
    }

    /// The planners' own options, each decoded and checked against its
    /// declaration; `null` leaves an option at its default.
    fn own_values(&self) -> Result<OwnValues, RequestError> {
        let mut values = OwnValues::default();
        for (name, value) in &self.own {
            let pointer = format!("/options/{name}");
            let Some(option) = own_option(name) else {
                return Err(RequestError::new(
                    ErrorKind::InvalidBody,
                    pointer,
                    format!("unknown option `{name}`"),
                ));
            };
            let value = match value {
                Value::Null => continue,
                Value::Bool(b) => OwnValue::Flag(*b),
                Value::Number(n) => OwnValue::Number(n.as_f64().unwrap_or(f64::NAN)),
                other => {
                    return Err(RequestError::new(
                        ErrorKind::InvalidBody,
                        pointer,
                        format!("{name} must be {} or null, got {other}", option.expects()),
                    ))
                }
            };
            values.set(option, value).map_err(|e| {
                let kind = match e {
                    OwnValueError::WrongType { .. } => ErrorKind::InvalidBody,
                    OwnValueError::OutOfRange { .. } => ErrorKind::InvalidOption,
                };
                RequestError::new(kind, pointer.clone(), e.to_string())
            })?;
        }
        Ok(values)
    }

    /// Checks that every planner's own option these options set (to other
    /// than its default) belongs to one of the `planners` they run: an
    /// option no planner reads is a mistake, not a no-op.
    pub fn check_owners(
        options: &PlanOptions,
        planners: &[PlannerKind],
    ) -> Result<(), RequestError> {
        for name in options.own.changed(own_option) {
            let owned = |k: &PlannerKind| k.planner().own_options().iter().any(|o| o.name == name);
            if planners.iter().any(owned) {
                continue;
            }
            let owners: Vec<String> = PlannerKind::all()
                .filter(owned)
                .map(|k| k.to_string())
                .collect();
            let runs: Vec<String> = planners.iter().map(|k| k.to_string()).collect();
            return Err(RequestError::new(
                ErrorKind::InvalidOption,
                format!("/options/{name}"),
                format!(
                    "{name} is an option of {}, which this request does not run (it runs {})",
                    owners.join(" and "),
                    runs.join(", ")
                ),
            ));
        }
        Ok(())
    }
}
