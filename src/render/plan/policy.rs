//! Every decision the frame makes from the settings and the scene, made once, before
//! any pass is added: [`FramePolicy::new`] is a pure function, and the builders of the
//! mode families (`ssdo.rs`, `baselines.rs`) only read it. A pass or image the policy
//! leaves out carries the reason `ssdo passes` prints.

use super::GraphOptions;
use crate::render::passes::{bounce, depth_pyramid, sky_cameras};
use crate::settings::{BounceSource, Mode, Output, Settings};

/// Something the frame has, or why it does not.
pub type Needed<T> = Result<T, &'static str>;

/// The frame's decisions.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePolicy {
    /// The screen-space kernels (DO, the bounce, the shadow result, SSAO, GTAO) write
    /// half-sized texels. Decided here alone: the passes that make those images are told,
    /// and every pass that reads them follows its input's size.
    pub half_resolution: bool,
    /// Shadow-casting lights that are on (each a cube of the shadow map).
    pub shadowed_lights: Needed<usize>,
    /// The sky cameras' grid side and image size, where world-space sky visibility
    /// runs (SSDO, AO and GTAO modes).
    pub sky_cameras: Needed<(u32, u32)>,
    /// The lighting pass runs to be shown: its images are the output.
    pub lighting_shown: bool,
    /// The mode's family, with SSDO mode's own decisions.
    pub family: Family,
}

/// Which builder adds the frame's passes after the G-buffer.
#[derive(Clone, Debug, PartialEq)]
pub enum Family {
    Ssdo(SsdoPolicy),
    Ssao,
    Ao,
    Gtao,
    Pbr,
}

/// The decisions of SSDO mode.
#[derive(Clone, Debug, PartialEq)]
pub struct SsdoPolicy {
    /// Depth peeling, with the back-face pass drawing the coarse proxies (`true`) or
    /// every triangle.
    pub backface: Needed<bool>,
    /// The lighting pass runs as a pass of its own (else the accumulate pass shades).
    pub lighting: Needed<LightingUse>,
    /// The DO pass and what runs with it; `None`: neither DO nor the bounce is on.
    pub directional: Option<DoPolicy>,
}

/// What the lighting pass of SSDO mode writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightingUse {
    /// L_pbr too (it is shown).
    pub pbr: bool,
}

/// The DO pass and the passes around it.
#[derive(Clone, Debug, PartialEq)]
pub struct DoPolicy {
    /// Depth-pyramid levels the occluder test reads (1: the full-resolution depth alone).
    pub pyramid_levels: u32,
    /// The wide view: drawn into layer 1 of the pyramid, or why not.
    pub wide_view: Needed<()>,
    /// Temporal accumulation (`accumulate` > 1): each frame's pattern uploaded by a pass,
    /// the temporal pass after DO.
    pub temporal: bool,
    /// The DO pass writes L_dir (for the bounce's senders, or to be shown).
    pub ldir: bool,
    /// Mip levels of L_dir (a raw-sender bounce reading prefiltered radiance).
    pub ldir_levels: u32,
    /// Under accumulation, the DO pass makes a resting view's temporal blend itself
    /// (it writes the ratio alone).
    pub resting_blend_in_do: bool,
    /// The history is half-sized (the temporal pass runs on the half-sized texels).
    pub half_history: bool,
    /// The bounce, and the radiance its senders send.
    pub bounce: Option<BounceSource>,
    /// Where the half-sized images come to full size.
    pub upsample: DoUpsample,
    /// The geometry-aware blur of the ratio (and L_ind).
    pub blur: bool,
    /// How the DO ratio enters the frame's direct term.
    pub direct: DirectUse,
}

/// Where DO's half-sized images are brought to full size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DoUpsample {
    /// Full-sized texels: nothing to upsample.
    None,
    /// The blurs run on the half-sized images and the accumulate pass upsamples them.
    InAccumulate,
    /// An upsample pass right after DO (and a raw-sender bounce), because a bounce with
    /// blurred senders reads the blurred ratio at its senders' full-sized pixels; the
    /// blurred-sender bounce's L_ind is upsampled by a pass of its own.
    First,
}

