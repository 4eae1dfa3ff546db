//! The positions `report.html` embeds: every robot at a subset of the ticks (the frames),
//! exact `f64` values, base64-encoded little-endian, with the scene the page draws them in.

use serde::Serialize;

use crate::plot::style::PALETTE;
use crate::plot::trajectory::DrawnObstacle;

/// At most this many frames per robot.
pub const MAX_FRAMES: usize = 2000;
/// At most this many positions (robots × frames) in one page: 600,000 positions are 9.6 MB
/// of `f64` pairs, 12.8 MB in base64, so a 1,024-robot page stays under 20 MB with 585 frames.
pub const POSITION_BUDGET: usize = 600_000;

/// What the page draws, in the plane's coordinates (y up).
pub struct Scene<'a> {
    /// One path per robot, a position per tick in tick order.
    pub paths: &'a [Vec<[f64; 2]>],
    /// Robot ids, in the order of `paths`.
    pub ids: &'a [u32],
    /// Obstacles with their sensing band.
    pub obstacles: &'a [DrawnObstacle],
    /// The navigation goal, if any.
    pub goal: Option<[f64; 2]>,
    /// Formation targets, in the order of `paths` (empty for navigation).
    pub targets: &'a [[f64; 2]],
    /// Robot body radius (0 for point robots).
    pub robot_radius: f64,
    /// Radius at which two robots' centres sense each other (the discs the page draws).
    pub sensing: f64,
    /// The communication graph's edges, as indices into `paths` (empty: none drawn).
    pub edges: &'a [[usize; 2]],
    /// Euler step, for the page's time readout.
    pub dt: f64,
}

/// The ticks drawn for a run of `ticks` ticks and `robots` robots: all of them when they fit
/// the frame cap (`min(MAX_FRAMES, POSITION_BUDGET / robots)`, at least 2), otherwise that
/// many evenly spaced ticks, always including the first and the last.
pub fn frame_ticks(ticks: usize, robots: usize) -> Vec<usize> {
    let cap = MAX_FRAMES.min(POSITION_BUDGET / robots.max(1)).max(2);
    if ticks <= cap {
        return (0..ticks).collect();
    }
    let (span, steps) = (ticks - 1, cap - 1);
    // Rounded k·span/steps; strictly increasing because span > steps.
    (0..cap).map(|k| (k * span + steps / 2) / steps).collect()
}

/// The JSON the page's script reads (`<script type="application/json" id="swarm-data">`).
#[derive(Serialize)]
struct Data<'a> {
    ticks: usize,
    dt: f64,
    frames: Vec<usize>,
    ids: &'a [u32],
    palette: Vec<String>,
    radius: f64,
    sensing: f64,
    edges: &'a [[usize; 2]],
    /// `[x, y, radius, band radius]` per obstacle.
    obstacles: Vec<[f64; 4]>,
    goal: Option<[f64; 2]>,
    targets: &'a [[f64; 2]],
    /// Frame-major: frame f, robot i at `2·(f·n + i)`; base64 of little-endian `f64`.
    positions: String,
}

/// The page's data as JSON, safe inside a `<script>` element (every `<`, `>` and `&` is
/// written as a `\u` escape, which JSON reads back as the same character).
pub fn data_json(scene: &Scene) -> String {
    let n = scene.paths.len();
    let ticks = scene.paths.iter().map(Vec::len).min().unwrap_or(0);
    let frames = frame_ticks(ticks, n);
    let mut bytes = Vec::with_capacity(frames.len() * n * 16);
    for &t in &frames {
        for path in scene.paths {
            for c in path[t] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    let data = Data {
        ticks,
        dt: scene.dt,
        frames,
        ids: scene.ids,
        palette: PALETTE
            .iter()
            .map(|c| format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2))
            .collect(),
        radius: scene.robot_radius,
        sensing: scene.sensing,
        edges: scene.edges,
        obstacles: scene
            .obstacles
            .iter()
            .map(|o| [o.center[0], o.center[1], o.radius, o.band_radius])
            .collect(),
        goal: scene.goal,
        targets: scene.targets,
        positions: base64(&bytes),
    };
    let json = serde_json::to_string(&data).expect("plain data serializes");
    json.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// Standard base64 with padding (RFC 4648), what the page's `atob` reads.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_keep_every_tick_when_they_fit_and_both_ends_always() {
        assert_eq!(frame_ticks(5, 4), vec![0, 1, 2, 3, 4]);
        assert_eq!(frame_ticks(0, 4), Vec::<usize>::new());
        for (ticks, robots) in [(30_000, 16), (2001, 1), (100_000, 1024), (600, 1024)] {
            let f = frame_ticks(ticks, robots);
            let cap = MAX_FRAMES.min(POSITION_BUDGET / robots);
            assert_eq!(f.len(), ticks.min(cap), "{ticks} ticks, {robots} robots");
            assert_eq!((f[0], *f.last().unwrap()), (0, ticks - 1));
            assert!(f.windows(2).all(|w| w[0] < w[1]));
        }
    }

    #[test]
    fn base64_matches_rfc_4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn data_cannot_close_its_script_element() {
        let paths = vec![vec![[0.0, 1.0], [2.0, 3.0]]];
        let scene = Scene {
            paths: &paths,
            ids: &[7],
            obstacles: &[],
            goal: None,
            targets: &[],
            robot_radius: 0.1,
            sensing: 0.2,
            edges: &[],
            dt: 0.01,
        };
        let json = data_json(&scene);
        assert!(!json.contains('<') && !json.contains('>') && !json.contains('&'));
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["frames"], serde_json::json!([0, 1]));
        assert_eq!(v["ticks"], 2);
    }
}
