//! `report.html` in a real headless browser: a shipped config runs through the real
//! supervisor, then Chromium (driven over the DevTools Protocol) loads the page and the test
//! checks the verdict text, the escaped description, the drawn robots (at the last tick, at a
//! recorded frame exactly as in trajectory.csv, between frames within what decimation
//! allows), that moving the slider redraws them, that the page fetched nothing, the faults
//! on the timeline, and that a screenshot is not blank.
//!
//! Without a browser the tests say so and pass, unless `SWARM_REQUIRE_BROWSER` is set (CI).

#[path = "report_html/cdp.rs"]
mod cdp;
mod common;

use std::collections::BTreeMap;

use common::{config, trajectory, ConfigCopy, Row, Sandbox};
use serde_json::Value;

/// The browser, or `None` (and a note) when there is none and none is required.
fn browser() -> Option<cdp::Browser> {
    match cdp::find_browser() {
        Some(b) => Some(cdp::Browser::start(&b)),
        None => {
            let why = "no headless browser (chromium) on PATH; set SWARM_BROWSER";
            common::skip::skip(common::skip::Need::Browser, why);
            None
        }
    }
}

/// The drawn bodies: the tick the page says it shows, whether it is a recorded frame, and
/// each robot's (x, y) read from its circle (`cx` = x, `cy` = −y).
fn drawn(page: &mut cdp::Page) -> (u64, bool, BTreeMap<u32, [f64; 2]>) {
    let v = page.eval(
        "(() => { const g = document.getElementById('robots'); return { \
           tick: g.getAttribute('data-tick'), exact: g.getAttribute('data-exact'), \
           robots: [...g.querySelectorAll('circle[data-robot]')].map(c => \
             [c.getAttribute('data-robot'), c.getAttribute('cx'), c.getAttribute('cy')]) }; })()",
    );
    let num = |v: &Value| v.as_str().unwrap().parse::<f64>().unwrap();
    let robots = v["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r[0].as_str().unwrap().parse().unwrap(),
                [num(&r[1]), -num(&r[2])],
            )
        })
        .collect();
    let tick = v["tick"].as_str().unwrap().parse().unwrap();
    (tick, v["exact"] == "true", robots)
}

/// Sets the slider to `tick` and dispatches the `input` event a person's drag would.
fn slide(page: &mut cdp::Page, tick: u64) {
    page.eval(&format!(
        "(() => {{ const s = document.getElementById('time'); s.value = '{tick}'; \
           s.dispatchEvent(new Event('input', {{ bubbles: true }})); }})()"
    ));
}

/// trajectory.csv's positions at `tick`, by robot id.
fn at(rows: &[Row], tick: u64) -> BTreeMap<u32, [f64; 2]> {
    rows.iter()
        .filter(|r| r.tick == tick)
        .map(|r| (r.id, [r.x, r.y]))
        .collect()
}

/// Distinct colours and the fraction of pixels that are not white in a PNG.
fn colours(png_bytes: &[u8]) -> (usize, f64, (u32, u32)) {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let distinct: std::collections::HashSet<&[u8]> = pixels.iter().copied().collect();
    let white = pixels
        .iter()
        .filter(|p| p[..3].iter().all(|&c| c >= 250))
        .count();
    let others = 1.0 - white as f64 / pixels.len() as f64;
    (distinct.len(), others, (info.width, info.height))
}

