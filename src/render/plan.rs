//! The frame, built in one function from the settings: [`build_graph`] calls each
//! pass's `add` in order, passing the handles one pass returns to the next, and leaves
//! out (with the reason) every pass and image a configuration does not need. Adding a
//! pass is its file, its shader, and one call here.

use std::sync::Arc;

use ash::vk;

use super::graph::{FrameGraph, FramePlan, ImageHandle, ImageInfo, ImageSize};
use super::names::ImageName;
use super::outputs;
use super::passes::accumulate::{self, AccumulateInputs, DirectTerm, Lit};
use super::passes::blur::Reach;
use super::passes::bounce::{self, Sender};
use super::passes::gbuffer::{self, Gbuffer};
use super::passes::lighting::{self, LightingVariant};
use super::passes::ssdo::{self, SsdoConfig};
use super::passes::{
    backface, blur, depth_pyramid, display, gtao, present, sample_pattern, shadow, shadow_map, sky_cameras, ssao,
    temporal, upsample, wide_view,
};
use super::samples::{SamplePattern, Spread};
use super::uniforms;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::settings::{BounceSource, Mode, Settings};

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

/// The sample directions of `settings`, the same every frame: M×M×N texels, independent
/// of the window, the report's independent pattern (SSAO, AO, and DO without
/// accumulation; under accumulation the `sample_pattern` pass uploads each frame's).
fn sample_directions(graph: &mut FrameGraph, settings: &Settings) -> ImageHandle {
    let (phi, theta, tile, seed) = (settings.samples_phi, settings.samples_theta, settings.tile, settings.seed);
    let pattern = SamplePattern::generate(phi, theta, tile, seed, Spread::Independent);
    let info = ImageInfo::fixed_array(vk::Format::R16G16B16A16_SFLOAT, pattern.tile, pattern.tile, pattern.count());
    let bytes = bytemuck::cast_slice(&pattern.as_half()).to_vec();
    graph.upload(ImageName::SAMPLE_DIRECTIONS, info, bytes)
}

/// The sky cameras of world-space sky visibility, or None (and the pass left out) where
/// `sky_visibility` is off, the sky is black or nothing in the scene is above its ground.
fn sky_cameras(g: &mut FrameGraph, settings: &Settings, options: &GraphOptions) -> Option<ImageHandle> {
    if !settings.sky_visibility {
        g.leave_out("sky_cameras", "sky_visibility=off");
        None
    } else if options.sky_black {
        g.leave_out("sky_cameras", "the sky is black: no sky light to occlude");
        None
    } else if options.sky_open {
        g.leave_out("sky_cameras", "nothing in the scene rises above its ground: no sky direction is hidden");
        None
    } else if options.sky_triangles * u64::from(settings.sky_cameras).pow(2) > sky_cameras::MAX_TRIANGLES {
        g.leave_out(
            "sky_cameras",
            "the scene's triangles times the sky cameras exceed what they may draw (lower sky_cameras)",
        );
        None
    } else {
        Some(sky_cameras::add(g, settings.sky_cameras, settings.sky_camera_size))
    }
}

/// The SSAO kernel's occlusion (equation 1's), blurred unless the blur is off (SSAO and
/// AO modes), with what the sky cameras hide of the sky where given (AO mode).
fn ambient_occlusion(g: &mut FrameGraph, gb: &Gbuffer, settings: &Settings, sky: Option<ImageHandle>) -> ImageHandle {
    // Nothing accumulates SSAO (the temporal pass runs in SSDO mode alone).
    let samples = sample_directions(g, settings);
    let half = settings.half_resolution;
    let raw = ssao::add(g, gb, samples, sky, half);
    let names = [ImageName::SSAO_BLURRED, ImageName::SSAO_BLURRED_HALF];
    // Half-sized, the accumulate pass upsamples it.
    blurred(g, gb, settings, Reach::Pattern, "ssao", raw, names, Upsample::InAccumulate)
}

