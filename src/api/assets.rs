//! The mission viewer's files, embedded in the binary so that one artefact
//! is the whole deployment (no CDN, nothing fetched from outside).

use axum::extract::Path;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};

use super::Problem;

/// A script of the viewer: (name, media type, contents).
macro_rules! script {
    ($name:literal) => {
        (
            $name,
            "text/javascript; charset=utf-8",
            include_str!(concat!("../../static/", $name)),
        )
    };
}

/// (name, media type, contents) of every file under `static/`.
const FILES: &[(&str, &str, &str)] = &[
    (
        "index.html",
        "text/html; charset=utf-8",
        include_str!("../../static/index.html"),
    ),
    script!("app.js"),
    script!("state.js"),
    script!("grid.js"),
    script!("planners.js"),
    script!("draw.js"),
    script!("plots.js"),
    script!("api.js"),
    script!("planning.js"),
    script!("session.js"),
    script!("export.js"),
    script!("chart.js"),
    script!("currents.js"),
    script!("frame.js"),
    script!("units.js"),
    script!("samples.js"),
    script!("link.js"),
    script!("alerts.js"),
    script!("edit.js"),
    script!("input.js"),
    script!("progress.js"),
    script!("socket.js"),
    script!("offline.js"),
    script!("session-worker.js"),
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
        // Every file is loaded by the page, imported by a module, or
        // started by one as a worker.
        for (name, _, _) in &FILES[1..] {
            let imported = FILES
                .iter()
                .any(|(_, _, body)| body.contains(&format!("from \"./{name}\"")));
            let started = FILES[1..]
                .iter()
                .any(|(_, _, body)| body.contains(&format!("new Worker(\"/static/{name}\")")));
            assert!(
                html.contains(&format!("/static/{name}")) || imported || started,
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