#[test]
fn the_html_report_shows_the_run_and_its_slider_moves_the_robots() {
    let Some(mut browser) = browser() else { return };
    // A description with markup in it: the page must show it as text.
    let cfg = ConfigCopy::edited(
        "grid16.toml",
        &[(
            "16 robots from a scramble",
            "<b id='injected'>16</b> & robots from a scramble",
        )],
    );
    let mut sb = Sandbox::new("html");
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
    let report = sb.report();
    let rows = trajectory(&sb.out);
    let html = sb.out.join("report.html");
    let size = std::fs::metadata(&html).expect("report.html").len();
    eprintln!("report.html: {size} bytes");
    assert!(size < 5_000_000, "report.html is {size} bytes");

    let mut page = browser.page();
    page.open(&html);

    let verdict = page.eval("document.getElementById('verdict').textContent");
    let verdict = verdict.as_str().unwrap();
    assert_eq!(report["outcome"]["verdict"], "converged");
    assert!(verdict.contains("converged"), "{verdict}");
    assert!(
        verdict.contains(report["summary"].as_str().unwrap()),
        "{verdict}"
    );
    let bound = page.eval("document.getElementById('bound').textContent");
    let bound = bound.as_str().unwrap();
    assert!(
        bound.contains(report["bound"]["statement"].as_str().unwrap()),
        "{bound}"
    );
    assert!(
        bound.contains("rules out local maxima, not traps"),
        "{bound}"
    );
    let description = page.eval(
        "[document.querySelector('header .description').textContent, \
          document.getElementById('injected') === null]",
    );
    assert_eq!(
        description,
        serde_json::json!([
            "<b id='injected'>16</b> & robots from a scramble to a 4×4 grid of spacing 1 on the \
             grid graph (24 edges); id = 4·row + col + 1, row 0 at the bottom",
            true
        ])
    );
    // Self-contained: nothing was fetched, and the table has a row per robot.
    let fetched = page.eval("performance.getEntriesByType('resource').length");
    assert_eq!(fetched, 0, "the page fetched something");
    let table = page.eval("document.querySelectorAll('#robot-table tbody tr').length");
    assert_eq!(table, 16);

    // At load the page shows the last tick: the run's final positions, exactly.
    let last = report["ticks"].as_u64().unwrap() - 1;
    let (tick, exact, shown) = drawn(&mut page);
    assert_eq!((tick, exact), (last, true));
    assert_eq!(shown.len(), 16);
    assert_eq!(shown, at(&rows, last), "the bodies at the last tick");

    // A recorded frame in the middle: the bodies move there, exactly as in trajectory.csv.
    let frames: Vec<u64> = serde_json::from_value(
        page.eval("JSON.parse(document.getElementById('swarm-data').textContent).frames"),
    )
    .unwrap();
    assert_eq!((frames[0], *frames.last().unwrap()), (0, last));
    assert!(frames.len() <= 2000, "{} frames", frames.len());
    let mid = frames[frames.len() / 3];
    slide(&mut page, mid);
    let (tick, exact, moved) = drawn(&mut page);
    assert_eq!((tick, exact), (mid, true));
    assert_ne!(moved, shown, "the slider did not move the robots");
    assert_eq!(moved, at(&rows, mid), "the bodies at tick {mid}");

    // Between two frames the page interpolates: each body lies within the path length the
    // robot travelled between the two frames of its true position.
    let k = frames
        .windows(2)
        .position(|w| w[1] > w[0] + 1)
        .expect("decimated");
    let (a, b) = (frames[k], frames[k + 1]);
    let between = a + (b - a) / 2;
    slide(&mut page, between);
    let (tick, exact, inter) = drawn(&mut page);
    assert_eq!((tick, exact), (between, false));
    let truth = at(&rows, between);
    for (id, p) in &inter {
        let path: f64 = (a..b)
            .map(|t| {
                let (p, q) = (at(&rows, t)[id], at(&rows, t + 1)[id]);
                (p[0] - q[0]).hypot(p[1] - q[1])
            })
            .sum();
        let q = truth[id];
        let off = (p[0] - q[0]).hypot(p[1] - q[1]);
        assert!(
            off <= path + 1e-12,
            "robot {id} at tick {between}: {off} > {path}"
        );
    }

    at_1280_by_900(&mut page, &report);

    slide(&mut page, 0);
    assert_eq!(drawn(&mut page).2, at(&rows, 0), "the bodies at tick 0");
    slide(&mut page, last);
    let png = page.screenshot();
    std::fs::write(sb.out.join("screenshot.png"), &png).unwrap();
    let (distinct, ink, (w, h)) = colours(&png);
    eprintln!(
        "screenshot {w}×{h}: {distinct} colours, {:.1} % not white",
        100.0 * ink
    );
    assert!(w >= 800 && h >= 800, "{w}×{h}");
    assert!(distinct >= 64, "only {distinct} colours: blank?");
    assert!(
        ink >= 0.05,
        "only {:.2} % of the pixels are not white",
        100.0 * ink
    );
}

