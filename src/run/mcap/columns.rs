//! The column form of the recording's per-tick messages (`/swarm/state`, `/swarm/motion`):
//! `{"tick":N,"name":[v0,v1,..],..}`, one column per field and one value per robot in index
//! order. Columns keep the text small (no key per robot) and give Foxglove plain message
//! paths (`/swarm/state.x[0]` is robot 0's x).

/// Appends one column: `,"name":[v0,v1,..]`, each value written by `each`.
pub(crate) fn column<T>(
    out: &mut String,
    name: &str,
    items: &[T],
    mut each: impl FnMut(&mut String, &T),
) {
    out.push_str(",\"");
    out.push_str(name);
    out.push_str("\":[");
    for (k, item) in items.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        each(out, item);
    }
    out.push(']');
}

/// One column as read: its name and its values' texts.
pub(crate) type Column<'a> = (&'a str, Vec<&'a str>);

/// Reads a message of columns (whitespace between tokens allowed): the tick and every
/// column in the order written, each of the same length.
pub(crate) fn read(data: &[u8]) -> Result<(u64, Vec<Column<'_>>), String> {
    let text = std::str::from_utf8(data).map_err(|e| format!("not UTF-8: {e}"))?;
    let mut rest = text;
    let token = |rest: &mut &str, want: &str, at: &str| -> Result<(), String> {
        let trimmed = rest.trim_start();
        *rest = trimmed
            .strip_prefix(want)
            .ok_or_else(|| format!("expected {want} {at} (byte {})", text.len() - trimmed.len()))?;
        Ok(())
    };
    token(&mut rest, "{", "at the start")?;
    token(&mut rest, "\"tick\"", "first")?;
    token(&mut rest, ":", "after tick")?;
    let (tick_text, after) = split_number(rest);
    rest = after;
    let tick: u64 = tick_text
        .parse()
        .map_err(|_| format!("tick {tick_text:?} is not a whole number"))?;
    let mut columns: Vec<Column<'_>> = Vec::new();
    while rest.trim_start().starts_with(',') {
        token(&mut rest, ",", "between columns")?;
        token(&mut rest, "\"", "before a column's name")?;
        let end = rest
            .find('"')
            .ok_or_else(|| "a column's name has no end".to_string())?;
        let name = &rest[..end];
        rest = &rest[end + 1..];
        let at = format!("in column {name}");
        token(&mut rest, ":", &at)?;
        token(&mut rest, "[", &at)?;
        let end = rest
            .find(']')
            .ok_or_else(|| format!("column {name} has no ]"))?;
        let inside = rest[..end].trim();
        rest = &rest[end + 1..];
        let values: Vec<&str> = if inside.is_empty() {
            Vec::new()
        } else {
            inside.split(',').map(str::trim).collect()
        };
        columns.push((name, values));
    }
    if rest.trim() != "}" {
        return Err("text after the last column".into());
    }
    if let Some(((first, n), (name, c))) = columns.first().and_then(|(first, values)| {
        columns
            .iter()
            .find(|(_, c)| c.len() != values.len())
            .map(|bad| ((*first, values.len()), (bad.0, bad.1.len())))
    }) {
        return Err(format!("column {name} has {c} values, {first} has {n}"));
    }
    Ok((tick, columns))
}

/// Reads a value written by [`crate::run::mcap::scene_text::num`] (`null`: not finite, read
/// back as NaN) with the standard library's correctly rounded parser, so every `f64` reads
/// back to the bit.
pub(crate) fn real(name: &str, v: &str) -> Result<f64, String> {
    match v {
        "null" => Ok(f64::NAN),
        _ => v
            .parse::<f64>()
            .map_err(|_| format!("{name} value {v:?} is not a number")),
    }
}

/// Splits `text` (after optional whitespace) into a leading number's text and the rest.
fn split_number(text: &str) -> (&str, &str) {
    let text = text.trim_start();
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '+' | '.')))
        .unwrap_or(text.len());
    text.split_at(end)
}
