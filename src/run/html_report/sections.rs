//! The parts of `report.html` written as HTML by Rust: the verdict, the bound, the measures,
//! the per-robot table and the fault and restart timeline. Every text from the report goes
//! through [`escape`], since descriptions and exit strings are user text.

use std::fmt::Write;

use crate::run::report::Report;

/// `text` safe inside an HTML or XML attribute or element (the report page, the JUnit
/// file): the five markup characters as entities,
/// line breaks and tabs as character references (attributes would fold them into spaces),
/// and the characters XML 1.0 forbids (other control characters) dropped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => out.push(c),
        }
    }
    out
}

/// A number for people: 4 significant digits, exponent form when very small or large.
fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The verdict and its reason (the report's summary), in the element with id `verdict`.
pub fn verdict(r: &Report) -> String {
    let name = r.outcome.name();
    format!(
        "<section id=\"verdict\" class=\"verdict {name}\"><span class=\"badge\">{name}</span> \
         <span class=\"summary\">{}</span></section>\n",
        escape(&r.summary)
    )
}

/// Run facts: mode, ticks, times, commands the world changed.
pub fn facts(r: &Report) -> String {
    let mut rows = vec![
        ("mode", escape(&r.mode)),
        (
            "ticks",
            match r.ticks {
                0 => "0".to_string(),
                n => format!("{n} (tick 0 to {})", n - 1),
            },
        ),
        (
            "simulated time",
            format!("{} s (dt = {})", num(r.simulated_time), r.dt),
        ),
        ("wall time", format!("{} s", num(r.wall_time_s))),
        ("min separation", num(r.measures.min_separation)),
        (
            "final error",
            format!(
                "{} (tolerance {})",
                num(r.measures.final_error),
                r.tolerance
            ),
        ),
        ("dynamics", escape(&r.dynamics.words())),
        (
            "saturated / rejected commands",
            format!("{} / {}", r.saturated_commands, r.rejected_commands),
        ),
    ];
    if let Some(w) = &r.world_exit {
        rows.push(("world exit", escape(w)));
    }
    let mut out = String::from("<dl class=\"facts\">");
    for (k, v) in rows {
        let _ = write!(out, "<div><dt>{k}</dt><dd>{v}</dd></div>");
    }
    out.push_str("</dl>\n");
    out
}

/// The bound with the report's own statement of what it does and does not say.
pub fn bound(r: &Report) -> String {
    let Some(report) = &r.bound else {
        return format!(
            "<section id=\"bound\"><h2>Bound</h2><p class=\"statement\">{}</p></section>\n",
            escape(crate::run::report::NO_BOUND)
        );
    };
    let b = &report.bound;
    let holds = if b.holds { "holds" } else { "does not hold" };
    format!(
        "<section id=\"bound\"><h2>Bound {eq}</h2><p class=\"numbers\">{m} = {mv} at β = {beta}; \
         required gain {req}, configured {cfg}: {holds} (margin {margin}×)</p>\
         <p class=\"statement\">{statement}</p></section>\n",
        eq = escape(b.equation),
        m = escape(b.m_name),
        mv = num(b.m.value),
        beta = num(b.m.argmax),
        req = num(b.required),
        cfg = num(b.configured),
        margin = num(report.margin),
        statement = escape(&report.statement),
    )
}

/// One row per robot: id, final position, target, misses, absent ticks, restarts, exit.
pub fn robots(r: &Report) -> String {
    // A long table scrolls within the page (its header stays); a short one is shown whole.
    let tall = if r.agents.len() > 32 { " tall" } else { "" };
    let mut out = format!(
        "<section id=\"robot-table\"><h2>Robots</h2><div class=\"scroll{tall}\"><table>\
         <thead><tr><th>id</th><th>final position</th><th>target</th><th>deadline misses</th>\
         <th>absent ticks</th><th>restarts</th><th>exit</th></tr></thead><tbody>\n",
    );
    let pair = |p: [f64; 2]| format!("({:.4}, {:.4})", p[0], p[1]);
    for a in &r.agents {
        let _ = writeln!(
            out,
            "<tr data-robot=\"{id}\"><td>{id}</td><td>{pos}</td><td>{target}</td><td>{m}</td>\
             <td>{abs}</td><td>{rs}</td><td>{exit}</td></tr>",
            id = a.id,
            pos = pair(a.final_position),
            target = a.target.map_or_else(|| "—".to_string(), pair),
            m = a.deadline_misses,
            abs = a.absent_ticks,
            rs = a.restarts,
            exit = a.exit.as_deref().map_or_else(|| "—".to_string(), escape),
        );
    }
    out.push_str("</tbody></table></div></section>\n");
    out
}

/// One event on the timeline.
struct Event {
    tick: u64,
    kind: &'static str,
    text: String,
}

/// The run's faults (injected, recovered) and restarts (detected, recovered), in tick order.
fn events(r: &Report) -> Vec<Event> {
    let mut events = Vec::new();
    for f in &r.faults {
        if let Some(tick) = f.injected_at_tick {
            let text = format!(
                "fault {} injected (robot {}): {}",
                f.fault, f.robot, f.result
            );
            events.push(Event {
                tick,
                kind: "fault",
                text,
            });
        }
    }
    for s in &r.restarts {
        let text = format!(
            "robot {} down ({}), detected by {}; restart {}",
            s.robot, s.cause, s.detected_by, s.restart_number
        );
        events.push(Event {
            tick: s.detected_at_tick,
            kind: "down",
            text,
        });
        if let Some(tick) = s.recovered_at_tick {
            let text = format!("robot {} back: its command applied again", s.robot);
            events.push(Event {
                tick,
                kind: "back",
                text,
            });
        }
    }
    events.sort_by_key(|e| e.tick);
    events
}

/// The faults and restarts on a strip over the ticks, under the time slider: each marker
/// carries its tick (`data-tick`, a click moves the slider there).
pub fn timeline(r: &Report) -> String {
    let events = events(r);
    let last = r.ticks.saturating_sub(1).max(1) as f64;
    let x = |tick: u64| 10.0 + 980.0 * (tick as f64 / last).min(1.0);
    let mut out = String::from(
        "<div id=\"timeline\" aria-label=\"faults and restarts over the ticks\">\
         <svg class=\"strip\" viewBox=\"0 0 1000 44\" preserveAspectRatio=\"none\" role=\"img\">\
         <line class=\"axis\" x1=\"10\" y1=\"22\" x2=\"990\" y2=\"22\"/>",
    );
    for e in &events {
        let _ = write!(
            out,
            "<g class=\"event {k}\" data-tick=\"{t}\"><title>tick {t}: {text}</title>\
             <rect x=\"{x:.1}\" y=\"8\" width=\"6\" height=\"28\"/></g>",
            k = e.kind,
            t = e.tick,
            x = x(e.tick) - 3.0,
            text = escape(&e.text),
        );
    }
    let _ = write!(
        out,
        "<line id=\"timeline-cursor\" x1=\"{x:.1}\" y1=\"2\" x2=\"{x:.1}\" y2=\"42\"/></svg>\
         <div class=\"strip-labels\"><span>tick 0</span><span>faults and restarts</span>\
         <span>tick {end}</span></div></div>",
        x = x(r.ticks.saturating_sub(1)),
        end = r.ticks.saturating_sub(1)
    );
    out
}

/// The same events as [`timeline`]'s as a list, each a link to its tick.
pub fn event_list(r: &Report) -> String {
    let events = events(r);
    let mut out = String::from("<section id=\"events\"><h2>Faults and restarts</h2>");
    if events.is_empty() {
        out.push_str("<p class=\"none\">No faults or restarts in this run.</p>");
    } else {
        out.push_str(
            "<p class=\"none\">Injection and detection ticks are the newest state the \
             supervisor had read at that moment (it may read behind the world); a recovery \
             tick is the first state with the new agent's command applied. Click one to see \
             the swarm then.</p><ul class=\"events\">",
        );
        for e in &events {
            let _ = write!(
                out,
                "<li class=\"{k}\" data-tick=\"{t}\"><span class=\"when\">tick {t} \
                 (t = {time} s)</span> {text}</li>",
                k = e.kind,
                t = e.tick,
                time = num(e.tick as f64 * r.dt),
                text = escape(&e.text),
            );
        }
        out.push_str("</ul>");
    }
    out.push_str("</section>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_leaves_no_markup() {
        let e = escape(r#"<script>alert("x") & 'y'</script>"#);
        assert_eq!(
            e,
            "&lt;script&gt;alert(&quot;x&quot;) &amp; &apos;y&apos;&lt;/script&gt;"
        );
    }

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1.0), "1.000");
        assert_eq!(num(0.0328), "0.03280");
        assert_eq!(num(12345.6), "12346");
        assert_eq!(num(2.5e-7), "2.500e-7");
    }
}
