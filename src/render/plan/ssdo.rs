//! SSDO mode's frame (equations 2-4): the builder that reads the [`SsdoPolicy`] and
//! adds the passes in order, each call taking the handles the one before returned. A
//! pass of this mode is one line here, at the place its inputs exist; the line marked
//! "Between DO and the blur" is where `GraphOptions::after_do` adds one from outside.

use super::parts::{sample_directions, shadows, sky_cameras};
use super::policy::{DirectUse, DoPolicy, DoUpsample, FramePolicy, SsdoPolicy};
use super::{DoStage, GraphOptions};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle};
use crate::render::names::ImageName;
use crate::render::passes::accumulate::{self, AccumulateInputs, DirectTerm, Lit};
use crate::render::passes::blur::{self, Reach};
use crate::render::passes::bounce::{self, Sender};
use crate::render::passes::gbuffer::Gbuffer;
use crate::render::passes::lighting::{self, Lighting, LightingVariant};
use crate::render::passes::ssdo::{self, SsdoConfig, SsdoImages};
use crate::render::passes::{
    backface, depth_pyramid, gtao, sample_pattern, sky_cameras as sky_pass, ssao, temporal, upsample, wide_view,
};
use crate::settings::{BounceSource, Settings};

/// Adds SSDO mode's passes after the G-buffer; returns the frame's radiance.
pub(super) fn build(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    policy: &FramePolicy,
    p: &SsdoPolicy,
    options: &GraphOptions,
) -> Result<ImageHandle> {
    g.leave_out(ssao::NAME, "mode=ssdo");
    g.leave_out(gtao::NAME, "mode=ssdo");
    let backface = match p.backface {
        Ok(proxy) => Some(backface::add(g, gb, proxy)),
        Err(reason) => {
            g.leave_out(backface::NAME, reason);
            None
        }
    };
    // Shadows come before DO: each light's shadow factor scales that light's own term
    // inside L_dir and L_specular (equation 4 per light), and the bounce then sends
    // shadowed light only.
    let shadow = shadows(g, gb, settings, policy, backface);
    let light = match p.lighting {
        Ok(use_) => Some(lighting::add(g, gb, LightingVariant::Full { shadow, pbr: use_.pbr })),
        Err(reason) => {
            g.leave_out(lighting::NAME, reason);
            None
        }
    };
    let (direct, indirect) = match &p.directional {
        Some(d) => directional(g, gb, settings, policy, d, backface, shadow, light, options)?,
        None => {
            let reason = "directional_occlusion=off and bounce=off";
            for name in [
                sky_pass::NAME,
                sample_pattern::NAME,
                depth_pyramid::NAME,
                wide_view::NAME,
                ssdo::NAME,
                blur::DO,
                upsample::FIRST,
                temporal::NAME,
                temporal::HISTORY_COPY,
                bounce::NAME,
                blur::BOUNCE,
                upsample::BOUNCE,
            ] {
                g.leave_out(name, reason);
            }
            (DirectTerm::Unoccluded, None)
        }
    };
    // The ablation shades the sky's diffuse term apart, which only the accumulate pass's
    // own shading does in SSDO mode.
    let lit = match direct {
        DirectTerm::Scalar(_) => Lit::Here { shadow },
        _ => light.map_or(Lit::Here { shadow }, Lit::Read),
    };
    Ok(accumulate::add(g, AccumulateInputs::Ssdo { direct, indirect, lit }, gb))
}

