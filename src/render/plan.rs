//! The frame, built in one function from the settings: [`build_graph`] calls each
//! pass's `add` in order, passing the handles one pass returns to the next, and leaves
//! out (with the reason) every pass and image a configuration does not need. Adding a
//! pass is its file, its shader, and one call here.

use std::sync::Arc;

use super::graph::{FrameGraph, FramePlan, ImageHandle};
use super::names::ImageName;
use super::outputs;
use super::passes::accumulate::{self, AccumulateInputs, DirectTerm, Lit};
use super::passes::blur::Reach;
use super::passes::bounce::{self, Sender};
use super::passes::gbuffer::{self, Gbuffer};
use super::passes::lighting::{self, LightingVariant};
use super::passes::ssdo::{self, SsdoConfig};
use super::passes::{
    backface, blur, depth_pyramid, display, gtao, overlay, present, sample_pattern, temporal, upsample, wide_view,
};
use super::uniforms;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::settings::{BounceSource, Mode, Output, Settings};

/// The images of a built frame that a [`FrameExtension`] may read.
#[derive(Clone, Copy, Debug)]
pub struct Stages {
    pub gbuffer: Gbuffer,
    /// The frame's radiance (`final`, or `lpbr` in PBR mode).
    pub radiance: ImageHandle,
}

/// Passes added after the frame's radiance and before the display: post-processing
/// of a user of the library, or a test's.
pub type FrameExtension = Arc<dyn Fn(&mut FrameGraph, &Stages) -> Result<()> + Send + Sync>;

/// What the frame is built for besides the settings.
#[derive(Clone, Default)]
pub struct GraphOptions {
    /// Add the present pass (the viewer's copy to the swapchain image).
    pub present: bool,
    pub extension: Option<FrameExtension>,
    /// The renderer's camera sees the whole scene inside the frame's frustum: a wide view
    /// would add nothing (`uniforms::wide_view_needed`), so it is left out.
    pub wide_view_hidden: bool,
    /// The scene's sky is black (no radiance anywhere): the sky cameras would find no
    /// light to occlude, so they are left out.
    pub sky_black: bool,
    /// Nothing in the scene rises above any of its points (`Scene::nothing_above`): the
    /// sky cameras would find every direction open, so they are left out.
    pub sky_open: bool,
    /// Triangles the sky cameras would draw per view (each mesh's depth proxy): beyond
    /// `sky_cameras::MAX_TRIANGLES` over all views they are left out.
    pub sky_triangles: u64,
}

mod parts;
use parts::*;

