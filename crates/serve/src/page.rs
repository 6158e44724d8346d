//! The page `evoi serve` serves: one HTML file with its style sheet and script inlined, so that
//! it makes no request but to the server's own API.

const HTML: &str = include_str!("page/index.html");
const CSS: &str = include_str!("page/style.css");
const JS: &str = include_str!("page/app.js");

/// The page, whole.
pub(crate) fn html() -> String {
    HTML.replacen("/*STYLE*/", CSS, 1).replacen("/*SCRIPT*/", JS, 1)
}
