//! Sample-pattern pass (report §2.1 step 3, §2.2.2, under temporal accumulation).

use std::cell::RefCell;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::{BuildCtx, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, Use};
use crate::render::names::{ImageName, PassName};
use crate::render::samples::{SamplePattern, Spread};
use crate::settings::Settings;
use crate::vk::{upload, Buffer};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("sample_pattern");

/// Uploads this frame's sample-direction array: under temporal accumulation every frame
/// continues each stratum's lattice (`SamplePattern::generate_frame`), so that N frames
/// together take N times the directions of one, and equations 2 and 3 read the frame's
/// directions as they read a fixed pattern. The shift is the same for every pixel: made
/// here once per frame, M²·N directions, rather than by every pixel for every sample
/// (inverting, shifting and rebuilding each direction cost the DO and bounce passes
/// about a fifth of an accumulated frame on lavapipe: docs/design/algorithm.md, "Temporal accumulation").
///
/// - Writes: `sample_directions` (M×M×N, RGBA16F: λ_i·ω_i and λ_i in the tangent frame),
///   by a copy from a host-visible buffer of the frame in flight (the renderer waits for
///   that frame's fence before recording it, so the host never overwrites a copy's source
///   the GPU has yet to read).
/// - Reads: nothing.
pub struct SamplePatternPass {
    image: vk::Image,
    /// The whole array from a staging buffer.
    region: vk::BufferImageCopy,
    phi: u32,
    theta: u32,
    tile: u32,
    seed: u64,
    /// One staging buffer per frame in flight (`RecordCtx::slot`).
    staging: RefCell<Vec<Buffer>>,
}

/// Adds the pass and the array it writes every frame; returns the array.
pub fn add(graph: &mut FrameGraph, settings: &Settings) -> ImageHandle {
    let (phi, theta, tile) = (settings.samples.phi.max(1), settings.samples.theta.max(1), settings.tile.max(1));
    let info = ImageInfo::fixed_array(vk::Format::R16G16B16A16_SFLOAT, tile, tile, phi * theta);
    let image = graph.create(ImageName::SAMPLE_DIRECTIONS, info);
    let seed = settings.seed;
    graph
        .pass(NAME)
        .uses(image, Use::TransferDst)
        .build(move |ctx| Ok(Box::new(SamplePatternPass::new(ctx, image, [phi, theta, tile], seed)?)));
    image
}

impl SamplePatternPass {
    pub fn new(ctx: &BuildCtx<'_>, image: ImageHandle, [phi, theta, tile]: [u32; 3], seed: u64) -> Result<Self> {
        // Each buffer starts with frame 0's pattern, so that it always holds a whole
        // pattern (what record copies should a write there ever fail).
        let first = SamplePattern::generate_frame(phi, theta, tile, seed, Spread::Lattice, 0).as_half();
        let bytes = std::mem::size_of_val(first.as_slice()) as u64;
        let staging = (0..ctx.frames_in_flight.max(1))
            .map(|k| {
                let mut buffer = Buffer::new(
                    ctx.device,
                    &format!("sample pattern staging {k}"),
                    bytes,
                    vk::BufferUsageFlags::TRANSFER_SRC,
                    MemoryLocation::CpuToGpu,
                )?;
                buffer.write(0, &first)?;
                Ok(buffer)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(SamplePatternPass {
            image: ctx.image(image).raw,
            region: upload::level_region(ctx.image(image), 0, 0),
            phi,
            theta,
            tile,
            seed,
            staging: RefCell::new(staging),
        })
    }
}

impl Pass for SamplePatternPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        let pattern = SamplePattern::generate_frame(
            self.phi,
            self.theta,
            self.tile,
            self.seed,
            Spread::Lattice,
            ctx.pattern_frame,
        );
        let mut staging = self.staging.borrow_mut();
        let slots = staging.len();
        let buffer = &mut staging[ctx.slot % slots];
        // The buffer was made, and written, for this pattern's size (new): the write
        // cannot fail. Were it to, the buffer still holds an earlier frame's whole
        // pattern, which is copied instead.
        if let Err(e) = buffer.write(0, &pattern.as_half()) {
            log::error!("sample pattern of frame {}: {e}", ctx.pattern_frame);
        }
        ctx.rec.copy_buffer_to_image(buffer, self.image, &[self.region]);
    }
}
