//! The HTML pages of the view: one self-contained file each, with three.js (vendored, MIT,
//! `web/vendor/three`) embedded as `data:` URLs in an import map, so that a page opened from disk
//! needs neither a server nor the network.

use base64::Engine as _;

/// The vendored three.js release (npm `three`).
pub const THREE_VERSION: &str = "0.170.0";

const THREE_JS: &str = include_str!("../../web/vendor/three/three.module.min.js");
const ORBIT_JS: &str = include_str!("../../web/vendor/three/OrbitControls.js");
const VIEW_CSS: &str = include_str!("../../web/view.css");
const VIEW_JS: &str = include_str!("../../web/view.js");
const REPLAY_HTML: &str = include_str!("../../web/replay.html");
const REPLAY_JS: &str = include_str!("../../web/replay.js");
const LIVE_HTML: &str = include_str!("../../web/live.html");
const LIVE_JS: &str = include_str!("../../web/live.js");

/// Text safe inside a `<script>` element: no `</` (JSON and base64 stay valid with `<\/`).
fn script_safe(s: &str) -> String {
    s.replace("</", "<\\/")
}

/// The `<head>` shared by both pages: title, style and the import map with three.js and its
/// OrbitControls.
fn head(title: &str) -> String {
    let b64 = |s: &str| base64::engine::general_purpose::STANDARD.encode(s.as_bytes());
    let imports = serde_json::json!({
        "imports": {
            "three": format!("data:text/javascript;base64,{}", b64(THREE_JS)),
            "three/addons/controls/OrbitControls.js": format!("data:text/javascript;base64,{}", b64(ORBIT_JS)),
        }
    });
    format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta name=\"generator\" content=\"rcf {version}, three.js {THREE_VERSION} (MIT)\">\n\
         <title>{title}</title>\n<style>{VIEW_CSS}</style>\n\
         <script type=\"importmap\">{imports}</script>\n</head>\n",
        version = env!("CARGO_PKG_VERSION"),
        title = html_escape(title),
    )
}

/// `&`, `<`, `>` and `"` escaped.
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The replay page of `scene_json` (a [`super::Scene`] as JSON) with the samples `frames`
/// (little-endian `f32`s, `layout.stride` per sample).
pub fn replay_html(title: &str, scene_json: &str, frames: &[f32]) -> String {
    let bytes: Vec<u8> = frames.iter().flat_map(|x| x.to_le_bytes()).collect();
    let data = base64::engine::general_purpose::STANDARD.encode(bytes);
    format!(
        "{head}<body>\n{body}\n<script id=\"rcf-scene\" type=\"application/json\">{scene}</script>\n\
         <script id=\"rcf-frames\" type=\"application/octet-stream\">{data}</script>\n\
         <script type=\"module\">\n{VIEW_JS}\n{REPLAY_JS}\n</script>\n</body></html>\n",
        head = head(title),
        body = REPLAY_HTML,
        scene = script_safe(scene_json),
    )
}

/// The live page (`rcf serve`): the scene comes over the WebSocket.
pub fn live_html() -> String {
    format!(
        "{head}<body>\n{body}\n<script type=\"module\">\n{VIEW_JS}\n{LIVE_JS}\n</script>\n</body></html>\n",
        head = head("rcf live"),
        body = LIVE_HTML,
    )
}
