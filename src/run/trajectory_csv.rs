//! `trajectory.csv`: every robot's state at every tick, streamed as the run goes, with the
//! motion columns of its dynamics.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::config::model::world::Dynamics;
use crate::config::model::Scenario;
use crate::run::float_text::push_f64;
use crate::run::report::WriteError;
use crate::wire::messages::RobotState;

/// The motion columns a robot's row fills, by its dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Filled {
    /// A single integrator: none.
    None,
    /// A unicycle: `heading,v,omega`.
    Unicycle,
    /// A double integrator: `ax,ay`.
    Acceleration,
}

/// Streams `trajectory.csv`: `tick,time,id,x,y,vx,vy`, floats in shortest round-trip form so
/// that equal runs give byte-identical files and the file can be read back exactly. Where
/// some robot is a unicycle the rows go on with `heading,v,omega`, where some robot is a
/// double integrator with `ax,ay` (both, in that order, for a swarm of both): the motion
/// entries of the state samples. A robot without such a state (a single integrator among
/// unicycles, a unicycle among double integrators) leaves those columns empty, as does a
/// replay of a recording without motion entries.
pub(crate) struct TrajectoryWriter {
    out: BufWriter<File>,
    dt: f64,
    /// Whether the rows have `heading,v,omega`.
    turn_columns: bool,
    /// Whether the rows have `ax,ay`.
    accel_columns: bool,
    /// Which of them each robot fills, in robot order.
    filled: Vec<Filled>,
    path: PathBuf,
    /// One tick's rows, built before they are written.
    rows: Vec<u8>,
    /// The start every row of the tick shares (tick and time).
    prefix: Vec<u8>,
}

impl TrajectoryWriter {
    /// Creates the file and writes the header line.
    pub(crate) fn create(path: &Path, scn: &Scenario) -> Result<Self, WriteError> {
        let mut out = BufWriter::new(File::create(path).map_err(WriteError::at(path))?);
        let (turn_columns, accel_columns) = (scn.has_unicycles(), scn.has_double_integrators());
        let mut header = String::from("tick,time,id,x,y,vx,vy");
        if turn_columns {
            header.push_str(",heading,v,omega");
        }
        if accel_columns {
            header.push_str(",ax,ay");
        }
        writeln!(out, "{header}").map_err(WriteError::at(path))?;
        Ok(Self {
            out,
            dt: scn.dt,
            turn_columns,
            accel_columns,
            filled: scn
                .robots
                .iter()
                .map(|r| match r.dynamics {
                    Dynamics::SingleIntegrator => Filled::None,
                    Dynamics::Unicycle { .. } => Filled::Unicycle,
                    Dynamics::DoubleIntegrator { .. } => Filled::Acceleration,
                })
                .collect(),
            path: path.to_path_buf(),
            rows: Vec::new(),
            prefix: Vec::new(),
        })
    }

    /// Appends one tick's rows: `{tick},{time:?},{id},{x:?},{y:?},{vx:?},{vy:?}`, the floats
    /// through [`crate::run::float_text`] (the same bytes as `{:?}`, without its cost), then
    /// each robot's motion entry's columns (none in a single-integrator run, whose `motion`
    /// is empty).
    pub(crate) fn write_tick(
        &mut self,
        tick: u64,
        robots: &[RobotState],
        motion: &[RobotState],
    ) -> Result<(), WriteError> {
        // `{tick},{time:?},` is the same on every row of the tick: written once.
        self.prefix.clear();
        self.prefix
            .extend_from_slice(itoa::Buffer::new().format(tick).as_bytes());
        self.prefix.push(b',');
        push_f64(&mut self.prefix, tick as f64 * self.dt);
        self.prefix.push(b',');
        self.rows.clear();
        let mut id = itoa::Buffer::new();
        for (k, r) in robots.iter().enumerate() {
            self.rows.extend_from_slice(&self.prefix);
            self.rows.extend_from_slice(id.format(r.id).as_bytes());
            for v in [r.position[0], r.position[1], r.velocity[0], r.velocity[1]] {
                self.rows.push(b',');
                push_f64(&mut self.rows, v);
            }
            let filled = self.filled.get(k).copied().unwrap_or(Filled::None);
            let m = motion.get(k);
            if self.turn_columns {
                match m.filter(|_| filled == Filled::Unicycle) {
                    Some(m) => self.values(&[m.position[0], m.velocity[0], m.velocity[1]]),
                    None => self.rows.extend_from_slice(b",,,"),
                }
            }
            if self.accel_columns {
                match m.filter(|_| filled == Filled::Acceleration) {
                    Some(m) => self.values(&m.velocity),
                    None => self.rows.extend_from_slice(b",,"),
                }
            }
            self.rows.push(b'\n');
        }
        self.out
            .write_all(&self.rows)
            .map_err(WriteError::at(&self.path))
    }

    /// Appends `,v` for each of `values`.
    fn values(&mut self, values: &[f64]) {
        for &v in values {
            self.rows.push(b',');
            push_f64(&mut self.rows, v);
        }
    }

    /// Flushes the file.
    pub(crate) fn finish(&mut self) -> Result<(), WriteError> {
        self.out.flush().map_err(WriteError::at(&self.path))
    }
}
