//! The parts of the frame that several modes share (sample directions, the sky
//! cameras, the AO kernel, the blurs and their upsampling, the shadows), for
//! [`super::build_graph`].

use ash::vk;

use super::policy::{FramePolicy, SHADED_IN_ACCUMULATE};
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::names::{ImageName, PassName};
use crate::render::passes::accumulate::Lit;
use crate::render::passes::blur::Reach;
use crate::render::passes::gbuffer::Gbuffer;
use crate::render::passes::lighting::{self, LightingVariant};
use crate::render::passes::{blur, shadow, shadow_map, sky_cameras, ssao, upsample};
use crate::render::samples::{SamplePattern, Spread};
use crate::settings::Settings;

/// The sample directions of `settings`, the same every frame: M×M×N texels, independent
/// of the window, the report's independent pattern (SSAO, AO, and DO without
/// accumulation; under accumulation the `sample_pattern` pass uploads each frame's).
pub(super) fn sample_directions(graph: &mut FrameGraph, settings: &Settings) -> ImageHandle {
    let (phi, theta, tile, seed) = (settings.samples.phi, settings.samples.theta, settings.tile, settings.seed);
    let pattern = SamplePattern::generate(phi, theta, tile, seed, Spread::Independent);
    let info = ImageInfo::fixed_array(vk::Format::R16G16B16A16_SFLOAT, pattern.tile, pattern.tile, pattern.count());
    let bytes = bytemuck::cast_slice(&pattern.as_half()).to_vec();
    graph.upload(ImageName::SAMPLE_DIRECTIONS, info, bytes)
}

/// The sky cameras of world-space sky visibility, or None (and the pass left out with
/// the policy's reason).
pub(super) fn sky_cameras(g: &mut FrameGraph, policy: &FramePolicy) -> Option<ImageHandle> {
    match policy.sky_cameras {
        Ok((side, size)) => Some(sky_cameras::add(g, side, size)),
        Err(reason) => {
            g.leave_out(sky_cameras::NAME, reason);
            None
        }
    }
}

/// The SSAO kernel's occlusion (equation 1's), blurred unless the blur is off (SSAO and
/// AO modes), with what the sky cameras hide of the sky where given (AO mode).
pub(super) fn ambient_occlusion(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    policy: &FramePolicy,
    sky: Option<ImageHandle>,
) -> ImageHandle {
    // Nothing accumulates SSAO (the temporal pass runs in SSDO mode alone).
    let samples = sample_directions(g, settings);
    let raw = ssao::add(g, gb, samples, sky, policy.half_resolution);
    let names = [ImageName::SSAO_BLURRED, ImageName::SSAO_BLURRED_HALF];
    // Half-sized, the accumulate pass upsamples it.
    blurred(g, gb, settings, Reach::Pattern, (blur::SSAO, upsample::SSAO), raw, names, Upsample::InAccumulate)
}

/// The lighting of the AO and GTAO modes, whose occlusion scales the sky's diffuse light
/// alone: as in SSDO mode, without a history to keep it at rest, the accumulate pass
/// shades unless the lighting pass's images are shown.
pub(super) fn sky_apart(g: &mut FrameGraph, gb: &Gbuffer, policy: &FramePolicy, shadow: Option<ImageHandle>) -> Lit {
    if policy.lighting_shown {
        Lit::Read(lighting::add(g, gb, LightingVariant::SkyApart { shadow }))
    } else {
        g.leave_out(lighting::NAME, SHADED_IN_ACCUMULATE);
        Lit::Here { shadow }
    }
}

/// Which pass brings a half-sized image to full size as it reads it (no upsample pass of
/// its own: pass `upsample_{name}` is left out).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Upsample {
    /// The accumulate pass, its only reader.
    InAccumulate,
    /// The lighting pass, its only full-sized reader (an upsample pass of the shadow
    /// factors cost 45-52 ms at 1280x720; the lighting pass grew by less: docs/design/algorithm.md).
    InLighting,
}

/// The blur of `raw` (the pass family `blur_pass`, its half-width from `reach`'s setting;
/// left out with the blur off or a half-width of 0), at its own size; where it is
/// half-sized, its reader `upsample` upsamples it (named `upsample_pass` where the frame
/// says so). `names`: the full-sized blurred image, the half-sized blurred one. Returns
/// the blurred image at `raw`'s size.
#[allow(clippy::too_many_arguments)]
pub(super) fn blurred(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    reach: Reach,
    (blur_pass, upsample_pass): (PassName, PassName),
    raw: ImageHandle,
    [blurred_name, blurred_half_name]: [ImageName; 2],
    upsample: Upsample,
) -> ImageHandle {
    // Half-sized where its producer was told so (`FramePolicy::half_resolution`).
    let half = g.image(raw).info.size == ImageSize::HalfScreen;
    let blurred = if !settings.blur {
        g.leave_out(blur_pass, "blur=off");
        raw
    } else if reach == Reach::Shadow && settings.shadow_blur_radius == 0 {
        g.leave_out(blur_pass, "shadow_blur_radius=0");
        raw
    } else {
        let dest = if half { blurred_half_name } else { blurred_name };
        blur::add(g, blur_pass, &[raw], &[dest], gb.normal, None, reach)[0]
    };
    let reason = match upsample {
        _ if !half => "half_resolution=off",
        Upsample::InAccumulate => "the accumulate pass upsamples it",
        Upsample::InLighting => "the lighting pass upsamples it",
    };
    g.leave_out(upsample_pass, reason);
    blurred
}

/// The shadow maps, the per-light shadow result and its blur (at half resolution on the
/// half-sized texels, which the lighting pass upsamples); returns the shadow factors, or
/// None (and the passes left out) without a shadow-casting light.
pub(super) fn shadows(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    policy: &FramePolicy,
    backface: Option<ImageHandle>,
) -> Option<ImageHandle> {
    let lights = match policy.shadowed_lights {
        Ok(lights) => lights,
        Err(reason) => {
            for name in [shadow_map::NAME, shadow::NAME, blur::SHADOW, upsample::SHADOW] {
                g.leave_out(name, reason);
            }
            return None;
        }
    };
    let map = shadow_map::add(g, settings.shadow_map_size, lights as u32, settings.shadow_cache);
    let raw = shadow::add(g, gb, backface, map, policy.half_resolution);
    let names = [ImageName::SHADOW_BLURRED, ImageName::SHADOW_BLURRED_HALF];
    // DO reads them at its own size; the lighting pass upsamples them at half resolution.
    Some(blurred(g, gb, settings, Reach::Shadow, (blur::SHADOW, upsample::SHADOW), raw, names, Upsample::InLighting))
}