/// How the DO ratio enters the direct term (the report's key 4, and the ablation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectUse {
    /// L_dir: the ratio times the diffuse term (equation 2).
    Occluded,
    /// The ablation: the ratio's mean visibility as scalar AO on the sky's diffuse light.
    Scalar,
    /// The diffuse term unoccluded (DO runs for the bounce alone).
    Unoccluded,
}

/// Why the lighting pass is left out where the accumulate pass shades.
pub const SHADED_IN_ACCUMULATE: &str =
    "the accumulate pass shades: nothing else reads the lighting and no resting view keeps it";

impl FramePolicy {
    /// The decisions for `settings` with `shadowed_lights` shadow-casting lights on.
    pub fn new(settings: &Settings, shadowed_lights: usize, options: &GraphOptions) -> FramePolicy {
        let s = settings;
        let lighting_shown = matches!(s.output, Output::Ldiffuse | Output::Lspecular | Output::Lpbr);
        let shadowed_lights = match (s.mode, shadowed_lights) {
            (Mode::Ssao, _) => Err("mode=ssao: equation 1 has no shadow, DO or bounce term"),
            (Mode::Pbr, _) => Err("mode=pbr: no occlusion; L_pbr is the frame"),
            (_, 0) if s.shadows => Err("no shadow-casting light is on"),
            (_, 0) => Err("shadows=off"),
            (_, n) => Ok(n),
        };
        let sky_cameras = sky_cameras_needed(s, options);
        let family = match s.mode {
            Mode::Ssdo => Family::Ssdo(SsdoPolicy::new(s, shadowed_lights.is_ok(), lighting_shown, options)),
            Mode::Ssao => Family::Ssao,
            Mode::Ao => Family::Ao,
            Mode::Gtao => Family::Gtao,
            Mode::Pbr => Family::Pbr,
        };
        FramePolicy { half_resolution: s.half_resolution, shadowed_lights, sky_cameras, lighting_shown, family }
    }

    /// SSDO mode's decisions, if the frame is SSDO mode's.
    pub fn ssdo(&self) -> Option<&SsdoPolicy> {
        match &self.family {
            Family::Ssdo(p) => Some(p),
            _ => None,
        }
    }
}

/// The sky cameras, or why they are left out.
fn sky_cameras_needed(s: &Settings, options: &GraphOptions) -> Needed<(u32, u32)> {
    match s.mode {
        Mode::Ssao => Err("mode=ssao: equation 1 alone"),
        Mode::Pbr => Err("mode=pbr: no occlusion; L_pbr is the frame"),
        Mode::Ssdo if !(s.directional_occlusion || s.bounce) => Err("directional_occlusion=off and bounce=off"),
        _ if !s.sky_visibility => Err("sky_visibility=off"),
        _ if options.sky_black => Err("the sky is black: no sky light to occlude"),
        _ if options.sky_open => Err("nothing in the scene rises above its ground: no sky direction is hidden"),
        _ if options.sky_triangles * u64::from(s.sky_cameras).pow(2) > sky_cameras::MAX_TRIANGLES => {
            Err("the scene's triangles times the sky cameras exceed what they may draw (lower sky_cameras)")
        }
        _ => Ok((s.sky_cameras, s.sky_camera_size)),
    }
}