/// In a 1280×900 window: the slider and the timeline are in the first screen, the plane has
/// axes with values and units, the grid graph's 24 edges and 16 sensing discs are drawn (and
/// the toggle hides the edges), the tick counts agree, and the robots table is not clipped.
fn at_1280_by_900(page: &mut cdp::Page, report: &Value) {
    page.call(
        "Emulation.setDeviceMetricsOverride",
        serde_json::json!({"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": false}),
    );
    let v = page.eval(
        "(() => { window.scrollTo(0, 0); \
           const box = (id) => document.getElementById(id).getBoundingClientRect(); \
           const edges = [...document.querySelectorAll('#edges line')]; \
           const long = edges.filter(l => Math.hypot(l.getAttribute('x2') - l.getAttribute('x1'), \
             l.getAttribute('y2') - l.getAttribute('y1')) > 0).length; \
           const shown = () => getComputedStyle(document.getElementById('edges')).display; \
           const before = shown(); const t = document.getElementById('show-edges'); \
           t.click(); const after = shown(); t.click(); \
           const scroll = document.querySelector('#robot-table .scroll'); \
           const facts = [...document.querySelectorAll('.facts div')] \
             .find(d => d.querySelector('dt').textContent === 'ticks'); \
           return { height: window.innerHeight, slider: box('time').bottom, \
             timeline: box('timeline').bottom, \
             x: document.querySelectorAll('.axis-label[data-axis=x]').length, \
             y: document.querySelectorAll('.axis-label[data-axis=y]').length, \
             titles: [...document.querySelectorAll('.axis-title')].map(t => t.textContent), \
             edges: edges.length, long, before, after, \
             discs: document.querySelectorAll('#sensing circle').length, \
             readout: document.getElementById('tick-readout').textContent, \
             ticks: facts.querySelector('dd').textContent, \
             clipped: scroll.scrollHeight > scroll.clientHeight + 1 \
               || scroll.scrollWidth > scroll.clientWidth + 1 }; })()",
    );
    assert_eq!(v["height"], 900, "{v}");
    let bottom = |k: &str| v[k].as_f64().unwrap();
    assert!(
        bottom("slider") <= 900.0,
        "the slider is below the fold: {v}"
    );
    assert!(
        bottom("timeline") <= 900.0,
        "the timeline is below the fold: {v}"
    );
    assert!(
        v["x"].as_u64().unwrap() >= 2 && v["y"].as_u64().unwrap() >= 2,
        "{v}"
    );
    assert_eq!(v["titles"], serde_json::json!(["x (m)", "y (m)"]));
    assert_eq!(
        (v["edges"].as_u64(), v["discs"].as_u64()),
        (Some(24), Some(16)),
        "{v}"
    );
    assert!(v["long"].as_u64().unwrap() >= 1, "no edge drawn: {v}");
    assert_eq!(
        (&v["before"], &v["after"]),
        (&serde_json::json!("inline"), &serde_json::json!("none")),
        "{v}"
    );
    let ticks = report["ticks"].as_u64().unwrap();
    let last = ticks - 1;
    assert!(
        v["readout"]
            .as_str()
            .unwrap()
            .contains(&format!(" (of 0 to {last}) · t = ")),
        "{v}"
    );
    assert_eq!(v["ticks"], format!("{ticks} (tick 0 to {last})"));
    assert_eq!(v["clipped"], false, "the robots table is clipped: {v}");
}

#[test]
fn faults_and_restarts_are_on_the_timeline_and_a_marker_moves_the_slider() {
    let Some(mut browser) = browser() else { return };
    let mut sb = Sandbox::new("html-faults");
    let done = sb.run(&["run", config("grid16-faults.toml").to_str().unwrap()]);
    // The verdict is tests/faults.rs's business; the page must show whichever it was.
    assert!(
        matches!(done.code, 0 | 1),
        "{}\n{}",
        done.stdout,
        done.stderr
    );
    let report = sb.report();
    let injected: Vec<u64> = report["faults"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["injected_at_tick"].as_u64())
        .collect();
    assert!(!injected.is_empty(), "no fault injected: {report}");
    let restarts = report["restarts"].as_array().unwrap().len();

    let mut page = browser.page();
    page.open(&sb.out.join("report.html"));
    let verdict = page.eval("document.getElementById('verdict').textContent");
    let name = report["outcome"]["verdict"].as_str().unwrap();
    assert!(verdict.as_str().unwrap().contains(name), "{verdict}");
    let marks = page.eval(
        "[...document.querySelectorAll('#timeline .event')].map(e => \
           [e.classList[1], Number(e.getAttribute('data-tick'))])",
    );
    let marks: Vec<(String, u64)> = serde_json::from_value(marks).unwrap();
    let faults: Vec<u64> = marks
        .iter()
        .filter(|m| m.0 == "fault")
        .map(|m| m.1)
        .collect();
    let mut expected = injected.clone();
    expected.sort();
    assert_eq!(faults, expected, "fault markers");
    assert_eq!(marks.iter().filter(|m| m.0 == "down").count(), restarts);
    // Clicking a marker moves the slider and the bodies to its tick.
    let tick = injected[0];
    page.eval(&format!(
        "document.querySelector('#timeline .event.fault[data-tick=\"{tick}\"]')\
           .dispatchEvent(new MouseEvent('click', {{ bubbles: true }}))"
    ));
    let slider = page.eval("Number(document.getElementById('time').value)");
    assert_eq!(slider, tick);
    assert_eq!(drawn(&mut page).0, tick);
    let rows = page.eval("[...document.querySelectorAll('#robot-table tbody tr td:nth-child(6)')].map(t => Number(t.textContent))");
    let shown: u64 = serde_json::from_value::<Vec<u64>>(rows)
        .unwrap()
        .iter()
        .sum();
    let total: u64 = report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["restarts"].as_u64().unwrap())
        .sum();
    assert_eq!(shown, total, "restarts in the table");
}