/// Builds the frame graph of `settings` with `shadowed_lights` shadow-casting lights.
pub fn build_graph(settings: &Settings, shadowed_lights: usize, options: &GraphOptions) -> Result<FrameGraph> {
    let mut graph = FrameGraph::new();
    let g = &mut graph;
    let gb = gbuffer::add(g);
    let mode = settings.mode;
    let blur = settings.blur;
    let radiance = match mode {
        Mode::Ssdo => {
            // The DO pass runs for L_dir (key 4) and for the bounce, which reuses its
            // occluders and its L_dir as the senders' radiance.
            let run_do = settings.directional_occlusion || settings.bounce;
            let correction = shadowed_lights > 0 && settings.shadow_correction;
            let backface = if settings.backface && (run_do || correction) {
                Some(backface::add(g, &gb, settings.backface_proxy))
            } else {
                let reason = if !settings.backface {
                    "backface=off: no depth peeling"
                } else {
                    "no occluder test runs (directional_occlusion, bounce, shadow_correction off)"
                };
                g.leave_out("backface", reason);
                None
            };
            // With accumulation the temporal pass runs wherever DO does (below), and its
            // frames continue the lattice.
            let temporal_on = settings.accumulate > 1;
            // The DO pass writes L_dir for the bounce's senders and the ldir_raw view
            // (and the occluder mask with the bounce). Without it the pass writes the
            // ratio alone, and under accumulation makes a resting view's temporal blend
            // (below).
            let ldir = settings.bounce || settings.output == Output::LdirRaw;
            let blend_in_do = !ldir;
            // Shadows come before DO: each light's shadow factor scales that light's own
            // term inside L_dir and L_specular (equation 4 per light), and the bounce
            // then sends shadowed light only.
            let shadow = shadows(g, &gb, settings, shadowed_lights, backface);
            // The lighting pass needs only the G-buffer and the shadows: it runs before DO
            // so that a bounce reading blurred L_dir can use its diffuse term, and in the
            // viewer a resting view keeps it while the accumulate pass runs every frame
            // (it depends on the view alone). Where neither holds and its images are not
            // shown, the accumulate pass shades instead (Lit::Here): a headless
            // accumulation runs the accumulate pass in its last frame only.
            let pbr = settings.output == Output::Lpbr;
            let blurred_sender = settings.bounce && settings.bounce_source != BounceSource::Raw;
            let kept_at_rest = temporal_on && options.present;
            let light = if kept_at_rest || lighting_shown(settings) || blurred_sender {
                Some(lighting::add(g, &gb, LightingVariant::Full { shadow, pbr }))
            } else {
                g.leave_out("lighting", SHADED_IN_ACCUMULATE);
                None
            };
            let mut history = None;
            let do_images = if run_do {
                let sky = sky_cameras(g, settings, options);
                let levels = if settings.far_field { depth_pyramid::MAX_LEVELS } else { 1 };
                let half_resolution = settings.half_resolution;
                let wide = settings.wide_view > 0.0 && !options.wide_view_hidden;
                let pyramid = depth_pyramid::add(g, &gb, backface, levels, half_resolution, wide);
                if wide {
                    wide_view::add(g, pyramid);
                } else if settings.wide_view > 0.0 {
                    g.leave_out(
                        "wide_view",
                        "the scene lies inside the frame's frustum: a wider view sees nothing more",
                    );
                } else {
                    g.leave_out("wide_view", "wide_view=off");
                }
                // Everything so far depends on the scene, the view and the settings
                // alone; DO on, with accumulation, the frame's shift of the pattern.
                g.view_invariant_so_far();
                // With accumulation every frame uploads its own pattern (a pass,
                // after the view-invariant ones); without, the report's fixed one.
                let samples = if temporal_on {
                    sample_pattern::add(g, settings)
                } else {
                    g.leave_out("sample_pattern", "accumulate=1: the fixed pattern is uploaded once");
                    sample_directions(g, settings)
                };
                // A raw-sender bounce reading prefiltered radiance needs L_dir's mips.
                let prefilter =
                    settings.bounce && settings.bounce_prefilter && settings.bounce_source == BounceSource::Raw;
                let ldir_levels = if prefilter { bounce::prefilter_levels(half_resolution) } else { 1 };
                // The history, at the size of the temporal pass's texels: half-sized
                // at half resolution, unless a blurred-sender bounce has the ratio
                // upsampled first (below).
                history = temporal_on.then(|| temporal::history(g, half_resolution && !blurred_sender));
                // A resting view's temporal blend, where the DO pass writes the ratio
                // alone (the temporal pass is then left out at rest). Not in the
                // bounce: there its extra fetches and attachments cost more than the
                // temporal pass they replace (docs/design/algorithm.md, "Temporal accumulation").
                let c = SsdoConfig {
                    pyramid,
                    shadow,
                    sky,
                    occluder_mask: settings.bounce,
                    ldir,
                    half_resolution,
                    ldir_levels,
                    resting_blend: history.filter(|_| blend_in_do),
                };
                Some((ssdo::add(g, &gb, samples, c), samples, pyramid, sky))
            } else {
                g.leave_out("sky_cameras", "directional_occlusion=off and bounce=off");
                g.leave_out("sample_pattern", "directional_occlusion=off and bounce=off");
                g.leave_out("depth_pyramid", "directional_occlusion=off and bounce=off");
                g.leave_out("wide_view", "directional_occlusion=off and bounce=off");
                g.leave_out("ssdo", "directional_occlusion=off and bounce=off");
                g.leave_out("blur_do", "directional_occlusion=off and bounce=off");
                None
            };
            // The bounce first where its senders are raw L_dir: the temporal pass and one
            // blur then take the ratio and L_ind together.
            let raw_sender = settings.bounce && settings.bounce_source == BounceSource::Raw;
            let raw_lind = match do_images {
                Some((d, samples, pyramid, sky)) if raw_sender => {
                    let mask = d.occluder_mask.expect("the DO pass writes the mask when the bounce runs");
                    let sender = Sender::Raw(d.ldir.expect("the DO pass writes L_dir for the bounce"));
                    Some(bounce::add(g, &gb, sender, mask, samples, pyramid, sky))
                }
                _ => None,
            };
            // At half resolution the blur (and the temporal pass, with its half-sized
            // history) runs on the half-sized images (a quarter of its taps) and the
            // accumulate pass upsamples what it sums, unless a bounce reading the blurred
            // ratio at its senders' pixels needs full-sized images first: then an
            // upsample pass comes before it.
            let half = settings.half_resolution && do_images.is_some();
            let upsample_late = half && !blurred_sender;
            let upsample_first = half && !upsample_late;
            let (do_images, raw_lind) = match do_images {
                Some((mut d, samples, pyramid, sky)) if upsample_first => {
                    let full = match raw_lind {
                        Some(lind) => {
                            let names = [ImageName::DO_RATIO, ImageName::LIND_RAW];
                            upsample::add(g, "upsample", &[d.do_ratio, lind], &names, gb.normal)
                        }
                        None => upsample::add(g, "upsample", &[d.do_ratio], &[ImageName::DO_RATIO], gb.normal),
                    };
                    d.do_ratio = full[0];
                    (Some((d, samples, pyramid, sky)), full.get(1).copied())
                }
                _ => {
                    if !upsample_first {
                        let reason = if upsample_late {
                            "the accumulate pass upsamples the blurred images"
                        } else {
                            "half_resolution=off"
                        };
                        g.leave_out("upsample", reason);
                    }
                    (do_images, raw_lind)
                }
            };
            // Temporal accumulation of what DO (and a raw-sender bounce) wrote this frame.
            let (do_ratio, raw_lind, guide) = match do_images {
                Some((d, _, _, _)) if temporal_on => {
                    let history = history.expect("the history is made with the DO pass under accumulation");
                    // Blended at rest by the DO pass (above) where it writes the ratio alone.
                    let acc = temporal::add(g, &gb, history, d.do_ratio, raw_lind, blend_in_do);
                    (Some(acc.ratio), acc.lind, Some(acc.moments))
                }
                _ => {
                    let reason = if temporal_on { "no DO pass" } else { "accumulate=1" };
                    g.leave_out("temporal", reason);
                    g.leave_out("history_copy", reason);
                    (do_images.map(|(d, _, _, _)| d.do_ratio), raw_lind, None)
                }
            };
            // The blurs' outputs: full-sized, or half-sized and upsampled after.
            let (ratio_blurred, lind_blurred) = if upsample_late {
                (ImageName::DO_RATIO_BLURRED_HALF, ImageName::LIND_BLURRED_HALF)
            } else {
                (ImageName::DO_RATIO_BLURRED, ImageName::LIND_BLURRED)
            };
            // The ratio the frame uses: blurred on its own, blurred with L_ind below, or raw.
            let mut ratio = do_ratio;
            if let Some(r) = do_ratio {
                if blur && !settings.bounce {
                    // Half-sized, the accumulate pass upsamples it.
                    ratio = Some(blur::add(g, "blur_do", &[r], &[ratio_blurred], gb.normal, guide, Reach::Pattern)[0]);
                } else if blur && !raw_sender {
                    // The blurred-sender bounce reads this blur: it runs before the bounce.
                    ratio = Some(blur::add(g, "blur_do", &[r], &[ratio_blurred], gb.normal, guide, Reach::Pattern)[0]);
                } else if !blur {
                    g.leave_out("blur_do", "blur=off");
                }
            }
            let lind = match (do_images, raw_lind) {
                (_, Some(lind)) => Some(lind),
                (Some((d, samples, pyramid, sky)), None) if settings.bounce => {
                    let mask = d.occluder_mask.expect("the DO pass writes the mask when the bounce runs");
                    // A blurred sender is its blurred ratio times its diffuse term.
                    let ldiffuse =
                        light.and_then(|l| l.ldiffuse).expect("a blurred-sender bounce keeps the lighting pass");
                    let sender = Sender::Blurred { ratio: ratio.unwrap_or(d.do_ratio), diffuse: ldiffuse };
                    let lind = bounce::add(g, &gb, sender, mask, samples, pyramid, sky);
                    if half {
                        Some(upsample::add(g, "upsample_bounce", &[lind], &[ImageName::LIND_RAW], gb.normal)[0])
                    } else {
                        Some(lind)
                    }
                }
                _ => None,
            };
            if !(half && blurred_sender) {
                g.leave_out("upsample_bounce", "no half-sized bounce with blurred senders");
            }
            let indirect = match lind {
                Some(lind) => {
                    if blur && raw_sender {
                        let both = blur::add(
                            g,
                            "blur_do_bounce",
                            &[do_ratio.expect("the bounce runs with DO"), lind],
                            &[ratio_blurred, lind_blurred],
                            gb.normal,
                            guide,
                            Reach::Pattern,
                        );
                        // Half-sized, the accumulate pass upsamples them.
                        ratio = Some(both[0]);
                        Some(both[1])
                    } else if blur {
                        Some(
                            blur::add(
                                g,
                                "blur_bounce",
                                &[lind],
                                &[ImageName::LIND_BLURRED],
                                gb.normal,
                                None,
                                Reach::Pattern,
                            )[0],
                        )
                    } else {
                        g.leave_out("blur_bounce", "blur=off");
                        Some(lind)
                    }
                }
                None => {
                    g.leave_out("bounce", "bounce=off");
                    g.leave_out("blur_bounce", "bounce=off");
                    None
                }
            };
            // Key 4: the DO ratio times the diffuse term, or the diffuse term alone.
            let direct = match ratio {
                Some(ratio) if settings.directional_occlusion && settings.do_scalar => DirectTerm::Scalar(ratio),
                Some(ratio) if settings.directional_occlusion => DirectTerm::Occluded(ratio),
                _ => DirectTerm::Unoccluded,
            };
            // The ablation shades the sky's diffuse term apart, which only the accumulate
            // pass's own shading does in SSDO mode.
            let lit = match direct {
                DirectTerm::Scalar(_) => Lit::Here { shadow },
                _ => light.map_or(Lit::Here { shadow }, Lit::Read),
            };
            let acc = AccumulateInputs::Ssdo { direct, indirect, lit };
            g.leave_out("ssao", "mode=ssdo");
            g.leave_out("gtao", "mode=ssdo");
            accumulate::add(g, acc, &gb)
        }
        Mode::Ssao => {
            g.leave_out("backface", "mode=ssao: the SSAO occluder test uses no back-face depth");
            for name in ["shadow_map", "shadow", "depth_pyramid", "wide_view", "ssdo", "bounce", "upsample", "temporal"]
            {
                g.leave_out(name, "mode=ssao: equation 1 has no shadow, DO or bounce term");
            }
            g.leave_out("gtao", "mode=ssao");
            g.leave_out("sky_cameras", "mode=ssao: equation 1 alone");
            let occlusion = ambient_occlusion(g, &gb, settings, None);
            // L_pbr is needed apart only to be shown; else the accumulate pass shades.
            let lit = if lighting_shown(settings) {
                Lit::Read(lighting::add(g, &gb, LightingVariant::PbrOnly))
            } else {
                g.leave_out("pbr", SHADED_IN_ACCUMULATE);
                Lit::Here { shadow: None }
            };
            accumulate::add(g, AccumulateInputs::Ssao { occlusion, lit }, &gb)
        }
        Mode::Ao => {
            g.leave_out("backface", "mode=ao: the SSAO occluder test uses no back-face depth");
            for name in ["depth_pyramid", "wide_view", "ssdo", "bounce", "upsample", "temporal"] {
                g.leave_out(name, "mode=ao: ambient occlusion has no DO or bounce term");
            }
            g.leave_out("gtao", "mode=ao: the SSAO kernel occludes");
            // The same shadow maps as SSDO mode (their DO correction without depth peeling).
            let shadow = shadows(g, &gb, settings, shadowed_lights, None);
            let sky = sky_cameras(g, settings, options);
            let occlusion = ambient_occlusion(g, &gb, settings, sky);
            let lit = sky_apart(g, &gb, settings, shadow);
            accumulate::add(g, AccumulateInputs::Ao { occlusion, lit }, &gb)
        }
        Mode::Gtao => {
            g.leave_out("backface", "mode=gtao: the horizon search uses no back-face depth");
            for name in ["depth_pyramid", "wide_view", "ssdo", "ssao", "bounce", "upsample", "temporal"] {
                g.leave_out(name, "mode=gtao: ambient occlusion has no DO or bounce term");
            }
            // The same shadow maps as SSDO mode (their DO correction without depth peeling).
            let shadow = shadows(g, &gb, settings, shadowed_lights, None);
            let sky = sky_cameras(g, settings, options);
            let raw = gtao::add(g, &gb, sky, settings.gtao_quality, settings.half_resolution);
            let names = [ImageName::GTAO_BLURRED, ImageName::GTAO_BLURRED_HALF];
            // Half-sized, the accumulate pass upsamples it.
            let occlusion = blurred(g, &gb, settings, Reach::Pattern, "gtao", raw, names, Upsample::InAccumulate);
            let lit = sky_apart(g, &gb, settings, shadow);
            accumulate::add(g, AccumulateInputs::Gtao { occlusion, lit, multibounce: settings.gtao_multibounce }, &gb)
        }
        Mode::Pbr => {
            for name in [
                "backface",
                "shadow_map",
                "shadow",
                "depth_pyramid",
                "wide_view",
                "ssdo",
                "ssao",
                "gtao",
                "sky_cameras",
                "bounce",
                "upsample",
                "temporal",
                "blur_do_bounce",
                "blur_shadow",
                "accumulate",
            ] {
                g.leave_out(name, "mode=pbr: no occlusion; L_pbr is the frame");
            }
            lighting::add(g, &gb, LightingVariant::PbrOnly).lpbr.expect("the PBR lighting pass writes lpbr")
        }
    };
    if let Some(extension) = &options.extension {
        extension(g, &Stages { gbuffer: gb, radiance })?;
    }

    let output = outputs::info(settings.output);
    let shown_name = outputs::target_in(output, mode);
    // A buffer made at half resolution that the frame uses only after the blur and the
    // upsample: the view upsamples it on its own.
    let produced = g.find(shown_name).is_some_and(|h| g.written(h));
    let half_sized = shown_name.half_sized().and_then(|n| g.find(n)).filter(|h| g.written(*h));
    match half_sized {
        Some(half) if !produced => {
            upsample::add(g, "upsample_view", &[half], &[shown_name], gb.normal);
        }
        _ => g.leave_out("upsample_view", "the view shows a buffer the frame makes at full size"),
    }
    let shown = match g.find(shown_name) {
        Some(h) if g.written(h) => h,
        _ => {
            return Err(Error::Settings(format!(
                "output \"{}\" is not produced by this frame ({}): it needs {}",
                output.name,
                g.left_out.iter().map(|l| format!("{} left out: {}", l.name, l.reason)).collect::<Vec<_>>().join("; "),
                output.needs
            )))
        }
    };
    let picture = display::add(g, shown, output.view, output.gain);
    if options.present {
        let swapchain = present::add(g, picture);
        overlay::add(g, swapchain);
    }
    Ok(graph)
}

/// The plan of `settings` with `shadowed_lights` shadow-casting lights (no device).
pub fn plan_frame(settings: &Settings, shadowed_lights: usize) -> Result<FramePlan> {
    Ok(build_graph(settings, shadowed_lights, &GraphOptions::default())?.plan())
}

/// The plan of `settings` for `scene` (which lights get shadow maps).
pub fn plan_for_scene(scene: &Scene, settings: &Settings) -> Result<FramePlan> {
    settings.lights.check(scene.lights.len()).map_err(Error::Settings)?;
    let options = GraphOptions {
        sky_black: scene.sky.is_black(),
        sky_open: scene.nothing_above(),
        sky_triangles: scene.triangle_count() as u64,
        ..GraphOptions::default()
    };
    Ok(build_graph(settings, uniforms::shadowed_lights(scene, settings).len(), &options)?.plan())
}

#[cfg(test)]
mod tests;