impl SsdoPolicy {
    fn new(s: &Settings, shadowed: bool, lighting_shown: bool, options: &GraphOptions) -> SsdoPolicy {
        // The DO pass runs for L_dir (key 4) and for the bounce, which reuses its
        // occluders and its L_dir as the senders' radiance.
        let run_do = s.directional_occlusion || s.bounce;
        let correction = shadowed && s.shadow_correction;
        let backface = if !s.backface {
            Err("backface=off: no depth peeling")
        } else if !(run_do || correction) {
            Err("no occluder test runs (directional_occlusion, bounce, shadow_correction off)")
        } else {
            Ok(s.backface_proxy)
        };
        let temporal = s.accumulate > 1;
        let bounce = s.bounce.then_some(s.bounce_source);
        let blurred_sender = bounce == Some(BounceSource::Blurred);
        // The lighting pass needs only the G-buffer and the shadows: it runs before DO so
        // that a bounce reading blurred L_dir can use its diffuse term, and in the viewer
        // a resting view keeps it while the accumulate pass runs every frame (it depends
        // on the view alone). Where neither holds and its images are not shown, the
        // accumulate pass shades instead: a headless accumulation runs the accumulate
        // pass in its last frame only.
        let kept_at_rest = temporal && options.present;
        let lighting = if kept_at_rest || lighting_shown || blurred_sender {
            Ok(LightingUse { pbr: s.output == Output::Lpbr })
        } else {
            Err(SHADED_IN_ACCUMULATE)
        };
        let directional = run_do.then(|| DoPolicy::new(s, options));
        SsdoPolicy { backface, lighting, directional }
    }
}

