//! The table of settings: one row per setting (its key, type, default, parser, the
//! values it accepts, what a change invalidates, and its meaning) from which the
//! `Settings` struct, its `Default`, `Settings::set` and `Settings::get`, the list of
//! keys ([`KNOWN`]), `ssdo settings` and `docs/user/settings.md` are all generated.
//! Adding a setting is one row here plus the code that reads the field.

use super::kinds::{BouncePatch, BounceSource, GtaoQuality, LightSelection, Mode, Output, Samples};
use super::parse::{auto_or, named, off_or, off_when_zero, output, real, seed, switch, whole, SettingText};
use super::Invalidation;

/// One setting as the documentation and `ssdo settings` describe it.
#[derive(Clone, Copy, Debug)]
pub struct SettingDoc {
    /// The name in `--set`, `--sweep` and a scene file's `[settings]`.
    pub key: &'static str,
    /// What `set` accepts.
    pub values: &'static str,
    /// What the setting does.
    pub meaning: &'static str,
    /// What changing it makes the renderer redo.
    pub invalidation: Invalidation,
}

/// The text of a field's value, by the row's `text` function if it has one.
macro_rules! text_of {
    ($value:expr) => {
        SettingText::text($value)
    };
    ($value:expr, $text:expr) => {
        ($text)($value)
    };
}

