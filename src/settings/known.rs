//! The table of settings: each key's accepted values and meaning, which keys are read
//! at record time, and the references generated from them (`ssdo settings`,
//! `docs/user/settings.md`).

use super::{invalidation_of, Invalidation, Settings};

/// One setting as the documentation and `ssdo settings` describe it.
#[derive(Clone, Copy, Debug)]
pub struct SettingDoc {
    /// The name in `--set`, `--sweep` and a scene file's `[settings]`.
    pub key: &'static str,
    /// What `set` accepts.
    pub values: &'static str,
    /// What the setting does.
    pub meaning: &'static str,
}

const fn doc(key: &'static str, values: &'static str, meaning: &'static str) -> SettingDoc {
    SettingDoc { key, values, meaning }
}

/// Every setting, in the order `--set` lists them and the settings reference shows them.
pub const KNOWN: &[SettingDoc] = &[
    doc("mode", "ssdo, ssao, ao, gtao, pbr", "what shades the frame: `ssdo` (equations 2-4), `ssao` (equation 1, no shadow maps), `ao` (the SSAO kernel occludes the sky's diffuse light only, the lights are shadowed by the same shadow maps as SSDO's), `gtao` (ground-truth AO with a bent normal, the sky's diffuse light looked up at the bent normal times the visibility, the lights through the same shadow maps) or `pbr` (no occlusion)"),
    doc("samples", "PHIxTHETA, N = PHI·THETA ≤ 2048", "samplingPhi × samplingTheta sample directions N, e.g. `4x4` (at most 2048, the array-layer limit)"),
    doc("radius", "auto, or 1e-6 to 1e6", "r_max (SSAO: r_far) in scene units; `auto`: the scene's mean free path 4V/S (V the volume of its bounds, S the area of its surfaces), the same from every view (`Scene::auto_radius`)"),
    doc("blur", "on, off", "the geometry-aware blur of the DO ratio, L_ind, the shadow factors and AO"),
    doc("directional_occlusion", "on, off", "the DO term itself; off: L_dir unoccluded (the viewer's key 4)"),
    doc("bounce", "on, off", "the indirect bounce of equation 3"),
    doc("shadows", "on, off", "shadow maps for the shadow-casting lights"),
    doc("shadow_correction", "on, off", "the DO correction of Peter Panning (report §1.2.4): K points between P and P + b·l tested with DO's occluder test; off by default, since with the normal offset the default bias leaves no gap for it to close (the viewer's key 7 switches it)"),
    doc("lights", "all, none, or indices such as 0,2", "which of the scene's lights are on"),
    doc("seed", "integer", "seed of the random sample pattern"),
    doc("tile", "1 to 16", "side M of the interleaved M×M sample pattern"),
    doc("backface", "on, off", "depth peeling with the back-face depth (report fig. 5)"),
    doc("backface_proxy", "on, off", "the back-face pass draws each mesh's coarse proxy (meshoptimizer's simplifier, within 0.1 % of the mesh's extent; meshes over a million triangles are drawn whole)"),
    doc("direction_steps", "1 to 14", "K points tested along each DO direction (multiple sampling, report §1.2.2); K > 1 stratifies them over the whole radius"),
    doc("accumulate", "1 to 256", "temporal accumulation: frames blended per pixel at most (1 is off; the viewer starts with 16); `render` and `eval` render that many frames of the static camera, the view-invariant passes in the first only and the output passes in the last only"),
    doc("guard_band", "0 to 0.5", "the G-buffer's margin beyond the view on each side, as a fraction of the image height"),
    doc("wide_view", "off, or 1.5 to 8", "the additional camera: a second view from the eye whose tan(fov/2) is this many times the frame's, where DO tests the points that fall outside the G-buffer; left out where the scene lies inside the frame's frustum"),
    doc("sky_visibility", "on, off", "world-space sky visibility: each DO direction is open only if the screen-space test and the sky camera nearest it both say so; AO and GTAO multiply by the cameras' cosine-weighted visibility (over as many directions as DO's N); left out where the sky is black, where nothing in the scene rises above its ground, or where the scene's triangles times S² exceed 2²⁶ (fewer `sky_cameras` bring it under)"),
    doc("sky_cameras", "2 to 32", "side S of the sky cameras' octahedral grid: S² orthographic depth views over the whole sphere, drawn once and kept (again after a turn of the main model)"),
    doc("sky_camera_size", "16 to 2048", "texels per side of each sky camera's depth image (16 bits)"),
    doc("far_field", "on, off", "distant taps of the occluder test read a depth pyramid's coarse levels (SAO); off: every tap at full resolution"),
    doc("half_resolution", "on, off", "DO, the bounce, the shadow result and SSAO, and their blurs, on half-width, half-height texels (each the top-left pixel of its 2×2 block), brought to full size by a depth- and normal-aware upsample"),
    doc("exposure", "1e-6 to 1e6", "radiance scale before sRGB encoding"),
    doc("blur_radius", "0 to 16", "the blur's half-width in pixels"),
    doc("shadow_blur_radius", "0 to 16", "the shadow factors' blur half-width in pixels (one half-sized texel at 2): the lights are points with hard shadows, so this blur only smooths the texels' and the shadow map's steps; 0 leaves it out"),
    doc("blur_depth_sigma", "1e-6 to 1e6", "the blur's tolerance of a tap's distance from the centre's tangent plane, relative to its depth"),
    doc("blur_normal_power", "0 to 1024", "exponent p of the blur's normal weight max(0, n·n′)^p"),
    doc("blur_variance_sigma", "0 to 1e6", "with `accumulate` > 1: the DO blur's tolerance of a tap's luminance difference, in standard deviations of the accumulated mean, its variance averaged over the 3 × 3 texels around the centre (SVGF's σ_l); 0 blurs by geometry alone"),
    doc("ssao_offset", "0 to 10", "SSAO's view-direction offset of the occluder spheres, as a fraction of the radius"),
    doc("bounce_area", "0 to 1e6", "A_s of equation 3 with `bounce_patch=fixed`, in scene units²"),
    doc("bounce_patch", "disc, solid_angle, fixed", "what an occluded sample's sender stands for in equation 3: `disc` (A_s = π r_max² / N, so the bounce follows the radius), `solid_angle` (Δω = 2π/N per sample), `fixed` (the report's A_s = `bounce_area`)"),
    doc("bounce_source", "raw, blurred", "which L_dir of the sender the bounce reads"),
    doc("bounce_prefilter", "on, off", "a raw sender's L_dir averaged over the area its sample's solid angle covers there (a mip level of L_dir, one stochastic trilinear lookup) instead of its texel"),
    doc("shadow_bias_min", "0 to 1", "bias_min of the shadow test (report §2.2.5), in units of the light's range"),
    doc("shadow_slope_bias", "0 to 100", "factor on the slope term patchSize·0.5·tan α of the shadow bias (0: bias_min alone)"),
    doc("shadow_normal_offset", "0 to 8", "the shadow lookup moves off the surface along its normal by this many shadow-map texels (their world size at the receiver) × sin α; 0 is the report's slope bias alone"),
    doc("shadow_map_size", "16 to 4096", "side of each cube-map face in texels"),
    doc("shadow_cache", "on, off", "keep the shadow maps across frames; draw them again only after a rebuild or a turn of the main model"),
    doc("shadow_samples", "1 to 32", "K, the samples of the DO shadow correction between P and P + b·l"),
    doc("output", "a name from `ssdo render --list-outputs`", "the buffer shown (the report's test rendering); `final` is the frame"),
    doc("main_rotation", "degrees, -1e6 to 1e6", "rotation of the scene's main model about its vertical axis"),
    doc("specular", "on, off", "the GGX lobes of every surface (lights and sky); off renders the Lambertian terms alone (every F0 taken as 0), as `ssdo eval` does: the path tracer's references are Lambertian"),
    doc("do_scalar", "on, off", "the ablation of DO's directional part: the DO pass's mean visibility (the same taps, their directions thrown away) as scalar AO on the sky's diffuse light, the lights' terms as in AO mode, instead of equation 2's per-direction sum"),
    doc("gtao_quality", "low, medium, high, ultra", "GTAO's slices × steps per side, XeGTAO's presets: 1×2, 2×2, 3×3, 9×3"),
    doc("gtao_falloff", "0.01 to 1", "GTAO: the fraction of the radius, ending at the radius, over which an occluder's weight falls to 0 (XeGTAO's falloff range)"),
    doc("gtao_thickness", "0 to 4", "GTAO's thin-occluder compensation: an occluder's depth difference counts 1 + this much in its distance falloff, so that thin objects occlude less (XeGTAO's; 0 is off)"),
    doc("gtao_multibounce", "on, off", "GTAO's multi-bounce fit (Jimenez et al. 2016): the visibility raised towards 1 by the surface's albedo, standing for light the occluders reflect"),
];