/// Whether the frame shows one of the lighting pass's images (then it runs as a pass of
/// its own and writes them).
fn lighting_shown(settings: &Settings) -> bool {
    matches!(settings.output.as_str(), "ldiffuse" | "lspecular" | "lpbr" | "lsky")
}

/// The lighting of the AO and GTAO modes, whose occlusion scales the sky's diffuse light
/// alone: as in SSDO mode, without a history to keep it at rest, the accumulate pass
/// shades unless the lighting pass's images are shown.
fn sky_apart(g: &mut FrameGraph, gb: &Gbuffer, settings: &Settings, shadow: Option<ImageHandle>) -> Lit {
    if lighting_shown(settings) {
        Lit::Read(lighting::add(g, gb, LightingVariant::SkyApart { shadow }))
    } else {
        g.leave_out("lighting", SHADED_IN_ACCUMULATE);
        Lit::Here { shadow }
    }
}

/// Why the lighting pass is left out where the accumulate pass shades.
const SHADED_IN_ACCUMULATE: &str =
    "the accumulate pass shades: nothing else reads the lighting and no resting view keeps it";

/// Which pass brings a half-sized image to full size as it reads it (no upsample pass of
/// its own: pass `upsample_{name}` is left out).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Upsample {
    /// The accumulate pass, its only reader.
    InAccumulate,
    /// The lighting pass, its only full-sized reader (an upsample pass of the shadow
    /// factors cost 45-52 ms at 1280x720; the lighting pass grew by less: docs/design/algorithm.md).
    InLighting,
}

/// The blur of `raw` (pass `blur_{name}`, its half-width from `reach`'s setting; left
/// out with the blur off or a half-width of 0), at its own size; where it is half-sized,
/// its reader `upsample` upsamples it. `names`: the full-sized blurred image, the
/// half-sized blurred one. Returns the blurred image at `raw`'s size.
#[allow(clippy::too_many_arguments)]
fn blurred(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    reach: Reach,
    name: &str,
    raw: ImageHandle,
    [blurred_name, blurred_half_name]: [ImageName; 2],
    upsample: Upsample,
) -> ImageHandle {
    let half = g.image(raw).info.size == ImageSize::HalfScreen;
    let blur_pass = format!("blur_{name}");
    let upsample_pass = format!("upsample_{name}");
    let blurred = if !settings.blur {
        g.leave_out(&blur_pass, "blur=off");
        raw
    } else if reach == Reach::Shadow && settings.shadow_blur_radius == 0 {
        g.leave_out(&blur_pass, "shadow_blur_radius=0");
        raw
    } else {
        let dest = if half { blurred_half_name } else { blurred_name };
        blur::add(g, &blur_pass, &[raw], &[dest], gb.normal, None, reach)[0]
    };
    let reason = match upsample {
        _ if !half => "half_resolution=off",
        Upsample::InAccumulate => "the accumulate pass upsamples it",
        Upsample::InLighting => "the lighting pass upsamples it",
    };
    g.leave_out(&upsample_pass, reason);
    blurred
}

/// The shadow maps, the per-light shadow result and its blur (at half resolution on the
/// half-sized texels, which the lighting pass upsamples); returns the shadow factors, or
/// None (and the passes left out) without a shadow-casting light.
fn shadows(
    g: &mut FrameGraph,
    gb: &Gbuffer,
    settings: &Settings,
    shadowed_lights: usize,
    backface: Option<ImageHandle>,
) -> Option<ImageHandle> {
    if shadowed_lights == 0 {
        let reason = if settings.shadows { "no shadow-casting light is on" } else { "shadows=off" };
        for name in ["shadow_map", "shadow", "blur_shadow", "upsample_shadow"] {
            g.leave_out(name, reason);
        }
        return None;
    }
    let map = shadow_map::add(g, settings.shadow_map_size, shadowed_lights as u32, settings.shadow_cache);
    let raw = shadow::add(g, gb, backface, map, settings.half_resolution);
    let names = [ImageName::SHADOW_BLURRED, ImageName::SHADOW_BLURRED_HALF];
    // DO reads them at its own size; the lighting pass upsamples them at half resolution.
    Some(blurred(g, gb, settings, Reach::Shadow, "shadow", raw, names, Upsample::InLighting))
}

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
            let ldir = settings.bounce || settings.output == "ldir_raw";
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
            let pbr = settings.output == "lpbr";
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
                "blur",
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

    let output = outputs::find(&settings.output).ok_or_else(|| {
        let names: Vec<&str> = outputs::OUTPUTS.iter().map(|o| o.name).collect();
        Error::Settings(format!("unknown output \"{}\"; outputs: {}", settings.output, names.join(", ")))
    })?;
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
        present::add(g, picture);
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
#[allow(clippy::field_reassign_with_default)]
mod tests {
    use super::*;

