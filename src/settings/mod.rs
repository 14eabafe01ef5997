//! Renderer settings: the same names in a scene file's `[settings]` table and in `--set`.

mod kinds;
mod known;
mod parse;
mod values;

use std::fmt;

pub use self::kinds::{BouncePatch, BounceSource, GtaoQuality, LightSelection, Mode, Output};
pub use self::known::{listing, reference_markdown, SettingDoc, KNOWN, RECORD_TIME};
pub use self::parse::parse_samples;
use self::parse::{parse_bool, parse_f32, parse_u32};
pub use self::values::{kind_of, ValueKind};

/// Every setting of the renderer. `Default` is the report's configuration with the
/// deficiencies of its conclusion fixed, and what measured best against the path
/// tracer for its cost (docs/design/algorithm.md, "Evaluation"): 2×4 directions with 8 points each over a
/// radius from the scene (far-field taps from the depth pyramid), a guard band of 0.1
/// and a wide view 3 times wider.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub mode: Mode,
    /// samplingPhi: strata in elevation.
    pub samples_phi: u32,
    /// samplingTheta: strata in azimuth.
    pub samples_theta: u32,
    /// r_max: the sampling radius in scene units (SSAO's r_far too); `None` derives it
    /// from the scene alone ([`crate::scene::Scene::auto_radius`]).
    pub radius: Option<f32>,
    /// Geometry-aware blur of L_dir / AO (and of L_ind and shadows).
    pub blur: bool,
    /// The direct term is L_dir + L_specular (equation 2); off: the unoccluded L_pbr
    /// (the report's key 4).
    pub directional_occlusion: bool,
    /// Indirect bounce (equation 3).
    pub bounce: bool,
    /// Shadow maps for the shadow-casting lights.
    pub shadows: bool,
    /// The DO correction of Peter Panning (report §1.2.4).
    pub shadow_correction: bool,
    /// Which lights are on.
    pub lights: LightSelection,
    /// Seed of the sample-direction pattern.
    pub seed: u64,
    /// Side M of the interleaved M×M sample pattern.
    pub tile: u32,
    /// Depth peeling with the back-face depth (report fig. 5).
    pub backface: bool,
    /// The back-face pass draws each mesh's coarse proxy (`scene::proxy`, within 0.1 % of
    /// the mesh's extent) instead of its every triangle.
    pub backface_proxy: bool,
    /// Points tested along each DO direction (report §1.2.2, multiple sampling): 1 is
    /// the sample point alone.
    pub direction_steps: u32,
    /// Distant taps of the occluder test read coarse levels of a depth pyramid
    /// (Scalable Ambient Obscurance); off: every tap at full resolution.
    pub far_field: bool,
    /// The screen-space kernels (DO, the bounce, the shadow result, SSAO) and their blurs
    /// run at half the width and height (a quarter of the pixels, each the top-left pixel
    /// of its 2×2 block), brought back to full resolution by a depth- and normal-aware
    /// upsample.
    pub half_resolution: bool,
    /// The G-buffer's margin beyond the visible image on each side, as a fraction of
    /// the image height: occluders just outside the view are found.
    pub guard_band: f32,
    /// One additional camera of the SSDO paper (the report's 1.2.2: occluders outside
    /// the frustum, not implemented there): the tangent of a second, wider view's half
    /// field of view as a multiple of the rendered frame's, from the same eye. Its front
    /// and back depths (layer 1 of the depth pyramid) are where DO looks for an occluder
    /// that projects outside the G-buffer.
    /// 0 is off. 3, the default, reaches one derived radius (the view's height at the
    /// target) beyond every border at the target's distance.
    pub wide_view: f32,
    /// World-space sky visibility: DO tests each sky direction against the sky cameras
    /// too, and AO and GTAO multiply by their cosine-weighted visibility (left out where
    /// the sky is black).
    pub sky_visibility: bool,
    /// Side S of the sky cameras' octahedral grid: S² directions over the sphere.
    pub sky_cameras: u32,
    /// Texels per side of each sky camera's depth image.
    pub sky_camera_size: u32,
    /// Temporal accumulation: frames blended per pixel at most (reprojected history of
    /// the DO ratio and L_ind; the tile's pattern a lattice that every frame moves within
    /// its strata); 1 is off. A headless render of N > 1 renders N frames of its static
    /// camera.
    pub accumulate: u32,
    /// Scale of linear radiance before sRGB encoding.
    pub exposure: f32,
    /// Half-width in pixels of the geometry-aware blur.
    pub blur_radius: u32,
    /// Half-width in pixels of the shadow factors' blur (0 leaves it out). The lights are
    /// points, whose shadows are hard: this blur only smooths the steps of the
    /// half-sized texels and of the shadow map's, and a wider one spreads a penumbra
    /// the path tracer does not have.
    pub shadow_blur_radius: u32,
    /// Relative depth difference at which the blur weight falls to 1/e.
    pub blur_depth_sigma: f32,
    /// Exponent of the blur's normal weight max(0, n·n')^p.
    pub blur_normal_power: f32,
    /// Under accumulation: the DO blur's tolerance of a tap's difference in the
    /// accumulated ratio's luminance, in standard deviations of the centre's
    /// accumulated mean (SVGF's σ_l; 0: luminance is ignored).
    pub blur_variance_sigma: f32,
    /// SSAO: how far occluders move along the view direction (fraction of the radius).
    pub ssao_offset: f32,
    /// A_s of equation 3 when `bounce_patch` is `fixed`: the area a sender pixel stands
    /// for, in scene units².
    pub bounce_area: f32,
    /// What one occluded sample's sender stands for in equation 3.
    pub bounce_patch: BouncePatch,
    /// Bounce reads the sender's raw or blurred L_dir.
    pub bounce_source: BounceSource,
    /// Bounce reads a raw sender's L_dir from the mip level of the area its sample's
    /// solid angle covers there (prefiltered radiance) instead of the sender's texel.
    pub bounce_prefilter: bool,
    /// bias_min of §2.2.5, in shadow-map depth units (distance / light range).
    pub shadow_bias_min: f32,
    /// Scale of the slope term patchSize·0.5·tan α of §2.2.5 (0: bias_min alone).
    pub shadow_slope_bias: f32,
    /// Normal offset of the shadow lookup, in shadow-map texels at the receiver (times
    /// sin α); 0 leaves the report's slope bias alone.
    pub shadow_normal_offset: f32,
    /// Side in texels of each cube-map face.
    pub shadow_map_size: u32,
    /// Keep the shadow maps across frames and draw them again only when what they show
    /// may have changed (a rebuild, a turn of the main model): a static scene's lights
    /// cost their maps once.
    pub shadow_cache: bool,
    /// K: samples of the DO shadow correction between P and P + b·l.
    pub shadow_samples: u32,
    /// The buffer shown (the report's test rendering); `final` is the frame.
    pub output: Output,
    /// Rotation of the scene's main model about its vertical axis, in degrees.
    pub main_rotation: f32,
    /// The GGX lobes of every surface; off: the Lambertian terms alone (each surface's F0
    /// taken as 0), what `ssdo eval` compares with the path tracer's Lambertian references.
    pub specular: bool,
    /// The ablation of DO's directional part: the DO pass's mean visibility as scalar AO
    /// on the sky's diffuse light instead of the per-direction sum of equation 2.
    pub do_scalar: bool,
    /// GTAO's slices and steps per side.
    pub gtao_quality: GtaoQuality,
    /// GTAO: the fraction of the radius over which an occluder's weight falls to 0
    /// towards the radius (XeGTAO's falloff range).
    pub gtao_falloff: f32,
    /// GTAO's thin-occluder compensation: an occluder's depth difference counts this
    /// much more in its distance falloff, so that thin objects occlude less (XeGTAO's).
    pub gtao_thickness: f32,
    /// GTAO's multi-bounce fit (Jimenez et al. 2016): the visibility raised towards 1
    /// by the surface's albedo, standing for the light the occluders reflect.
    pub gtao_multibounce: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            mode: Mode::Ssdo,
            samples_phi: 2,
            samples_theta: 4,
            radius: None,
            blur: true,
            directional_occlusion: true,
            bounce: true,
            shadows: true,
            // Off: at the default bias it has nothing to correct (docs/design/algorithm.md,
            // "Shadows"), and it cost the default frame 8.7 %.
            shadow_correction: false,
            lights: LightSelection::All,
            seed: 1,
            tile: 4,
            backface: true,
            backface_proxy: true,
            direction_steps: 8,
            far_field: true,
            half_resolution: true,
            guard_band: 0.1,
            wide_view: 3.0,
            sky_visibility: true,
            sky_cameras: 16,
            sky_camera_size: 256,
            accumulate: 1,
            exposure: 1.0,
            blur_radius: 4,
            shadow_blur_radius: 2,
            blur_depth_sigma: 0.05,
            blur_variance_sigma: 4.0,
            blur_normal_power: 8.0,
            ssao_offset: 0.1,
            bounce_area: 0.25,
            bounce_patch: BouncePatch::Disc,
            bounce_source: BounceSource::Raw,
            bounce_prefilter: true,
            shadow_bias_min: 0.0005,
            shadow_slope_bias: 1.0,
            shadow_normal_offset: 1.5,
            shadow_map_size: 512,
            shadow_cache: true,
            shadow_samples: 4,
            output: Output::Final,
            main_rotation: 0.0,
            specular: true,
            do_scalar: false,
            gtao_quality: GtaoQuality::High,
            gtao_falloff: 0.615,
            gtao_thickness: 0.0,
            gtao_multibounce: false,
        }
    }
}

