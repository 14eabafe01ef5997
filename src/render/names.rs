//! The names of the images the built-in passes create, each with what it holds. An
//! image is created, with its format and size, by the pass that writes it (see
//! [`super::graph`]); a name is only how the frame, `--output`, the read-back and the
//! tests find it. A new pass names its images with a new `ImageName` of its own: this
//! list is not a registry to extend.

use std::fmt;

/// The name of a pass of the frame graph. Each pass's file declares the names of its
/// passes as constants, and the frame names a pass it leaves out by that constant: a
/// pass that does not exist cannot be named (`tests/source.rs` checks that the frame's
/// builders construct none of their own).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PassName(pub &'static str);

impl fmt::Display for PassName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

/// The name of an image of the frame graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ImageName(pub &'static str);

impl ImageName {
    /// Hardware depth of the G-buffer pass, reused by the back-face pass.
    pub const DEPTH: ImageName = ImageName("depth");
    /// Linear view depth of the nearest front face (−z in view space; `far` where empty)
    /// and its change across one pixel.
    pub const VIEW_DEPTH: ImageName = ImageName("view_depth");
    /// View-space normal (xyz) and linear depth at half precision (w; 0 where empty,
    /// negative where the surface sends no indirect light).
    pub const NORMAL: ImageName = ImageName("normal");
    /// Albedo ρ (sRGB-encoded) and the coverage mask of §2.2.1 in alpha.
    pub const ALBEDO: ImageName = ImageName("albedo");
    /// Specular F0 (rgb) and GGX roughness (a).
    pub const MATERIAL: ImageName = ImageName("material");
    /// Linear view depth of the nearest back face (depth peeling, report fig. 5).
    pub const BACKFACE_DEPTH: ImageName = ImageName("backface_depth");
    /// Front depth, its change across one pixel and back-face depth (rgb), with coarser
    /// levels of single texels of the finer: the far field of the occluder test. With a
    /// wide view, its front and back depths in layer 1 (level 0).
    pub const DEPTH_PYRAMID: ImageName = ImageName("depth_pyramid");
    /// λ_i·ω_i per tile pixel, one layer per sample (§2.2.2).
    pub const SAMPLE_DIRECTIONS: ImageName = ImageName("sample_directions");
    /// L_dir of equation 2 (rgb) and plain DO visibility (a).
    pub const LDIR_RAW: ImageName = ImageName("ldir_raw");
    /// L_dir over the same sum with every direction visible (rgb, per channel; 1 where
    /// nothing is occluded) and visibility (a): the part of L_dir the blur may smooth.
    pub const DO_RATIO: ImageName = ImageName("do_ratio");
    /// The ratio after the geometry-aware blur.
    pub const DO_RATIO_BLURRED: ImageName = ImageName("do_ratio_blurred");
    /// Lambertian radiance of the lights (each with its shadow factor) and the whole
    /// sky, no occlusion: the blurred ratio times this is the frame's L_dir.
    pub const LDIFFUSE: ImageName = ImageName("ldiffuse");
    /// The DO ratio, L_dir and L_ind at half resolution (half_resolution; texel (x, y)
    /// is pixel (2x, 2y)), before the upsample makes `do_ratio` and `lind_raw` of them.
    pub const DO_RATIO_HALF: ImageName = ImageName("do_ratio_half");
    pub const LDIR_HALF: ImageName = ImageName("ldir_half");
    pub const LIND_HALF: ImageName = ImageName("lind_half");
    /// The half-sized DO ratio and L_ind after the blur (half_resolution without temporal
    /// accumulation: the blur runs before the upsample).
    pub const DO_RATIO_BLURRED_HALF: ImageName = ImageName("do_ratio_blurred_half");
    pub const LIND_BLURRED_HALF: ImageName = ImageName("lind_blurred_half");
    /// Which samples DO found occluded, for the bounce: bit i for sample i < 64 with one
    /// point per direction, else nibble i (i < 16) holding 1 + the occluding step.
    pub const OCCLUDER_MASK: ImageName = ImageName("occluder_mask");
    /// L_ind of equation 3.
    pub const LIND_RAW: ImageName = ImageName("lind_raw");
    pub const LIND_BLURRED: ImageName = ImageName("lind_blurred");
    /// Cube shadow maps: six layers per shadow-casting light, light distance / range.
    pub const SHADOW_MAP: ImageName = ImageName("shadow_map");
    /// The sky cameras' depths: one layer per direction (passes/sky_cameras.rs).
    pub const SKY_CAMERAS: ImageName = ImageName("sky_cameras");
    /// Per-light shadow factor (channel = shadow slot; 1 = in shadow).
    pub const SHADOW_RAW: ImageName = ImageName("shadow_raw");
    pub const SHADOW_BLURRED: ImageName = ImageName("shadow_blurred");
    /// The same at half resolution (half_resolution), before the upsample.
    pub const SHADOW_RAW_HALF: ImageName = ImageName("shadow_raw_half");
    pub const SHADOW_BLURRED_HALF: ImageName = ImageName("shadow_blurred_half");
    /// SSAO occlusion of equation 1.
    pub const SSAO_RAW: ImageName = ImageName("ssao_raw");
    pub const SSAO_BLURRED: ImageName = ImageName("ssao_blurred");
    /// The same at half resolution (half_resolution), before the upsample.
    pub const SSAO_RAW_HALF: ImageName = ImageName("ssao_raw_half");
    pub const SSAO_BLURRED_HALF: ImageName = ImageName("ssao_blurred_half");
    /// GTAO's bent normal (xyz, view space, unit) and visibility (w, the slices' mean
    /// cosine-weighted visible arc; up to π/2 per slice on a tilted plane before the
    /// blur averages the slices' directions).
    pub const GTAO_RAW: ImageName = ImageName("gtao_raw");
    pub const GTAO_RAW_HALF: ImageName = ImageName("gtao_raw_half");
    /// GTAO's bent normal and visibility after the geometry-aware blur.
    pub const GTAO_BLURRED: ImageName = ImageName("gtao_blurred");
    pub const GTAO_BLURRED_HALF: ImageName = ImageName("gtao_blurred_half");
    /// The half-way result of every separable blur (after the horizontal pass), shared:
    /// the blurs run one after another.
    pub const BLUR_SCRATCH: ImageName = ImageName("blur_scratch");
    /// The second buffer's half-way result in a blur of two buffers.
    pub const BLUR_SCRATCH2: ImageName = ImageName("blur_scratch_2");
    /// The same for the blurs of half-sized images (half_resolution).
    pub const BLUR_SCRATCH_HALF: ImageName = ImageName("blur_scratch_half");
    pub const BLUR_SCRATCH_HALF2: ImageName = ImageName("blur_scratch_half_2");
    /// GGX specular radiance of the point lights and the sky.
    pub const LSPECULAR: ImageName = ImageName("lspecular");
    /// PBR reference radiance, no occlusion.
    pub const LPBR: ImageName = ImageName("lpbr");
    /// fColor: the frame's radiance (equation 4, or 1 in SSAO mode).
    pub const FINAL: ImageName = ImageName("final");
    /// What is shown, sRGB: the final frame or a test-rendering output.
    pub const DISPLAY: ImageName = ImageName("display");