/// The settings the renderer reads when it records a frame (uniforms and push
/// constants): changing one allocates and builds nothing.
pub const RECORD_TIME: &[&str] = &[
    "radius",
    "exposure",
    "blur_radius",
    "blur_depth_sigma",
    "blur_normal_power",
    "blur_variance_sigma",
    "ssao_offset",
    "bounce_area",
    "bounce_patch",
    "shadow_bias_min",
    "shadow_slope_bias",
    "shadow_normal_offset",
    "shadow_samples",
    "main_rotation",
    "gtao_falloff",
    "gtao_thickness",
    "specular",
];

/// What a change of `key` redoes, in words.
fn changing(key: &str) -> &'static str {
    match invalidation_of(key) {
        Invalidation::Nothing => "nothing (read when a frame is recorded)",
        Invalidation::Frame => "the frame (images that still fit are reused)",
    }
}

/// A table cell: `|` would end the cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The settings reference in Markdown: `docs/user/settings.md` is this text
/// (`ssdo settings --markdown`), and a test holds the file to it.
pub fn reference_markdown() -> String {
    let defaults = Settings::default();
    let mut out = String::new();
    out.push_str("<!-- Generated by `ssdo settings --markdown` from src/settings/known.rs: edit that table, not this file. -->\n");
    out.push_str("# Settings\n\n");
    out.push_str(
        "The same keys work in a scene file's `[settings]` table, in `--set key=value` and in \
         `--sweep key=v1,v2` (every command), and `ssdo settings` lists them. Booleans take `on` or \
         `off` (also `true`/`false`, `yes`/`no`, `1`/`0`). An unknown key is an error that lists the \
         known ones. \"Changing it redoes\" says what the renderer rebuilds when the value changes \
         between frames (the viewer's keys, `bench --sweep`): a record-time setting is a uniform or \
         a push constant and allocates nothing.\n\n",
    );
    out.push_str("| key | values | default | meaning | changing it redoes |\n");
    out.push_str("| --- | --- | --- | --- | --- |\n");
    for d in KNOWN {
        let default = defaults.get(d.key).unwrap_or_default();
        out.push_str(&format!(
            "| `{}` | {} | `{}` | {} | {} |\n",
            d.key,
            cell(d.values),
            cell(&default),
            cell(d.meaning),
            changing(d.key)
        ));
    }
    out
}

/// The plain listing `ssdo settings` prints: key, default and accepted values, then the
/// meaning.
pub fn listing() -> String {
    let defaults = Settings::default();
    let width = KNOWN.iter().map(|d| d.key.len()).max().unwrap_or(0);
    let mut out = String::new();
    for d in KNOWN {
        let default = defaults.get(d.key).unwrap_or_default();
        out.push_str(&format!("{:width$}  = {default}  ({})\n", d.key, d.values));
        out.push_str(&format!("{:width$}    {}\n", "", d.meaning));
    }
    out
}