impl DoPolicy {
    fn new(s: &Settings, options: &GraphOptions) -> DoPolicy {
        let half = s.half_resolution;
        let bounce = s.bounce.then_some(s.bounce_source);
        let blurred_sender = bounce == Some(BounceSource::Blurred);
        let wide_view = if s.wide_view <= 0.0 {
            Err("wide_view=off")
        } else if options.wide_view_hidden {
            Err("the scene lies inside the frame's frustum: a wider view sees nothing more")
        } else {
            Ok(())
        };
        // The DO pass writes L_dir for the bounce's senders and the ldir_raw view (and
        // the occluder mask with the bounce). Without it the pass writes the ratio
        // alone, and under accumulation makes a resting view's temporal blend. Not in
        // the bounce: there its extra fetches and attachments cost more than the temporal
        // pass they replace (docs/design/algorithm.md, "Temporal accumulation").
        let ldir = s.bounce || s.output == Output::LdirRaw;
        // A raw-sender bounce reading prefiltered radiance needs L_dir's mips.
        let prefilter = bounce == Some(BounceSource::Raw) && s.bounce_prefilter;
        // At half resolution the blur (and the temporal pass, with its half-sized
        // history) runs on the half-sized images (a quarter of its taps) and the
        // accumulate pass upsamples what it sums, unless a bounce reading the blurred
        // ratio at its senders' pixels needs full-sized images first.
        let upsample = match (half, blurred_sender) {
            (false, _) => DoUpsample::None,
            (true, false) => DoUpsample::InAccumulate,
            (true, true) => DoUpsample::First,
        };
        let direct = match (s.directional_occlusion, s.do_scalar) {
            (false, _) => DirectUse::Unoccluded,
            (true, true) => DirectUse::Scalar,
            (true, false) => DirectUse::Occluded,
        };
        DoPolicy {
            pyramid_levels: if s.far_field { depth_pyramid::MAX_LEVELS } else { 1 },
            wide_view,
            temporal: s.accumulate > 1,
            ldir,
            ldir_levels: if prefilter { bounce::prefilter_levels(half) } else { 1 },
            resting_blend_in_do: !ldir,
            half_history: half && !blurred_sender,
            bounce,
            upsample,
            blur: s.blur,
            direct,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn policy(change: impl FnOnce(&mut Settings), shadowed: usize, options: &GraphOptions) -> FramePolicy {
        let mut s = Settings::default();
        change(&mut s);
        FramePolicy::new(&s, shadowed, options)
    }

    fn directional(p: &FramePolicy) -> &DoPolicy {
        p.ssdo().and_then(|s| s.directional.as_ref()).expect("the DO pass runs")
    }

    #[test]
    fn the_defaults_blur_at_half_size_and_upsample_in_accumulate() {
        let p = policy(|_| {}, 3, &GraphOptions::default());
        assert_eq!(p.shadowed_lights, Ok(3));
        assert!(p.half_resolution && p.sky_cameras.is_ok());
        let ssdo = p.ssdo().unwrap();
        assert_eq!(ssdo.backface, Ok(true));
        assert_eq!(ssdo.lighting, Err(SHADED_IN_ACCUMULATE));
        let d = directional(&p);
        assert_eq!(
            (d.upsample, d.bounce, d.direct),
            (DoUpsample::InAccumulate, Some(BounceSource::Raw), DirectUse::Occluded)
        );
        assert!(d.ldir && !d.resting_blend_in_do && d.ldir_levels > 1 && d.wide_view.is_ok());
    }

    #[test]
    fn blurred_senders_need_the_lighting_pass_and_full_sized_ratios_first() {
        let p = policy(|s| s.bounce_source = BounceSource::Blurred, 1, &GraphOptions::default());
        assert_eq!(p.ssdo().unwrap().lighting, Ok(LightingUse { pbr: false }));
        let d = directional(&p);
        assert_eq!(d.upsample, DoUpsample::First);
        // No prefiltered mips: the blurred sender is the blurred ratio times its diffuse term.
        assert_eq!(d.ldir_levels, 1);
        assert!(!d.half_history);
    }

    #[test]
    fn without_the_bounce_do_writes_the_ratio_alone_and_blends_at_rest() {
        let p = policy(
            |s| {
                s.bounce = false;
                s.accumulate = 8;
                s.half_resolution = false;
            },
            0,
            &GraphOptions { present: true, ..GraphOptions::default() },
        );
        assert_eq!(p.shadowed_lights, Err("no shadow-casting light is on"));
        // The viewer keeps the lighting of a resting view.
        assert!(p.ssdo().unwrap().lighting.is_ok());
        let d = directional(&p);
        assert!(d.temporal && !d.ldir && d.resting_blend_in_do);
        assert_eq!((d.upsample, d.bounce), (DoUpsample::None, None));
    }

    #[test]
    fn key_4_and_the_ablation_choose_the_direct_term() {
        let off = policy(|s| s.directional_occlusion = false, 3, &GraphOptions::default());
        assert_eq!(directional(&off).direct, DirectUse::Unoccluded, "DO still runs for the bounce");
        let scalar = policy(|s| s.do_scalar = true, 3, &GraphOptions::default());
        assert_eq!(directional(&scalar).direct, DirectUse::Scalar);
        let none = policy(
            |s| {
                s.directional_occlusion = false;
                s.bounce = false;
            },
            3,
            &GraphOptions::default(),
        );
        let ssdo = none.ssdo().unwrap();
        assert!(ssdo.directional.is_none());
        assert_eq!(ssdo.backface, Err("no occluder test runs (directional_occlusion, bounce, shadow_correction off)"));
        assert_eq!(none.sky_cameras, Err("directional_occlusion=off and bounce=off"));
    }

    #[test]
    fn the_sky_cameras_say_why_they_are_left_out() {
        let black = GraphOptions { sky_black: true, ..GraphOptions::default() };
        assert_eq!(policy(|_| {}, 3, &black).sky_cameras, Err("the sky is black: no sky light to occlude"));
        let open = GraphOptions { sky_open: true, ..GraphOptions::default() };
        assert!(policy(|s| s.mode = Mode::Gtao, 3, &open).sky_cameras.unwrap_err().contains("nothing"));
        let heavy = GraphOptions { sky_triangles: sky_cameras::MAX_TRIANGLES, ..GraphOptions::default() };
        assert!(policy(|s| s.mode = Mode::Ao, 3, &heavy).sky_cameras.unwrap_err().contains("exceed"));
        assert_eq!(
            policy(|s| s.sky_visibility = false, 3, &GraphOptions::default()).sky_cameras,
            Err("sky_visibility=off")
        );
        assert!(policy(|s| s.mode = Mode::Ssao, 3, &GraphOptions::default()).sky_cameras.is_err());
        let hidden = GraphOptions { wide_view_hidden: true, ..GraphOptions::default() };
        assert!(directional(&policy(|_| {}, 3, &hidden)).wide_view.unwrap_err().contains("frustum"));
    }
}