/// Generates the settings from their rows: `key: Type = default, parse PARSER,
/// [text FORMATTER,] values "what set accepts", redo Nothing|Frame, "meaning";`, with
/// the field's own documentation above the row. `PARSER` is a `fn(key, text) ->
/// Result<Type, String>`, `FORMATTER` a `fn(&Type) -> String` (else `SettingText`).
macro_rules! settings_table {
    ($(
        $(#[$attr:meta])*
        $key:ident: $ty:ty = $default:expr, parse $parse:expr, $(text $text:expr,)? values $values:literal, redo $redo:ident,
            $meaning:literal;
    )*) => {
        /// Every setting of the renderer. `Default` is the report's configuration with
        /// the deficiencies of its conclusion fixed, and what measured best against the
        /// path tracer for its cost (docs/design/algorithm.md, "Evaluation"): 2×4
        /// directions with 8 points each over a radius from the scene (far-field taps
        /// from the depth pyramid), a guard band of 0.1 and a wide view 3 times wider.
        #[derive(Clone, Debug, PartialEq)]
        pub struct Settings {
            $(
                $(#[$attr])*
                #[doc = ""]
                #[doc = concat!("`", stringify!($key), "` (", $values, "): ", $meaning, ".")]
                pub $key: $ty,
            )*
        }

        impl Default for Settings {
            fn default() -> Self {
                Settings { $($key: $default,)* }
            }
        }

        /// Every setting, in the order `--set` lists them and the settings reference shows them.
        pub const KNOWN: &[SettingDoc] = &[
            $(SettingDoc { key: stringify!($key), values: $values, meaning: $meaning, invalidation: Invalidation::$redo },)*
        ];

        impl Settings {
            /// Sets the field of `key` from `value`; None for a key that is no setting.
            pub(super) fn set_field(&mut self, key: &str, value: &str) -> Option<Result<(), String>> {
                match key {
                    $(stringify!($key) => Some(($parse)(key, value).map(|v| self.$key = v)),)*
                    _ => None,
                }
            }

            /// The text of the field of `key`, as `set_field` accepts it.
            pub(super) fn field_text(&self, key: &str) -> Option<String> {
                match key {
                    $(stringify!($key) => Some(text_of!(&self.$key $(, $text)?)),)*
                    _ => None,
                }
            }
        }
    };
}

settings_table! {
    mode: Mode = Mode::Ssdo, parse named, values "ssdo, ssao, ao, gtao, pbr", redo Frame,
        "what shades the frame: `ssdo` (equations 2-4), `ssao` (equation 1, no shadow maps), `ao` (the SSAO kernel occludes the sky's diffuse light only, the lights are shadowed by the same shadow maps as SSDO's), `gtao` (ground-truth AO with a bent normal, the sky's diffuse light looked up at the bent normal times the visibility, the lights through the same shadow maps) or `pbr` (no occlusion)";
    samples: Samples = Samples { phi: 2, theta: 4 }, parse Samples::parse, values "PHIxTHETA, N = PHI·THETA ≤ 2048", redo Frame,
        "samplingPhi × samplingTheta sample directions N, e.g. `4x4` (at most 2048, the array-layer limit)";
    /// r_max: the sampling radius in scene units (SSAO's r_far too); `None` derives it
    /// from the scene alone ([`crate::scene::Scene::auto_radius`]).
    // Radii below 1e-6 vanish against depth precision; above 1e6 every sample leaves
    // the frustum. Both ends still render (tests/extreme.rs).
    radius: Option<f32> = None, parse auto_or(real(1e-6, 1e6)), values "auto, or 1e-6 to 1e6", redo Nothing,
        "r_max (SSAO: r_far) in scene units; `auto`: the scene's mean free path 4V/S (V the volume of its bounds, S the area of its surfaces), the same from every view (`Scene::auto_radius`)";
    /// Geometry-aware blur of L_dir / AO (and of L_ind and shadows).
    blur: bool = true, parse switch, values "on, off", redo Frame,
        "the geometry-aware blur of the DO ratio, L_ind, the shadow factors and AO";
    /// The direct term is L_dir + L_specular (equation 2); off: the unoccluded L_pbr
    /// (the report's key 4).
    directional_occlusion: bool = true, parse switch, values "on, off", redo Frame,
        "the DO term itself; off: L_dir unoccluded (the viewer's key 4)";
    /// Indirect bounce (equation 3).
    bounce: bool = true, parse switch, values "on, off", redo Frame,
        "the indirect bounce of equation 3";
    /// Shadow maps for the shadow-casting lights.
    shadows: bool = true, parse switch, values "on, off", redo Frame,
        "shadow maps for the shadow-casting lights";
    // Off: at the default bias it has nothing to correct (docs/design/algorithm.md,
    // "Shadows"), and it cost the default frame 8.7 %.
    /// The DO correction of Peter Panning (report §1.2.4).
    shadow_correction: bool = false, parse switch, values "on, off", redo Frame,
        "the DO correction of Peter Panning (report §1.2.4): K points between P and P + b·l tested with DO's occluder test; off by default, since with the normal offset the default bias leaves no gap for it to close (the viewer's key 7 switches it)";
    /// Which lights are on.
    lights: LightSelection = LightSelection::All, parse LightSelection::parse, values "all, none, or indices such as 0,2", redo Frame,
        "which of the scene's lights are on";
    /// Seed of the sample-direction pattern.
    seed: u64 = 1, parse seed, values "integer", redo Frame,
        "seed of the random sample pattern";
    /// Side M of the interleaved M×M sample pattern.
    tile: u32 = 4, parse whole(1, 16), values "1 to 16", redo Frame,
        "side M of the interleaved M×M sample pattern";
    /// Depth peeling with the back-face depth (report fig. 5).
    backface: bool = true, parse switch, values "on, off", redo Frame,
        "depth peeling with the back-face depth (report fig. 5)";
    /// The back-face pass draws each mesh's coarse proxy (`scene::proxy`, within 0.1 % of
    /// the mesh's extent) instead of its every triangle.
    backface_proxy: bool = true, parse switch, values "on, off", redo Frame,
        "the back-face pass draws each mesh's coarse proxy (meshoptimizer's simplifier, within 0.1 % of the mesh's extent; meshes over a million triangles are drawn whole)";
    /// Points tested along each DO direction (report §1.2.2, multiple sampling): 1 is
    /// the sample point alone.
    direction_steps: u32 = 8, parse whole(1, 14), values "1 to 14", redo Frame,
        "K points tested along each DO direction (multiple sampling, report §1.2.2); K > 1 stratifies them over the whole radius";
    /// Temporal accumulation: frames blended per pixel at most (reprojected history of
    /// the DO ratio and L_ind; the tile's pattern a lattice that every frame moves within
    /// its strata); 1 is off. A headless render of N > 1 renders N frames of its static
    /// camera.
    accumulate: u32 = 1, parse whole(1, 256), values "1 to 256", redo Frame,
        "temporal accumulation: frames blended per pixel at most (1 is off; the viewer starts with 16); `render` and `eval` render that many frames of the static camera, the view-invariant passes in the first only and the output passes in the last only";
    /// The G-buffer's margin beyond the visible image on each side, as a fraction of
    /// the image height: occluders just outside the view are found.
    guard_band: f32 = 0.1, parse real(0.0, 0.5), values "0 to 0.5", redo Frame,
        "the G-buffer's margin beyond the view on each side, as a fraction of the image height";
    /// One additional camera of the SSDO paper (the report's 1.2.2: occluders outside
    /// the frustum, not implemented there): the tangent of a second, wider view's half
    /// field of view as a multiple of the rendered frame's, from the same eye. Its front
    /// and back depths (layer 1 of the depth pyramid) are where DO looks for an occluder
    /// that projects outside the G-buffer.
    /// 0 is off. 3, the default, reaches one derived radius (the view's height at the
    /// target) beyond every border at the target's distance.
    wide_view: f32 = 3.0, parse off_or(real(1.5, 8.0)), text off_when_zero, values "off, or 1.5 to 8", redo Frame,
        "the additional camera: a second view from the eye whose tan(fov/2) is this many times the frame's, where DO tests the points that fall outside the G-buffer; left out where the scene lies inside the frame's frustum";
    /// World-space sky visibility: DO tests each sky direction against the sky cameras
    /// too, and AO and GTAO multiply by their cosine-weighted visibility (left out where
    /// the sky is black).
    sky_visibility: bool = true, parse switch, values "on, off", redo Frame,
        "world-space sky visibility: each DO direction is open only if the screen-space test and the sky camera nearest it both say so; AO and GTAO multiply by the cameras' cosine-weighted visibility (over as many directions as DO's N); left out where the sky is black, where nothing in the scene rises above its ground, or where the scene's triangles times S² exceed 2²⁶ (fewer `sky_cameras` bring it under)";
    /// Side S of the sky cameras' octahedral grid: S² directions over the sphere.
    sky_cameras: u32 = 16, parse whole(2, 32), values "2 to 32", redo Frame,
        "side S of the sky cameras' octahedral grid: S² orthographic depth views over the whole sphere, drawn once and kept (again after a turn of the main model)";
    /// Texels per side of each sky camera's depth image.
    sky_camera_size: u32 = 256, parse whole(16, 2048), values "16 to 2048", redo Frame,
        "texels per side of each sky camera's depth image (16 bits)";
    /// Distant taps of the occluder test read coarse levels of a depth pyramid
    /// (Scalable Ambient Obscurance); off: every tap at full resolution.
    far_field: bool = true, parse switch, values "on, off", redo Frame,
        "distant taps of the occluder test read a depth pyramid's coarse levels (SAO); off: every tap at full resolution";
    /// The screen-space kernels (DO, the bounce, the shadow result, SSAO) and their blurs
    /// run at half the width and height (a quarter of the pixels, each the top-left pixel
    /// of its 2×2 block), brought back to full resolution by a depth- and normal-aware
    /// upsample.
    half_resolution: bool = true, parse switch, values "on, off", redo Frame,
        "DO, the bounce, the shadow result and SSAO, and their blurs, on half-width, half-height texels (each the top-left pixel of its 2×2 block), brought to full size by a depth- and normal-aware upsample";
    /// Scale of linear radiance before sRGB encoding.
    exposure: f32 = 1.0, parse real(1e-6, 1e6), values "1e-6 to 1e6", redo Nothing,
        "radiance scale before sRGB encoding";
    /// Half-width in pixels of the geometry-aware blur.
    blur_radius: u32 = 4, parse whole(0, 16), values "0 to 16", redo Nothing,
        "the blur's half-width in pixels";
    /// Half-width in pixels of the shadow factors' blur (0 leaves it out). The lights are
    /// points, whose shadows are hard: this blur only smooths the steps of the
    /// half-sized texels and of the shadow map's, and a wider one spreads a penumbra
    /// the path tracer does not have.
    shadow_blur_radius: u32 = 2, parse whole(0, 16), values "0 to 16", redo Frame,
        "the shadow factors' blur half-width in pixels (one half-sized texel at 2): the lights are points with hard shadows, so this blur only smooths the texels' and the shadow map's steps; 0 leaves it out";
    /// Relative depth difference at which the blur weight falls to 1/e.
    blur_depth_sigma: f32 = 0.05, parse real(1e-6, 1e6), values "1e-6 to 1e6", redo Nothing,
        "the blur's tolerance of a tap's distance from the centre's tangent plane, relative to its depth";
    /// Exponent of the blur's normal weight max(0, n·n')^p.
    blur_normal_power: f32 = 8.0, parse real(0.0, 1024.0), values "0 to 1024", redo Nothing,
        "exponent p of the blur's normal weight max(0, n·n′)^p";
    /// Under accumulation: the DO blur's tolerance of a tap's difference in the
    /// accumulated ratio's luminance, in standard deviations of the centre's
    /// accumulated mean (SVGF's σ_l; 0: luminance is ignored).
    blur_variance_sigma: f32 = 4.0, parse real(0.0, 1e6), values "0 to 1e6", redo Nothing,
        "with `accumulate` > 1: the DO blur's tolerance of a tap's luminance difference, in standard deviations of the accumulated mean, its variance averaged over the 3 × 3 texels around the centre (SVGF's σ_l); 0 blurs by geometry alone";
    /// SSAO: how far occluders move along the view direction (fraction of the radius).
    ssao_offset: f32 = 0.1, parse real(0.0, 10.0), values "0 to 10", redo Nothing,
        "SSAO's view-direction offset of the occluder spheres, as a fraction of the radius";
    /// A_s of equation 3 when `bounce_patch` is `fixed`: the area a sender pixel stands
    /// for, in scene units².
    bounce_area: f32 = 0.25, parse real(0.0, 1e6), values "0 to 1e6", redo Nothing,
        "A_s of equation 3 with `bounce_patch=fixed`, in scene units²";
    /// What one occluded sample's sender stands for in equation 3.
    bounce_patch: BouncePatch = BouncePatch::Disc, parse named, values "disc, solid_angle, fixed", redo Nothing,
        "what an occluded sample's sender stands for in equation 3: `disc` (A_s = π r_max² / N, so the bounce follows the radius), `solid_angle` (Δω = 2π/N per sample), `fixed` (the report's A_s = `bounce_area`)";
    /// Bounce reads the sender's raw or blurred L_dir.
    bounce_source: BounceSource = BounceSource::Raw, parse named, values "raw, blurred", redo Frame,
        "which L_dir of the sender the bounce reads";
    /// Bounce reads a raw sender's L_dir from the mip level of the area its sample's
    /// solid angle covers there (prefiltered radiance) instead of the sender's texel.
    bounce_prefilter: bool = true, parse switch, values "on, off", redo Frame,
        "a raw sender's L_dir averaged over the area its sample's solid angle covers there (a mip level of L_dir, one stochastic trilinear lookup) instead of its texel";
    /// bias_min of §2.2.5, in shadow-map depth units (distance / light range).
    shadow_bias_min: f32 = 0.0005, parse real(0.0, 1.0), values "0 to 1", redo Nothing,
        "bias_min of the shadow test (report §2.2.5), in units of the light's range";
    /// Scale of the slope term patchSize·0.5·tan α of §2.2.5 (0: bias_min alone).
    shadow_slope_bias: f32 = 1.0, parse real(0.0, 100.0), values "0 to 100", redo Nothing,
        "factor on the slope term patchSize·0.5·tan α of the shadow bias (0: bias_min alone)";
    /// Normal offset of the shadow lookup, in shadow-map texels at the receiver (times
    /// sin α); 0 leaves the report's slope bias alone.
    shadow_normal_offset: f32 = 1.5, parse real(0.0, 8.0), values "0 to 8", redo Nothing,
        "the shadow lookup moves off the surface along its normal by this many shadow-map texels (their world size at the receiver) × sin α; 0 is the report's slope bias alone";
    /// Side in texels of each cube-map face.
    shadow_map_size: u32 = 512, parse whole(16, 4096), values "16 to 4096", redo Frame,
        "side of each cube-map face in texels";
    /// Keep the shadow maps across frames and draw them again only when what they show
    /// may have changed (a rebuild, a turn of the main model): a static scene's lights
    /// cost their maps once.
    shadow_cache: bool = true, parse switch, values "on, off", redo Frame,
        "keep the shadow maps across frames; draw them again only after a rebuild or a turn of the main model";
    /// K: samples of the DO shadow correction between P and P + b·l.
    shadow_samples: u32 = 4, parse whole(1, 32), values "1 to 32", redo Nothing,
        "K, the samples of the DO shadow correction between P and P + b·l";
    /// The buffer shown (the report's test rendering); `final` is the frame.
    output: Output = Output::Final, parse output, values "a name from `ssdo render --list-outputs`", redo Frame,
        "the buffer shown (the report's test rendering); `final` is the frame";
    /// Rotation of the scene's main model about its vertical axis, in degrees.
    main_rotation: f32 = 0.0, parse real(-1e6, 1e6), values "degrees, -1e6 to 1e6", redo Nothing,
        "rotation of the scene's main model about its vertical axis";
    /// The GGX lobes of every surface; off: the Lambertian terms alone (each surface's F0
    /// taken as 0), what `ssdo eval` compares with the path tracer's Lambertian references.
    specular: bool = true, parse switch, values "on, off", redo Nothing,
        "the GGX lobes of every surface (lights and sky); off renders the Lambertian terms alone (every F0 taken as 0), as `ssdo eval` does: the path tracer's references are Lambertian";
    /// The ablation of DO's directional part: the DO pass's mean visibility as scalar AO
    /// on the sky's diffuse light instead of the per-direction sum of equation 2.
    do_scalar: bool = false, parse switch, values "on, off", redo Frame,
        "the ablation of DO's directional part: the DO pass's mean visibility (the same taps, their directions thrown away) as scalar AO on the sky's diffuse light, the lights' terms as in AO mode, instead of equation 2's per-direction sum";
    /// GTAO's slices and steps per side.
    gtao_quality: GtaoQuality = GtaoQuality::High, parse named, values "low, medium, high, ultra", redo Frame,
        "GTAO's slices × steps per side, XeGTAO's presets: 1×2, 2×2, 3×3, 9×3";
    /// GTAO: the fraction of the radius over which an occluder's weight falls to 0
    /// towards the radius (XeGTAO's falloff range).
    gtao_falloff: f32 = 0.615, parse real(0.01, 1.0), values "0.01 to 1", redo Nothing,
        "GTAO: the fraction of the radius, ending at the radius, over which an occluder's weight falls to 0 (XeGTAO's falloff range)";
    /// GTAO's thin-occluder compensation: an occluder's depth difference counts this
    /// much more in its distance falloff, so that thin objects occlude less (XeGTAO's).
    gtao_thickness: f32 = 0.0, parse real(0.0, 4.0), values "0 to 4", redo Nothing,
        "GTAO's thin-occluder compensation: an occluder's depth difference counts 1 + this much in its distance falloff, so that thin objects occlude less (XeGTAO's; 0 is off)";
    /// GTAO's multi-bounce fit (Jimenez et al. 2016): the visibility raised towards 1
    /// by the surface's albedo, standing for the light the occluders reflect.
    gtao_multibounce: bool = false, parse switch, values "on, off", redo Frame,
        "GTAO's multi-bounce fit (Jimenez et al. 2016): the visibility raised towards 1 by the surface's albedo, standing for light the occluders reflect";
}