/// What changing a setting makes the renderer redo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invalidation {
    /// Nothing: the value is a uniform or push constant read when a frame is recorded.
    Nothing,
    /// The frame: its plan, pipelines or images depend on the value (images that still
    /// fit are reused).
    Frame,
}

/// What changing `key` invalidates.
pub fn invalidation_of(key: &str) -> Invalidation {
    if RECORD_TIME.contains(&key) {
        Invalidation::Nothing
    } else {
        Invalidation::Frame
    }
}

/// The most sample directions: one layer each in the direction array.
pub const MAX_SAMPLES: u32 = 2048;

impl Settings {
    /// Sets `key` from its textual value. Unknown keys list the known ones.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        let key = key.trim();
        match key {
            "mode" => {
                self.mode = match value.trim().to_ascii_lowercase().as_str() {
                    "ssdo" => Mode::Ssdo,
                    "ssao" => Mode::Ssao,
                    "ao" => Mode::Ao,
                    "pbr" => Mode::Pbr,
                    "gtao" => Mode::Gtao,
                    other => return Err(format!("mode: expected ssdo, ssao, ao, gtao or pbr, got \"{other}\"")),
                }
            }
            "samples" => (self.samples_phi, self.samples_theta) = parse_samples(value)?,
            // Radii below 1e-6 vanish against depth precision; above 1e6 every sample
            // leaves the frustum. Both ends still render (tests/extreme.rs).
            "radius" => {
                self.radius = if value.trim() == "auto" { None } else { Some(parse_f32(key, value, 1e-6, 1e6)?) }
            }
            "blur" => self.blur = parse_bool(key, value)?,
            "directional_occlusion" => self.directional_occlusion = parse_bool(key, value)?,
            "bounce" => self.bounce = parse_bool(key, value)?,
            "shadows" => self.shadows = parse_bool(key, value)?,
            "shadow_correction" => self.shadow_correction = parse_bool(key, value)?,
            "bounce_prefilter" => self.bounce_prefilter = parse_bool(key, value)?,
            "lights" => {
                let v = value.trim().to_ascii_lowercase();
                self.lights = match v.as_str() {
                    "all" => LightSelection::All,
                    "none" | "" => LightSelection::Only(Vec::new()),
                    list => {
                        let mut out = Vec::new();
                        for part in list.split(',') {
                            let i: usize = part.trim().parse().map_err(|_| {
                                format!("lights: \"{part}\" is not a light index (expected all, none or e.g. 0,2)")
                            })?;
                            out.push(i);
                        }
                        out.sort_unstable();
                        out.dedup();
                        LightSelection::Only(out)
                    }
                }
            }
            "seed" => {
                self.seed =
                    value.trim().parse().map_err(|_| format!("seed: expected a whole number, got \"{value}\""))?
            }
            "tile" => self.tile = parse_u32(key, value, 1, 16)?,
            "backface" => self.backface = parse_bool(key, value)?,
            "backface_proxy" => self.backface_proxy = parse_bool(key, value)?,
            "direction_steps" => self.direction_steps = parse_u32(key, value, 1, 14)?,
            "far_field" => self.far_field = parse_bool(key, value)?,
            "half_resolution" => self.half_resolution = parse_bool(key, value)?,
            "guard_band" => self.guard_band = parse_f32(key, value, 0.0, 0.5)?,
            "wide_view" => {
                self.wide_view = match value.trim() {
                    "off" | "0" => 0.0,
                    v => parse_f32(key, v, 1.5, 8.0)?,
                }
            }
            "sky_visibility" => self.sky_visibility = parse_bool(key, value)?,
            "sky_cameras" => self.sky_cameras = parse_u32(key, value, 2, 32)?,
            "sky_camera_size" => self.sky_camera_size = parse_u32(key, value, 16, 2048)?,
            "accumulate" => self.accumulate = parse_u32(key, value, 1, 256)?,
            "exposure" => self.exposure = parse_f32(key, value, 1e-6, 1e6)?,
            "blur_radius" => self.blur_radius = parse_u32(key, value, 0, 16)?,
            "shadow_blur_radius" => self.shadow_blur_radius = parse_u32(key, value, 0, 16)?,
            "blur_depth_sigma" => self.blur_depth_sigma = parse_f32(key, value, 1e-6, 1e6)?,
            "blur_normal_power" => self.blur_normal_power = parse_f32(key, value, 0.0, 1024.0)?,
            "blur_variance_sigma" => self.blur_variance_sigma = parse_f32(key, value, 0.0, 1e6)?,
            "ssao_offset" => self.ssao_offset = parse_f32(key, value, 0.0, 10.0)?,
            "bounce_area" => self.bounce_area = parse_f32(key, value, 0.0, 1e6)?,
            "bounce_patch" => {
                self.bounce_patch = match value.trim().to_ascii_lowercase().as_str() {
                    "solid_angle" => BouncePatch::SolidAngle,
                    "disc" => BouncePatch::Disc,
                    "fixed" => BouncePatch::Fixed,
                    other => return Err(format!("bounce_patch: expected solid_angle, disc or fixed, got \"{other}\"")),
                }
            }
            "bounce_source" => {
                self.bounce_source = match value.trim().to_ascii_lowercase().as_str() {
                    "raw" => BounceSource::Raw,
                    "blurred" => BounceSource::Blurred,
                    other => return Err(format!("bounce_source: expected raw or blurred, got \"{other}\"")),
                }
            }
            "shadow_bias_min" => self.shadow_bias_min = parse_f32(key, value, 0.0, 1.0)?,
            "shadow_slope_bias" => self.shadow_slope_bias = parse_f32(key, value, 0.0, 100.0)?,
            "shadow_normal_offset" => self.shadow_normal_offset = parse_f32(key, value, 0.0, 8.0)?,
            "shadow_map_size" => self.shadow_map_size = parse_u32(key, value, 16, 4096)?,
            "shadow_cache" => self.shadow_cache = parse_bool(key, value)?,
            "shadow_samples" => self.shadow_samples = parse_u32(key, value, 1, 32)?,
            "output" => {
                let name = value.trim();
                self.output = Output::from_name(name).ok_or_else(|| {
                    let names: Vec<&str> = Output::ALL.iter().map(|o| o.name()).collect();
                    format!("unknown output \"{name}\"; outputs: {}", names.join(", "))
                })?;
            }
            "main_rotation" => self.main_rotation = parse_f32(key, value, -1e6, 1e6)?,
            "gtao_quality" => {
                self.gtao_quality = match value.trim().to_ascii_lowercase().as_str() {
                    "low" => GtaoQuality::Low,
                    "medium" => GtaoQuality::Medium,
                    "high" => GtaoQuality::High,
                    "ultra" => GtaoQuality::Ultra,
                    other => return Err(format!("gtao_quality: expected low, medium, high or ultra, got \"{other}\"")),
                }
            }
            "gtao_falloff" => self.gtao_falloff = parse_f32(key, value, 0.01, 1.0)?,
            "gtao_thickness" => self.gtao_thickness = parse_f32(key, value, 0.0, 4.0)?,
            "gtao_multibounce" => self.gtao_multibounce = parse_bool(key, value)?,
            "do_scalar" => self.do_scalar = parse_bool(key, value)?,
            "specular" => self.specular = parse_bool(key, value)?,
            _ => {
                let known: Vec<&str> = KNOWN.iter().map(|d| d.key).collect();
                return Err(format!("unknown setting \"{key}\"; known settings: {}", known.join(", ")));
            }
        }
        Ok(())
    }

    /// Applies `key=value`.
    pub fn apply(&mut self, assignment: &str) -> Result<(), String> {
        let (key, value) =
            assignment.split_once('=').ok_or_else(|| format!("--set expects key=value, got \"{assignment}\""))?;
        self.set(key, value)
    }

    /// What going from these settings to `new` invalidates: the most any changed key does.
    pub fn invalidation(&self, new: &Settings) -> Invalidation {
        let changed = KNOWN.iter().map(|d| d.key).filter(|k| self.get(k) != new.get(k));
        if changed.map(invalidation_of).any(|i| i == Invalidation::Frame) {
            Invalidation::Frame
        } else {
            Invalidation::Nothing
        }
    }

    /// Total number of sample directions N.
    pub fn sample_count(&self) -> u32 {
        self.samples_phi * self.samples_theta
    }

    /// The textual value of `key`, as `set` accepts it.
    pub fn get(&self, key: &str) -> Option<String> {
        let onoff = |b: bool| if b { "on" } else { "off" }.to_string();
        Some(match key {
            "mode" => self.mode.name().into(),
            "samples" => format!("{}x{}", self.samples_phi, self.samples_theta),
            "radius" => self.radius.map_or_else(|| "auto".to_string(), |r| r.to_string()),
            "blur" => onoff(self.blur),
            "directional_occlusion" => onoff(self.directional_occlusion),
            "bounce" => onoff(self.bounce),
            "shadows" => onoff(self.shadows),
            "shadow_correction" => onoff(self.shadow_correction),
            "bounce_prefilter" => onoff(self.bounce_prefilter),
            "lights" => match &self.lights {
                LightSelection::All => "all".into(),
                LightSelection::Only(v) if v.is_empty() => "none".into(),
                LightSelection::Only(v) => v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(","),
            },
            "seed" => self.seed.to_string(),
            "tile" => self.tile.to_string(),
            "backface" => onoff(self.backface),
            "backface_proxy" => onoff(self.backface_proxy),
            "direction_steps" => self.direction_steps.to_string(),
            "far_field" => onoff(self.far_field),
            "half_resolution" => onoff(self.half_resolution),
            "guard_band" => self.guard_band.to_string(),
            "wide_view" => {
                if self.wide_view > 0.0 {
                    self.wide_view.to_string()
                } else {
                    "off".into()
                }
            }
            "sky_visibility" => onoff(self.sky_visibility),
            "sky_cameras" => self.sky_cameras.to_string(),
            "sky_camera_size" => self.sky_camera_size.to_string(),
            "accumulate" => self.accumulate.to_string(),
            "exposure" => self.exposure.to_string(),
            "blur_radius" => self.blur_radius.to_string(),
            "shadow_blur_radius" => self.shadow_blur_radius.to_string(),
            "blur_depth_sigma" => self.blur_depth_sigma.to_string(),
            "blur_normal_power" => self.blur_normal_power.to_string(),
            "blur_variance_sigma" => self.blur_variance_sigma.to_string(),
            "ssao_offset" => self.ssao_offset.to_string(),
            "bounce_area" => self.bounce_area.to_string(),
            "bounce_patch" => match self.bounce_patch {
                BouncePatch::SolidAngle => "solid_angle".into(),
                BouncePatch::Disc => "disc".into(),
                BouncePatch::Fixed => "fixed".into(),
            },
            "bounce_source" => match self.bounce_source {
                BounceSource::Raw => "raw".into(),
                BounceSource::Blurred => "blurred".into(),
            },
            "shadow_bias_min" => self.shadow_bias_min.to_string(),
            "shadow_slope_bias" => self.shadow_slope_bias.to_string(),
            "shadow_normal_offset" => self.shadow_normal_offset.to_string(),
            "shadow_map_size" => self.shadow_map_size.to_string(),
            "shadow_cache" => onoff(self.shadow_cache),
            "shadow_samples" => self.shadow_samples.to_string(),
            "output" => self.output.name().into(),
            "main_rotation" => self.main_rotation.to_string(),
            "gtao_quality" => self.gtao_quality.name().into(),
            "gtao_falloff" => self.gtao_falloff.to_string(),
            "gtao_thickness" => self.gtao_thickness.to_string(),
            "gtao_multibounce" => onoff(self.gtao_multibounce),
            "do_scalar" => onoff(self.do_scalar),
            "specular" => onoff(self.specular),
            _ => return None,
        })
    }
}

impl fmt::Display for Settings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> =
            KNOWN.iter().filter_map(|d| self.get(d.key).map(|v| format!("{}={v}", d.key))).collect();
        write!(f, "{}", parts.join(" "))
    }
}

#[cfg(test)]
mod tests;
