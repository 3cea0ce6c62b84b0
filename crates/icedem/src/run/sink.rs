//! What the driver hands its outputs: one [`Row`] of means per output interval, and the
//! [`Sink`] interface every output of a run implements.

use super::summary::Summary;
use super::RunError;
use crate::model::backend::Backend;
use crate::model::state::BondBreak;
use glam::DVec3;

/// One output row: the means over the steps since the previous row.
#[derive(Debug)]
pub struct Row<'a> {
    /// Simulated time at the end of the interval [s].
    pub time: f64,
    /// Mean ice force on the structure [N].
    pub force: DVec3,
    /// Mean moment of the ice force about the structure reference point [N·m].
    pub moment: DVec3,
    /// Mean force on each panel [N] (empty without panels).
    pub panel_forces: &'a [DVec3],
    /// Mean force on each part of the structure [N] (they add up to `force`).
    pub part_forces: &'a [DVec3],
    /// Bond failures since the previous row, in the order they happened.
    pub breaks: &'a [BondBreak],
    /// Mean ice force carried by contacts held at the crushing limit [N].
    pub crushing_force: DVec3,
    /// Mean number of contacts held at the crushing limit [-].
    pub crushing_contacts: f64,
}

/// An output of a run. Sinks know nothing of each other; the driver calls them in order.
pub trait Sink: Send {
    /// A stable name: it keys the sink's state in a checkpoint.
    fn name(&self) -> &'static str;
    /// At every output row. A streamed file is flushed here, so it is complete up to its
    /// last line whenever the run stops.
    fn row(&mut self, b: &dyn Backend, row: &Row) -> Result<(), RunError>;
    /// At every animation frame, and once at the start of a fresh run.
    fn frame(&mut self, _b: &dyn Backend) -> Result<(), RunError> {
        Ok(())
    }
    /// Syncs the sink's files and returns its state for a checkpoint.
    fn save(&mut self) -> Result<Vec<u8>, RunError>;
    /// Puts the sink's figures into the summary (finished, stopped or failed run).
    fn report(&self, _b: &dyn Backend, _summary: &mut Summary) {}
    /// Finishes the run's files (they take their final names).
    fn finish(self: Box<Self>, b: &dyn Backend) -> Result<(), RunError>;
}