/// DO and what runs with it (the bounce, the upsample, the temporal pass, the blurs);
/// returns the direct term and L_ind.
#[allow(clippy::too_many_arguments)]
fn directional(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    policy: &FramePolicy,
    d: &DoPolicy,
    backface: Option<ImageHandle>,
    shadow: Option<ImageHandle>,
    light: Option<Lighting>,
    options: &GraphOptions,
) -> Result<(DirectTerm, Option<ImageHandle>)> {
    let half = policy.half_resolution;
    let sky = sky_cameras(g, policy);
    let wide = d.wide_view.is_ok();
    let pyramid = depth_pyramid::add(g, gb, backface, d.pyramid_levels, half, wide);
    match d.wide_view {
        Ok(()) => wide_view::add(g, pyramid),
        Err(reason) => g.leave_out(wide_view::NAME, reason),
    }
    // Everything so far depends on the scene, the view and the settings alone; DO on,
    // with accumulation, the frame's shift of the pattern.
    g.view_invariant_so_far();
    // With accumulation every frame uploads its own pattern (a pass, after the
    // view-invariant ones); without, the report's fixed one.
    let samples = if d.temporal {
        sample_pattern::add(g, settings)
    } else {
        g.leave_out(sample_pattern::NAME, "accumulate=1: the fixed pattern is uploaded once");
        sample_directions(g, settings)
    };
    let history = d.temporal.then(|| temporal::history(g, d.half_history));
    let config = SsdoConfig {
        pyramid,
        shadow,
        sky,
        occluder_mask: d.bounce.is_some(),
        ldir: d.ldir,
        half_resolution: half,
        ldir_levels: d.ldir_levels,
        resting_blend: history.filter(|_| d.resting_blend_in_do),
    };
    let SsdoImages { do_ratio, ldir, occluder_mask } = ssdo::add(g, gb, samples, config);
    let bounce_from = |g: &mut FrameGraph, sender: Sender| {
        let mask = occluder_mask.expect("the DO pass writes the mask when the bounce runs");
        bounce::add(g, gb, sender, mask, samples, pyramid, sky)
    };
    // The bounce first where its senders are raw L_dir: the temporal pass and one blur
    // then take the ratio and L_ind together.
    let raw_sender = d.bounce == Some(BounceSource::Raw);
    let mut lind =
        raw_sender.then(|| bounce_from(g, Sender::Raw(ldir.expect("the DO pass writes L_dir for the bounce"))));
    let mut ratio = do_ratio;
    match d.upsample {
        // Only a blurred-sender bounce needs it, so L_ind is not made yet.
        DoUpsample::First => ratio = upsample::add(g, upsample::FIRST, &[ratio], &[ImageName::DO_RATIO], gb.normal)[0],
        DoUpsample::InAccumulate => g.leave_out(upsample::FIRST, "the accumulate pass upsamples the blurred images"),
        DoUpsample::None => g.leave_out(upsample::FIRST, "half_resolution=off"),
    }
    // Temporal accumulation of what DO (and a raw-sender bounce) wrote this frame.
    let mut guide = None;
    match history {
        Some(history) => {
            // Blended at rest by the DO pass where it writes the ratio alone.
            let acc = temporal::add(g, gb, history, ratio, lind, d.resting_blend_in_do);
            (ratio, lind, guide) = (acc.ratio, acc.lind, Some(acc.moments));
        }
        None => {
            g.leave_out(temporal::NAME, "accumulate=1");
            g.leave_out(temporal::HISTORY_COPY, "accumulate=1");
        }
    }
    // Between DO and the blur.
    if let Some(after_do) = &options.after_do {
        ratio = after_do(g, &DoStage { gbuffer: *gb, do_ratio: ratio, lind })?;
    }
    // The blurs' outputs: full-sized, or half-sized for the accumulate pass to upsample.
    let (ratio_blurred, lind_blurred) = if d.upsample == DoUpsample::InAccumulate {
        (ImageName::DO_RATIO_BLURRED_HALF, ImageName::LIND_BLURRED_HALF)
    } else {
        (ImageName::DO_RATIO_BLURRED, ImageName::LIND_BLURRED)
    };
    // The ratio blurred on its own (a blurred-sender bounce reads it, so it runs first),
    // or with L_ind below.
    let unblurred_ratio = ratio;
    if !d.blur {
        g.leave_out(blur::DO, "blur=off");
    } else if !raw_sender {
        ratio = blur::add(g, blur::DO, &[ratio], &[ratio_blurred], gb.normal, guide, Reach::Pattern)[0];
    }
    if d.bounce == Some(BounceSource::Blurred) {
        // A blurred sender is its blurred ratio times its diffuse term.
        let diffuse = light.and_then(|l| l.ldiffuse).expect("a blurred-sender bounce keeps the lighting pass");
        let l = bounce_from(g, Sender::Blurred { ratio, diffuse });
        lind =
            Some(if half { upsample::add(g, upsample::BOUNCE, &[l], &[ImageName::LIND_RAW], gb.normal)[0] } else { l });
    }
    if !(half && d.bounce == Some(BounceSource::Blurred)) {
        g.leave_out(upsample::BOUNCE, "no half-sized bounce with blurred senders");
    }
    let indirect = match lind {
        Some(l) if d.blur && raw_sender => {
            let both = blur::add(
                g,
                blur::DO_BOUNCE,
                &[unblurred_ratio, l],
                &[ratio_blurred, lind_blurred],
                gb.normal,
                guide,
                Reach::Pattern,
            );
            ratio = both[0];
            Some(both[1])
        }
        Some(l) if d.blur => {
            Some(blur::add(g, blur::BOUNCE, &[l], &[ImageName::LIND_BLURRED], gb.normal, None, Reach::Pattern)[0])
        }
        Some(l) => {
            g.leave_out(blur::BOUNCE, "blur=off");
            Some(l)
        }
        None => {
            g.leave_out(bounce::NAME, "bounce=off");
            g.leave_out(blur::BOUNCE, "bounce=off");
            None
        }
    };
    // Key 4: the DO ratio times the diffuse term, or the diffuse term alone.
    let direct = match d.direct {
        DirectUse::Occluded => DirectTerm::Occluded(ratio),
        DirectUse::Scalar => DirectTerm::Scalar(ratio),
        DirectUse::Unoccluded => DirectTerm::Unoccluded,
    };
    Ok((direct, indirect))
}
