//! The mission viewer's files, embedded in the binary so that one artefact
//! is the whole deployment (no CDN, nothing fetched from outside).

use axum::extract::Path;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};

use super::Problem;

/// (name, media type, contents) of every file under `static/`.
const FILES: &[(&str, &str, &str)] = &[
    (
        "index.html",
        "text/html; charset=utf-8",
        include_str!("../../static/index.html"),
    ),
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/app.js"),
    ),
    (
        "state.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/state.js"),
    ),
    (
        "grid.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/grid.js"),
    ),
    (
        "planners.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/planners.js"),
    ),
    (
        "draw.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/draw.js"),
    ),
    (
        "plots.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/plots.js"),
    ),
    (
        "api.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/api.js"),
    ),
    (
        "planning.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/planning.js"),
    ),
    (
        "session.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/session.js"),
    ),
    (
        "export.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/export.js"),
    ),
    (
        "chart.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/chart.js"),
    ),
    (
        "currents.js",
        "text/javascript; charset=utf-8",
        include_str!("../../static/currents.js"),
    ),
    (
        "style.css",
        "text/css; charset=utf-8",
        include_str!("../../static/style.css"),
    ),
];

fn file(name: &str) -> Response {
    match FILES.iter().find(|(n, _, _)| *n == name) {
        Some((_, media, body)) => {
            let mut r = (*body).into_response();
            r.headers_mut()
                .insert(header::CONTENT_TYPE, HeaderValue::from_static(media));
            r.headers_mut()
                .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
            r
        }
        None => Problem::not_found(format!("no static file {name:?}")).into_response(),
    }
}

pub(super) async fn index() -> Response {
    file("index.html")
}

pub(super) async fn static_file(Path(name): Path<String>) -> Response {
    file(&name)
}

#[cfg(test)]
mod tests {
    use super::FILES;

    #[test]
    fn the_page_references_only_embedded_local_files() {
        let html = FILES[0].2;
        // Every file is loaded by the page or imported by a module.
        for (name, _, _) in &FILES[1..] {
            let imported = FILES
                .iter()
                .any(|(_, _, body)| body.contains(&format!("from \"./{name}\"")));
            assert!(
                html.contains(&format!("/static/{name}")) || imported,
                "neither index.html nor a module loads {name}"
            );
        }
        // Every module a file imports is embedded.
        for (name, _, body) in FILES {
            for import in body.split("from \"./").skip(1) {
                let target = &import[..import.find('"').unwrap()];
                assert!(
                    FILES.iter().any(|(n, _, _)| *n == target),
                    "{name} imports {target}, which is not embedded"
                );
            }
        }
        for (name, _, body) in FILES {
            assert!(
                !body.contains("http://") && !body.contains("https://"),
                "{name} refers to an outside address"
            );
        }
    }
}
