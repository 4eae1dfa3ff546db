//! `report.html`: one self-contained page per run (inline SVG, CSS and script, the system's
//! fonts, nothing fetched), written by [`crate::run::recorder::Recorder::finish`] beside
//! `report.json`, so `run`, `simulate` and `replay` all leave one.
//!
//! The page shows the trajectory (paths, obstacles with their sensing band, goal or formation
//! targets, the robots' bodies) with a time slider (`<input type=range id="time">` over the
//! ticks) that redraws the bodies at the chosen tick; the verdict and its reason
//! (`#verdict`); the bound with the report's statement; the run's measures; faults and
//! restarts on a timeline; and the per-robot table. Positions are embedded at most
//! [`frames::MAX_FRAMES`] ticks per robot (and [`frames::POSITION_BUDGET`] positions in all),
//! exact at those ticks, which always include the first and the last; between two of them
//! the page interpolates linearly and says so.
//!
//! Each body is a `<circle data-robot="ID">` whose `cx` is x and `cy` is −y (SVG's y points
//! down), and the group holding them says which tick it shows (`data-tick`), so a test reads
//! the drawn positions straight from the page.

pub mod frames;
pub mod sections;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

pub use frames::Scene;
use sections::escape;

use crate::run::report::{Report, WriteError};

/// The page's style sheet.
const CSS: &str = include_str!("page.css");
/// The page's script: decodes the positions, draws the plane, follows the slider.
const JS: &str = include_str!("page.js");
/// Nothing may be fetched: scripts and styles only inline, images only as data.
const CSP: &str =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:";

/// The whole page for `report` and the drawing data of `scene`.
pub fn render(report: &Report, scene: &Scene) -> String {
    let title = format!("{} — {}", report.config, report.outcome.name());
    let last = report.ticks.saturating_sub(1);
    let mut page = String::with_capacity(64 * 1024);
    page.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    page.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    page.push_str(&format!(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"{CSP}\">\n<title>{}</title>\n\
         <style>\n{CSS}</style>\n</head>\n<body>\n",
        escape(&title)
    ));
    page.push_str(&format!(
        "<header><h1>{}</h1><p class=\"description\">{}</p>\
         <p class=\"path\">{}</p></header>\n",
        escape(&report.config),
        escape(&report.description),
        escape(&report.config_path),
    ));
    page.push_str(&sections::verdict(report));
    page.push_str(&format!(
        "<div class=\"columns\">\n<section id=\"scene\"><h2>Trajectory</h2>\
         <div class=\"controls\"><button id=\"play\" type=\"button\" title=\"play\">▶</button>\
         <input type=\"range\" id=\"time\" min=\"0\" max=\"{last}\" step=\"1\" value=\"{last}\" \
         aria-label=\"tick\"><output id=\"tick-readout\" for=\"time\">tick {last}</output>\
         <label><input type=\"checkbox\" id=\"show-edges\" checked> communication edges</label>\
         <label><input type=\"checkbox\" id=\"show-sensing\" checked> sensing discs</label></div>\
         {timeline}\
         <svg id=\"plane\" role=\"img\" aria-label=\"trajectories\"></svg>\
         <p class=\"legend\">Axes in metres. Lines: paths; rings: starts; discs: the bodies at \
         the chosen tick, with their sensing discs (faint) and communication edges (grey); \
         grey: obstacles, dashed: their sensing band; ★ goal; + formation targets.</p>\
         <noscript><p>The drawing needs JavaScript (inline, nothing is fetched); \
         trajectory.svg beside this file shows the paths.</p></noscript></section>\n\
         <aside>\n{}{}</aside>\n</div>\n",
        sections::facts(report),
        sections::bound(report),
        timeline = sections::timeline(report),
    ));
    page.push_str(&sections::event_list(report));
    page.push_str(&sections::robots(report));
    page.push_str(
        "<footer>Written by swarm with the run's report.json and trajectory.csv; \
         self-contained: works offline, fetches nothing.</footer>\n",
    );
    page.push_str("<script type=\"application/json\" id=\"swarm-data\">");
    page.push_str(&frames::data_json(scene));
    page.push_str(&format!(
        "</script>\n<script>\n{JS}</script>\n</body>\n</html>\n"
    ));
    page
}

/// Writes [`render`]'s page to `path`.
pub fn write_report_html(path: &Path, report: &Report, scene: &Scene) -> Result<(), WriteError> {
    let write = || -> std::io::Result<()> {
        let mut out = BufWriter::new(File::create(path)?);
        out.write_all(render(report, scene).as_bytes())?;
        out.flush()
    };
    write().map_err(WriteError::at(path))
}