    /// The half-sized image (half_resolution) that stands for this full-sized one, which
    /// a view of it upsamples: `do_ratio_half` for `do_ratio`, and so on.
    pub fn half_sized(self) -> Option<ImageName> {
        const PAIRS: [(ImageName, ImageName); 11] = [
            (ImageName::DO_RATIO_HALF, ImageName::DO_RATIO),
            (ImageName::LDIR_HALF, ImageName::LDIR_RAW),
            (ImageName::LIND_HALF, ImageName::LIND_RAW),
            (ImageName::DO_RATIO_BLURRED_HALF, ImageName::DO_RATIO_BLURRED),
            (ImageName::LIND_BLURRED_HALF, ImageName::LIND_BLURRED),
            (ImageName::SHADOW_RAW_HALF, ImageName::SHADOW_RAW),
            (ImageName::SHADOW_BLURRED_HALF, ImageName::SHADOW_BLURRED),
            (ImageName::SSAO_RAW_HALF, ImageName::SSAO_RAW),
            (ImageName::SSAO_BLURRED_HALF, ImageName::SSAO_BLURRED),
            (ImageName::GTAO_RAW_HALF, ImageName::GTAO_RAW),
            (ImageName::GTAO_BLURRED_HALF, ImageName::GTAO_BLURRED),
        ];
        PAIRS.iter().find(|(_, full)| *full == self).map(|(half, _)| *half)
    }

    /// The name as text.
    pub fn name(self) -> &'static str {
        self.0
    }
}

impl fmt::Display for ImageName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}
