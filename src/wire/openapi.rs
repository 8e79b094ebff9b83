//! The API's OpenAPI document as the server serves it (`GET /openapi.json`):
//! `openapi.yaml` completed from the planner registry, so that a planner's
//! name and its own options are documented from its declarations alone.

use std::sync::OnceLock;

use serde_json::{json, Map, Value};

use crate::plan::{OwnKind, OwnOption, PlannerKind};

/// The hand-written part: every route and schema but the planners' names
/// and own options.
const WRITTEN: &str = include_str!("../../openapi.yaml");

/// The served document.
pub fn document() -> &'static Value {
    static DOCUMENT: OnceLock<Value> = OnceLock::new();
    DOCUMENT.get_or_init(|| {
        let mut doc: Value = serde_norway::from_str(WRITTEN).expect("openapi.yaml is YAML");
        complete(&mut doc);
        doc
    })
}

/// The served document as JSON text.
pub fn document_json() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| serde_json::to_string(document()).expect("a JSON value serialises"))
}

/// Fills in `PlannerKind`'s names and every planner's own options under
/// `Options`.
fn complete(doc: &mut Value) {
    let schemas = &mut doc["components"]["schemas"];
    schemas["PlannerKind"]["enum"] = PlannerKind::all().map(|k| json!(k.as_str())).collect();
    let properties = schemas["Options"]["properties"]
        .as_object_mut()
        .expect("openapi.yaml's Options has properties");
    for kind in PlannerKind::all() {
        for option in kind.planner().own_options() {
            properties.insert(option.name.to_string(), schema_of(kind, option));
        }
    }
}

/// The JSON Schema of one owned option, `null` meaning its default.
fn schema_of(kind: PlannerKind, option: &OwnOption) -> Value {
    let mut schema = Map::new();
    match option.kind {
        OwnKind::Flag { default } => {
            schema.insert("type".into(), json!(["boolean", "null"]));
            schema.insert("default".into(), json!(default));
        }
        OwnKind::Number {
            min,
            min_inclusive,
            max,
            default,
        } => {
            schema.insert("type".into(), json!(["number", "null"]));
            let lower = if min_inclusive {
                "minimum"
            } else {
                "exclusiveMinimum"
            };
            schema.insert(lower.into(), json!(min));
            schema.insert("maximum".into(), json!(max));
            if let Some(default) = default {
                schema.insert("default".into(), json!(default));
            }
        }
    }
    schema.insert(
        "description".into(),
        json!(format!(
            "Option of `{kind}` (refused when the request does not run it): {}",
            option.description
        )),
    );
    Value::Object(schema)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_planner_and_its_options_are_documented() {
        let schemas = &document()["components"]["schemas"];
        let names: Vec<&str> = schemas["PlannerKind"]["enum"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(names, ["astar", "improved_astar", "jps", "theta_star"]);
        let options = &schemas["Options"]["properties"];
        assert_eq!(
            options["allow_corner_cutting"]["type"],
            json!(["boolean", "null"])
        );
        assert_eq!(options["allow_corner_cutting"]["default"], json!(false));
        assert_eq!(options["min_obstacle_rate"]["exclusiveMinimum"], json!(0.0));
        assert_eq!(options["min_obstacle_rate"]["maximum"], json!(1.0));
        assert_eq!(options["min_obstacle_rate"]["default"], json!(0.05));
        assert_eq!(options["heuristic_weight"]["minimum"], json!(0.0));
        assert!(options["heuristic_weight"].get("default").is_none());
        assert!(options["heuristic_weight"]["description"]
            .as_str()
            .unwrap()
            .starts_with("Option of `improved_astar`"));
    }
}
