//! Runs a frame's passes in order: before each, one batched barrier derived from the
//! accesses the pass declared and the state of each image; around each, a debug label
//! and (optionally) a timestamp pair.

use ash::vk;

use super::passes::{Pass, PassIo, RecordCtx};
use super::targets::{Target, Targets};
use crate::vk::resources::is_depth_format;
use crate::vk::sync::{image_barrier, Access};
use crate::vk::Timestamps;

/// The timestamp indices of one recorded pass.
#[derive(Clone, Debug)]
pub struct PassStamps {
    pub name: String,
    pub start: Option<u32>,
    pub end: Option<u32>,
}

/// What one recorded frame will report once its fence signals.
#[derive(Clone, Debug, Default)]
pub struct FrameStamps {
    pub frame_start: Option<u32>,
    pub frame_end: Option<u32>,
    pub passes: Vec<PassStamps>,
}

/// The access a declared write means for `target`.
fn write_access(target: Target) -> Access {
    if is_depth_format(target.format()) {
        Access::DepthWrite
    } else {
        Access::ColorWrite
    }
}

/// Emits the barriers that bring `targets` to the accesses of `io`: sampled reads, and
/// writes that overwrite the whole image (every pass clears or covers its outputs).
pub fn transition(device: &crate::vk::Device, cmd: vk::CommandBuffer, targets: &mut Targets, io: &PassIo) {
    let mut barriers = Vec::new();
    let accesses =
        io.reads.iter().map(|t| (*t, Access::FragmentSampled)).chain(io.writes.iter().map(|t| (*t, write_access(*t))));
    for (target, access) in accesses {
        let Some(entry) = targets.entry_mut(target) else { continue };
        if let Some(t) = entry.state.transition(access, access.writes()) {
            barriers.push(image_barrier(entry.image.raw, entry.image.full_range(), &t));
        }
    }
    if !barriers.is_empty() {
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&barriers));
    }
}

/// Brings one target to `access` outside the pass list (read-backs, the viewer's copy
/// to the swapchain).
pub fn transition_one(
    device: &crate::vk::Device,
    cmd: vk::CommandBuffer,
    targets: &mut Targets,
    target: Target,
    access: Access,
) {
    let Some(entry) = targets.entry_mut(target) else { return };
    if let Some(t) = entry.state.transition(access, access.writes()) {
        let barriers = [image_barrier(entry.image.raw, entry.image.full_range(), &t)];
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&barriers));
    }
}

/// Records `passes` (with their declared `ios`) into `ctx.cmd`.
pub fn record_frame(
    ctx: &RecordCtx<'_>,
    targets: &mut Targets,
    passes: &[(String, PassIo, Box<dyn Pass>)],
    timestamps: &mut Timestamps,
    per_pass: bool,
) -> FrameStamps {
    let mut stamps = FrameStamps::default();
    timestamps.reset(ctx.cmd);
    stamps.frame_start = timestamps.write(ctx.cmd, vk::PipelineStageFlags2::TOP_OF_PIPE);
    for (name, io, pass) in passes {
        transition(ctx.device, ctx.cmd, targets, io);
        ctx.device.begin_label(ctx.cmd, name);
        let start = if per_pass { timestamps.write(ctx.cmd, vk::PipelineStageFlags2::TOP_OF_PIPE) } else { None };
        pass.record(ctx);
        // The end stamp waits for all earlier work, so start..end is the pass's span.
        let end = if per_pass { timestamps.write(ctx.cmd, vk::PipelineStageFlags2::ALL_COMMANDS) } else { None };
        ctx.device.end_label(ctx.cmd);
        stamps.passes.push(PassStamps { name: name.clone(), start, end });
    }
    stamps.frame_end = timestamps.write(ctx.cmd, vk::PipelineStageFlags2::ALL_COMMANDS);
    stamps
}

/// Per-pass and whole-frame GPU times of one frame, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct FrameTimings {
    /// (pass name, ms), in the order the passes ran; empty without per-pass stamps.
    pub passes: Vec<(String, f64)>,
    pub frame_ms: f64,
}

impl FrameStamps {
    /// Turns timestamp values (ns, by index) into milliseconds.
    pub fn resolve(&self, ns: &[f64]) -> FrameTimings {
        let at = |i: Option<u32>| i.and_then(|i| ns.get(i as usize)).copied();
        let span = |a: Option<u32>, b: Option<u32>| match (at(a), at(b)) {
            // Timestamps never run backwards on a conformant device; max guards the
            // report against a wrapped counter rather than printing a negative time.
            (Some(a), Some(b)) => Some(((b - a) / 1e6).max(0.0)),
            _ => None,
        };
        FrameTimings {
            passes: self.passes.iter().filter_map(|p| span(p.start, p.end).map(|ms| (p.name.clone(), ms))).collect(),
            frame_ms: span(self.frame_start, self.frame_end).unwrap_or(0.0),
        }
    }
}