    fn names(plan: &FramePlan) -> Vec<&str> {
        plan.passes.iter().map(|p| p.name.as_str()).collect()
    }

    #[test]
    fn ssdo_frame_runs_the_report_passes_in_order() {
        let mut s = Settings::default();
        s.half_resolution = false;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(
            names(&plan),
            [
                "gbuffer",
                "backface",
                "shadow_map",
                "shadow",
                "blur_shadow_h",
                "blur_shadow_v",
                "sky_cameras",
                "depth_pyramid",
                "wide_view",
                "ssdo",
                "bounce",
                "blur_do_bounce_h",
                "blur_do_bounce_v",
                "accumulate",
                "display"
            ]
        );
        assert!(plan.left_out.iter().any(|l| l.name == "ssao"));
    }

    #[test]
    fn at_half_resolution_the_blurs_run_on_half_sized_images_and_the_upsample_follows() {
        let plan = plan_frame(&Settings::default(), 3).unwrap();
        assert_eq!(
            names(&plan),
            [
                "gbuffer",
                "backface",
                "shadow_map",
                "shadow",
                "blur_shadow_h",
                "blur_shadow_v",
                "sky_cameras",
                "depth_pyramid",
                "wide_view",
                "ssdo",
                "bounce",
                "blur_do_bounce_h",
                "blur_do_bounce_v",
                "accumulate",
                "display"
            ]
        );
        let info = |n: ImageName| plan.images.iter().find(|i| i.name == n).unwrap_or_else(|| panic!("{n}")).info;
        for n in [ImageName::DO_RATIO_HALF, ImageName::LIND_HALF, ImageName::OCCLUDER_MASK, ImageName::SHADOW_RAW_HALF]
        {
            assert_eq!(info(n).size, ImageSize::HalfScreen, "{n}");
        }
        for n in [ImageName::DO_RATIO_BLURRED_HALF, ImageName::LIND_BLURRED_HALF] {
            assert_eq!(info(n).size, ImageSize::HalfScreen, "{n}");
        }
        // The depth pyramid starts at level 1 (half-sized): no tap reads level 0.
        let pyramid = info(ImageName::DEPTH_PYRAMID);
        assert_eq!((pyramid.size, pyramid.mips), (ImageSize::HalfScreen, depth_pyramid::MAX_LEVELS - 1));
        // Its layer 1 is the wide view's (the default); without one, a single layer.
        assert_eq!((pyramid.layers, pyramid.array, pyramid.layer_views), (2, true, true));
        let mut s = Settings::default();
        s.wide_view = 0.0;
        let plan_off = plan_frame(&s, 3).unwrap();
        let pyramid = plan_off.images.iter().find(|i| i.name == ImageName::DEPTH_PYRAMID).unwrap().info;
        assert_eq!(pyramid.layers, 1);
        assert!(!names(&plan_off).contains(&"wide_view"));
        assert!(plan_off.left_out.iter().any(|l| l.name == "wide_view" && l.reason == "wide_view=off"));
        for (half_resolution, far_field, size, mips) in [
            (false, true, ImageSize::Screen, depth_pyramid::MAX_LEVELS),
            (true, false, ImageSize::Screen, 1),
            (false, false, ImageSize::Screen, 1),
        ] {
            let mut s = Settings::default();
            (s.half_resolution, s.far_field) = (half_resolution, far_field);
            let plan = plan_frame(&s, 3).unwrap();
            let pyramid = plan.images.iter().find(|i| i.name == ImageName::DEPTH_PYRAMID).unwrap().info;
            assert_eq!((pyramid.size, pyramid.mips), (size, mips), "half {half_resolution} far {far_field}");
        }
        // The accumulate pass (shading, the lighting pass left out) upsamples the
        // half-sized shadow factors, the DO ratio and L_ind as it reads them.
        assert!(!plan.images.iter().any(|i| i.name == ImageName::SHADOW_BLURRED));
        assert_eq!(info(ImageName::SHADOW_BLURRED_HALF).size, ImageSize::HalfScreen);
        assert!(!plan.images.iter().any(|i| i.name == ImageName::DO_RATIO_BLURRED));
        // The raw DO ratio is not needed at full size: its view upsamples it on its own.
        assert!(!plan.images.iter().any(|i| i.name == ImageName::DO_RATIO));
        let mut s = Settings::default();
        s.output = "do_ratio_raw".into();
        let plan = plan_frame(&s, 3).unwrap();
        let view = plan.passes.iter().find(|p| p.name == "upsample_view").expect("the view's upsample");
        assert_eq!(view.io.writes, [ImageName::DO_RATIO]);
        // With temporal accumulation the history is half-sized too: the temporal pass
        // follows the bounce on the half-sized texels, the accumulate pass upsamples.
        let mut s = Settings::default();
        s.accumulate = 8;
        let plan = plan_frame(&s, 3).unwrap();
        let passes = names(&plan).join(" ");
        assert!(passes.contains("bounce temporal history_copy blur_do_bounce_h"), "{passes}");
        assert!(!passes.contains("upsample "), "{passes}");
        // A resting view keeps everything before DO but the frame's sample pattern; the
        // frames of a headless accumulation before its last stop after the history's copy.
        assert_eq!(plan.passes[plan.kept_at_rest].name, "sample_pattern", "{passes}");
        assert_eq!(plan.passes[plan.kept_at_rest + 1].name, "ssdo", "{passes}");
        assert_eq!(plan.passes[plan.history_passes - 1].name, "history_copy", "{passes}");
        let history = plan.images.iter().find(|i| i.name == ImageName("history_ratio")).expect("the history");
        assert_eq!(history.info.size, ImageSize::HalfScreen);
    }

