//! The baselines' frames: SSAO (equation 1), AO and GTAO (the sky's diffuse light
//! occluded, the lights through the same shadow maps as SSDO), and PBR (no
//! occlusion). Each builder reads the [`FramePolicy`] and adds its passes in order.

use super::parts::{ambient_occlusion, blurred, shadows, sky_apart, sky_cameras, Upsample};
use super::policy::{FramePolicy, SHADED_IN_ACCUMULATE};
use crate::render::graph::{FrameGraph, ImageHandle};
use crate::render::names::ImageName;
use crate::render::passes::accumulate::{self, AccumulateInputs, Lit};
use crate::render::passes::blur::{self, Reach};
use crate::render::passes::gbuffer::Gbuffer;
use crate::render::passes::lighting::{self, LightingVariant};
use crate::render::passes::{
    backface, bounce, depth_pyramid, gtao, shadow, shadow_map, sky_cameras as sky_pass, ssao, ssdo, temporal, upsample,
    wide_view,
};
use crate::settings::Settings;

/// The passes of SSDO mode that no baseline runs.
const DO_PASSES: [crate::render::names::PassName; 6] =
    [depth_pyramid::NAME, wide_view::NAME, ssdo::NAME, bounce::NAME, upsample::FIRST, temporal::NAME];

/// SSAO mode (equation 1): the occlusion times L_pbr, no shadow maps.
pub(super) fn ssao_frame(g: &mut FrameGraph, gb: &Gbuffer, settings: &Settings, policy: &FramePolicy) -> ImageHandle {
    g.leave_out(backface::NAME, "mode=ssao: the SSAO occluder test uses no back-face depth");
    for name in DO_PASSES {
        g.leave_out(name, "mode=ssao: equation 1 has no shadow, DO or bounce term");
    }
    g.leave_out(gtao::NAME, "mode=ssao");
    let shadow = shadows(g, gb, settings, policy, None);
    debug_assert!(shadow.is_none(), "equation 1 has no shadows");
    let sky = sky_cameras(g, policy);
    let occlusion = ambient_occlusion(g, gb, settings, policy, sky);
    // L_pbr is needed apart only to be shown; else the accumulate pass shades.
    let lit = if policy.lighting_shown {
        Lit::Read(lighting::add(g, gb, LightingVariant::PbrOnly))
    } else {
        g.leave_out(lighting::PBR, SHADED_IN_ACCUMULATE);
        Lit::Here { shadow: None }
    };
    accumulate::add(g, AccumulateInputs::Ssao { occlusion, lit }, gb)
}

/// AO mode: the SSAO kernel's occlusion scales the sky's diffuse light alone.
pub(super) fn ao_frame(g: &mut FrameGraph, gb: &Gbuffer, settings: &Settings, policy: &FramePolicy) -> ImageHandle {
    g.leave_out(backface::NAME, "mode=ao: the SSAO occluder test uses no back-face depth");
    for name in DO_PASSES {
        g.leave_out(name, "mode=ao: ambient occlusion has no DO or bounce term");
    }
    g.leave_out(gtao::NAME, "mode=ao: the SSAO kernel occludes");
    // The same shadow maps as SSDO mode (their DO correction without depth peeling).
    let shadow = shadows(g, gb, settings, policy, None);
    let sky = sky_cameras(g, policy);
    let occlusion = ambient_occlusion(g, gb, settings, policy, sky);
    let lit = sky_apart(g, gb, policy, shadow);
    accumulate::add(g, AccumulateInputs::Ao { occlusion, lit }, gb)
}

/// GTAO mode: the sky's diffuse light at the bent normal times the visibility.
pub(super) fn gtao_frame(g: &mut FrameGraph, gb: &Gbuffer, settings: &Settings, policy: &FramePolicy) -> ImageHandle {
    g.leave_out(backface::NAME, "mode=gtao: the horizon search uses no back-face depth");
    for name in DO_PASSES.into_iter().chain([ssao::NAME]) {
        g.leave_out(name, "mode=gtao: ambient occlusion has no DO or bounce term");
    }
    let shadow = shadows(g, gb, settings, policy, None);
    let sky = sky_cameras(g, policy);
    let raw = gtao::add(g, gb, sky, settings.gtao_quality, policy.half_resolution);
    let names = [ImageName::GTAO_BLURRED, ImageName::GTAO_BLURRED_HALF];
    // Half-sized, the accumulate pass upsamples it.
    let occlusion =
        blurred(g, gb, settings, Reach::Pattern, (blur::GTAO, upsample::GTAO), raw, names, Upsample::InAccumulate);
    let lit = sky_apart(g, gb, policy, shadow);
    accumulate::add(g, AccumulateInputs::Gtao { occlusion, lit, multibounce: settings.gtao_multibounce }, gb)
}

/// PBR mode: L_pbr is the frame.
pub(super) fn pbr_frame(g: &mut FrameGraph, gb: &Gbuffer) -> ImageHandle {
    let reason = "mode=pbr: no occlusion; L_pbr is the frame";
    for name in [backface::NAME, shadow_map::NAME, shadow::NAME, blur::SHADOW, sky_pass::NAME, ssao::NAME, gtao::NAME]
        .into_iter()
        .chain(DO_PASSES)
        .chain([blur::DO_BOUNCE, accumulate::NAME])
    {
        g.leave_out(name, reason);
    }
    lighting::add(g, gb, LightingVariant::PbrOnly).lpbr.expect("the PBR lighting pass writes lpbr")
}