    #[test]
    fn switches_leave_passes_and_images_out() {
        let mut s = Settings::default();
        s.blur = false;
        s.backface = false;
        s.half_resolution = false;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(
            names(&plan),
            [
                "gbuffer",
                "shadow_map",
                "shadow",
                "sky_cameras",
                "depth_pyramid",
                "wide_view",
                "ssdo",
                "bounce",
                "accumulate",
                "display"
            ]
        );
        let has = |plan: &FramePlan, n: ImageName| plan.images.iter().any(|i| i.name == n);
        assert!(!has(&plan, ImageName::BACKFACE_DEPTH));
        assert!(!has(&plan, ImageName::DO_RATIO_BLURRED));
        assert!(plan.left_out.iter().any(|l| l.name == "backface" && l.reason.contains("backface=off")));

        s.bounce = false;
        let plan = plan_frame(&s, 0).unwrap();
        assert_eq!(
            names(&plan),
            ["gbuffer", "sky_cameras", "depth_pyramid", "wide_view", "ssdo", "accumulate", "display"]
        );
        for t in [ImageName::SHADOW_MAP, ImageName::SHADOW_RAW, ImageName::OCCLUDER_MASK, ImageName::LIND_RAW] {
            assert!(!has(&plan, t), "{t}");
        }
        assert!(plan.left_out.iter().any(|l| l.name == "shadow_map" && l.reason.contains("no shadow-casting light")));
        assert!(plan.left_out.iter().any(|l| l.name == "bounce" && l.reason == "bounce=off"));
    }

    #[test]
    fn a_shadow_blur_of_no_width_is_left_out_alone() {
        let mut s = Settings::default();
        s.shadow_blur_radius = 0;
        let plan = plan_frame(&s, 3).unwrap();
        let passes = names(&plan).join(" ");
        assert!(!passes.contains("blur_shadow"), "{passes}");
        assert!(
            passes.contains("shadow sky_cameras depth_pyramid"),
            "the raw shadow factors are read as they are: {passes}"
        );
        assert!(passes.contains("blur_do_bounce_h blur_do_bounce_v"), "the DO blur stays: {passes}");
        assert!(!plan.images.iter().any(|i| i.name == ImageName::SHADOW_BLURRED_HALF));
        assert!(plan.left_out.iter().any(|l| l.name == "blur_shadow" && l.reason == "shadow_blur_radius=0"));
        s.shadow_blur_radius = 2;
        let passes = names(&plan_frame(&s, 3).unwrap()).join(" ");
        assert!(passes.contains("shadow blur_shadow_h blur_shadow_v sky_cameras depth_pyramid"), "{passes}");
    }

    #[test]
    fn the_accumulate_pass_shades_unless_the_lighting_is_kept_or_shown() {
        let shaded = |s: &Settings| {
            let plan = plan_frame(s, 3).unwrap();
            let ran = plan.passes.iter().any(|p| p.name == "lighting" || p.name == "pbr");
            let images = [ImageName::LDIFFUSE, ImageName::LSPECULAR, ImageName::LPBR];
            let made = plan.images.iter().any(|i| images.contains(&i.name));
            assert_eq!(ran, made, "{s}: the lighting pass and its images go together");
            if !ran {
                assert!(plan.left_out.iter().any(|l| l.reason == SHADED_IN_ACCUMULATE), "{s}");
            }
            !ran
        };
        let with = |edit: &dyn Fn(&mut Settings)| {
            let mut s = Settings::default();
            edit(&mut s);
            s
        };
        for mode in [Mode::Ssdo, Mode::Ao, Mode::Ssao] {
            assert!(shaded(&with(&|s| s.mode = mode)), "{mode:?} at the defaults");
            // Its images shown: the lighting pass writes them.
            let output = if mode == Mode::Ssao { "lpbr" } else { "lspecular" };
            assert!(!shaded(&with(&|s| (s.mode, s.output) = (mode, output.into()))), "{mode:?} showing {output}");
        }
        // A bounce from blurred senders reads its diffuse term.
        assert!(!shaded(&with(&|s| s.bounce_source = BounceSource::Blurred)));
        // Under accumulation a headless render runs the accumulate pass in its last
        // frame alone, which shades; the viewer's resting view runs it every frame and
        // keeps the lighting pass (it depends on the view alone).
        assert!(shaded(&with(&|s| s.accumulate = 8)));
        let viewer = GraphOptions { present: true, ..GraphOptions::default() };
        let plan = build_graph(&with(&|s| s.accumulate = 8), 3, &viewer).unwrap().plan();
        let lighting = plan.passes.iter().position(|p| p.name == "lighting").unwrap();
        assert!(lighting < plan.kept_at_rest, "a resting view keeps the lighting pass");
        let plan = build_graph(&Settings::default(), 3, &viewer).unwrap().plan();
        assert!(!plan.passes.iter().any(|p| p.name == "lighting"), "without accumulation nothing keeps it");
    }

    #[test]
    fn pbr_mode_needs_only_the_gbuffer_and_pbr() {
        let mut s = Settings::default();
        s.mode = Mode::Pbr;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(names(&plan), ["gbuffer", "pbr", "display"]);
        assert!(!plan.images.iter().any(|i| i.name == ImageName::SAMPLE_DIRECTIONS));
    }

    #[test]
    fn ssao_mode_has_no_backface_pass() {
        let mut s = Settings::default();
        s.mode = Mode::Ssao;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(names(&plan), ["gbuffer", "ssao", "blur_ssao_h", "blur_ssao_v", "accumulate", "display"]);
    }

    /// GTAO mode: the shadow path of AO mode, its own pass and blur, no sample array, no
    /// back-face pass; the blur left out with blur=off; `do_scalar` changes no pass of
    /// SSDO's frame.
    #[test]
    fn gtao_mode_runs_its_pass_with_the_shadow_maps() {
        let mut s = Settings::default();
        s.mode = Mode::Gtao;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(
            names(&plan),
            [
                "gbuffer",
                "shadow_map",
                "shadow",
                "blur_shadow_h",
                "blur_shadow_v",
                "sky_cameras",
                "gtao",
                "blur_gtao_h",
                "blur_gtao_v",
                "accumulate",
                "display"
            ]
        );
        assert!(!plan.images.iter().any(|i| i.name == ImageName::SAMPLE_DIRECTIONS));
        // No blur, and no shadow-casting light on (what shadows=off makes of the scene's).
        s.blur = false;
        assert_eq!(names(&plan_frame(&s, 0).unwrap()), ["gbuffer", "sky_cameras", "gtao", "accumulate", "display"]);
        let ssdo = Settings::default();
        let scalar = Settings { do_scalar: true, ..Settings::default() };
        assert_eq!(names(&plan_frame(&ssdo, 3).unwrap()), names(&plan_frame(&scalar, 3).unwrap()));
    }

    #[test]
    fn the_blurs_share_one_scratch_image_and_blurred_images_keep_their_source_format() {
        let mut s = Settings::default();
        s.half_resolution = false;
        let plan = plan_frame(&s, 3).unwrap();
        let count = |n: ImageName| plan.images.iter().filter(|i| i.name == n).count();
        assert_eq!(count(ImageName::BLUR_SCRATCH), 1);
        let format = |n: ImageName| plan.images.iter().find(|i| i.name == n).unwrap().info.format;
        assert_eq!(format(ImageName::SHADOW_BLURRED), format(ImageName::SHADOW_RAW));
        assert_eq!(format(ImageName::DO_RATIO_BLURRED), format(ImageName::DO_RATIO));
    }

    #[test]
    fn outputs_that_the_frame_does_not_produce_are_refused() {
        let mut s = Settings::default();
        s.output = "ssao_raw".into();
        let e = plan_frame(&s, 3).unwrap_err().to_string();
        assert!(e.contains("mode=ssao"), "{e}");
        s.output = "nope".into();
        assert!(plan_frame(&s, 3).unwrap_err().to_string().contains("unknown output"));
    }

    #[test]
    fn every_pass_reads_only_what_an_earlier_pass_wrote() {
        for (mode, blur, half, accumulate) in every_configuration() {
            {
                let mut s = Settings::default();
                s.mode = mode;
                s.blur = blur;
                s.half_resolution = half;
                s.accumulate = accumulate;
                let plan = plan_frame(&s, 3).unwrap();
                // Uploaded images and the history (kept from the frame before) hold data
                // before the first pass.
                let mut written: Vec<ImageName> = plan
                    .images
                    .iter()
                    .filter(|i| matches!(i.lifetime, "uploaded" | "persistent"))
                    .map(|i| i.name)
                    .collect();
                for p in &plan.passes {
                    for r in &p.io.reads {
                        assert!(
                            written.contains(r),
                            "{mode:?} blur={blur} half={half} accumulate={accumulate}: {} reads {} before it is written",
                            p.name,
                            r.name()
                        );
                    }
                    written.extend(&p.io.writes);
                }
            }
        }
    }

    /// Every mode with the blur, half resolution and temporal accumulation on and off.
    fn every_configuration() -> Vec<(Mode, bool, bool, u32)> {
        let mut all = Vec::new();
        for mode in [Mode::Ssdo, Mode::Ssao, Mode::Ao, Mode::Pbr] {
            for blur in [false, true] {
                for half in [false, true] {
                    for accumulate in [1, 8] {
                        all.push((mode, blur, half, accumulate));
                    }
                }
            }
        }
        all
    }
}
