//! The settings that take one of a few named values, the sample counts and the light
//! selection.

/// A setting that takes one of a few names.
pub trait Named: Copy + 'static {
    /// Every value, in the order the messages list them.
    const ALL: &'static [Self];
    /// The name used on the command line and in scene files.
    fn name(self) -> &'static str;
}

/// samplingPhi × samplingTheta: the strata of the sample directions in elevation and
/// in azimuth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Samples {
    pub phi: u32,
    pub theta: u32,
}

impl Samples {
    /// `PHIxTHETA` (at most `MAX_SAMPLES` directions).
    pub fn parse(_key: &str, value: &str) -> Result<Samples, String> {
        super::parse_samples(value).map(|(phi, theta)| Samples { phi, theta })
    }

    /// N, the number of directions.
    pub fn count(self) -> u32 {
        self.phi * self.theta
    }
}

/// How the frame is shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Screen-space directional occlusion: equations 2 (and 3, 4).
    Ssdo,
    /// Screen-space ambient occlusion: equation 1.
    Ssao,
    /// Ambient occlusion as renderers use it, the fair baseline for SSDO: the SSAO kernel
    /// occludes the sky's diffuse light only; the point lights are shadowed by the same
    /// shadow maps as in SSDO mode.
    Ao,
    /// Physically based shading with no occlusion (the reference of the report's test rendering).
    Pbr,
    /// Ground-truth ambient occlusion (Jimenez et al. 2016), the baseline engines ship:
    /// the visible arc of each slice's horizons integrated against the cosine, and the
    /// sky's diffuse light looked up at the bent normal times the visibility; the point
    /// lights through the same shadow maps as SSDO's.
    Gtao,
}

impl Named for Mode {
    const ALL: &'static [Mode] = &[Mode::Ssdo, Mode::Ssao, Mode::Ao, Mode::Gtao, Mode::Pbr];
    fn name(self) -> &'static str {
        Mode::name(self)
    }
}

impl Mode {
    /// The name used on the command line and in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Ssdo => "ssdo",
            Mode::Ssao => "ssao",
            Mode::Ao => "ao",
            Mode::Pbr => "pbr",
            Mode::Gtao => "gtao",
        }
    }
}

/// The buffer the frame shows (`output`): the frame itself, or one of the buffers the
/// report's test rendering steps through (`render::outputs` says what each holds and
/// what the frame must run to make it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Output {
    Final,
    ViewDepth,
    Normal,
    Albedo,
    Coverage,
    SpecularF0,
    Roughness,
    BounceSenders,
    BackfaceDepth,
    LdirRaw,
    VisibilityRaw,
    DoRatioRaw,
    DoRatioBlurred,
    VisibilityBlurred,
    Ldiffuse,
    LindRaw,
    LindBlurred,
    ShadowRaw,
    ShadowBlurred,
    Lspecular,
    Lpbr,
    SsaoRaw,
    SsaoBlurred,
    GtaoVisibility,
    GtaoBentNormal,
    GtaoBlurred,
}

impl Output {
    /// Every output, in the order of `render::outputs::OUTPUTS` (the viewer's keys).
    pub const ALL: [Output; 26] = [
        Output::Final,
        Output::ViewDepth,
        Output::Normal,
        Output::Albedo,
        Output::Coverage,
        Output::SpecularF0,
        Output::Roughness,
        Output::BounceSenders,
        Output::BackfaceDepth,
        Output::LdirRaw,
        Output::VisibilityRaw,
        Output::DoRatioRaw,
        Output::DoRatioBlurred,
        Output::VisibilityBlurred,
        Output::Ldiffuse,
        Output::LindRaw,
        Output::LindBlurred,
        Output::ShadowRaw,
        Output::ShadowBlurred,
        Output::Lspecular,
        Output::Lpbr,
        Output::SsaoRaw,
        Output::SsaoBlurred,
        Output::GtaoVisibility,
        Output::GtaoBentNormal,
        Output::GtaoBlurred,
    ];

    /// The name `--output` and the `output` setting take.
    pub fn name(self) -> &'static str {
        match self {
            Output::Final => "final",
            Output::ViewDepth => "view_depth",
            Output::Normal => "normal",
            Output::Albedo => "albedo",
            Output::Coverage => "coverage",
            Output::SpecularF0 => "specular_f0",
            Output::Roughness => "roughness",
            Output::BounceSenders => "bounce_senders",
            Output::BackfaceDepth => "backface_depth",
            Output::LdirRaw => "ldir_raw",
            Output::VisibilityRaw => "visibility_raw",
            Output::DoRatioRaw => "do_ratio_raw",
            Output::DoRatioBlurred => "do_ratio_blurred",
            Output::VisibilityBlurred => "visibility_blurred",
            Output::Ldiffuse => "ldiffuse",
            Output::LindRaw => "lind_raw",
            Output::LindBlurred => "lind_blurred",
            Output::ShadowRaw => "shadow_raw",
            Output::ShadowBlurred => "shadow_blurred",
            Output::Lspecular => "lspecular",
            Output::Lpbr => "lpbr",
            Output::SsaoRaw => "ssao_raw",
            Output::SsaoBlurred => "ssao_blurred",
            Output::GtaoVisibility => "gtao_visibility",
            Output::GtaoBentNormal => "gtao_bent_normal",
            Output::GtaoBlurred => "gtao_blurred",
        }
    }

    /// The output called `name`.
    pub fn from_name(name: &str) -> Option<Output> {
        Output::ALL.into_iter().find(|o| o.name() == name)
    }
}

/// Which lights are on: `all`, `none`, or a list of indices into the scene's lights.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LightSelection {
    All,
    Only(Vec<usize>),
}

impl LightSelection {
    /// `all`, `none` (or nothing), or light indices such as `0,2`.
    pub fn parse(key: &str, value: &str) -> Result<LightSelection, String> {
        let v = value.trim().to_ascii_lowercase();
        Ok(match v.as_str() {
            "all" => LightSelection::All,
            "none" | "" => LightSelection::Only(Vec::new()),
            list => {
                let mut out = Vec::new();
                for part in list.split(',') {
                    let i: usize = part.trim().parse().map_err(|_| {
                        format!("{key}: \"{part}\" is not a light index (expected all, none or e.g. 0,2)")
                    })?;
                    out.push(i);
                }
                out.sort_unstable();
                out.dedup();
                LightSelection::Only(out)
            }
        })
    }

    /// Whether light `index` is on.
    pub fn is_on(&self, index: usize) -> bool {
        match self {
            LightSelection::All => true,
            LightSelection::Only(list) => list.contains(&index),
        }
    }

    /// Checks that every listed light exists among `count` scene lights.
    pub fn check(&self, count: usize) -> Result<(), String> {
        let LightSelection::Only(list) = self else { return Ok(()) };
        match list.iter().find(|i| **i >= count) {
            Some(bad) if count == 0 => Err(format!("lights: light {bad} does not exist (the scene has no lights)")),
            Some(bad) => Err(format!(
                "lights: light {bad} does not exist (the scene has {count} light{}, numbered 0 to {})",
                if count == 1 { "" } else { "s" },
                count - 1
            )),
            None => Ok(()),
        }
    }

    /// Switches light `index` on or off, given `count` lights in the scene.
    pub fn toggle(&mut self, index: usize, count: usize) {
        let mut on: Vec<usize> = (0..count).filter(|i| self.is_on(*i)).collect();
        if let Some(pos) = on.iter().position(|i| *i == index) {
            on.remove(pos);
        } else if index < count {
            on.push(index);
            on.sort_unstable();
        }
        *self = if on.len() == count { LightSelection::All } else { LightSelection::Only(on) };
    }
}

/// What one occluded sample's sender stands for in equation 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BouncePatch {
    /// The solid angle of one sample direction, Δω = 2π/N (times the sender's facing):
    /// the hemisphere the DO samples split, as the rendering equation integrates it.
    SolidAngle,
    /// A disc of radius r_max split among the N samples: A_s = π r_max² / N, seen at
    /// the sender's distance (A_s cos θ_s / d², at most Δω).
    Disc,
    /// The report's fixed A_s = `bounce_area` (does not follow r_max).
    Fixed,
}

/// GTAO's slices × steps per side, XeGTAO's quality presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GtaoQuality {
    /// 1 slice, 2 steps per side.
    Low,
    /// 2 slices, 2 steps.
    Medium,
    /// 3 slices, 3 steps.
    High,
    /// 9 slices, 3 steps.
    Ultra,
}

impl GtaoQuality {
    /// (slices, steps per side).
    pub fn slices_steps(self) -> (u32, u32) {
        match self {
            GtaoQuality::Low => (1, 2),
            GtaoQuality::Medium => (2, 2),
            GtaoQuality::High => (3, 3),
            GtaoQuality::Ultra => (9, 3),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            GtaoQuality::Low => "low",
            GtaoQuality::Medium => "medium",
            GtaoQuality::High => "high",
            GtaoQuality::Ultra => "ultra",
        }
    }
}

/// Where the bounce pass reads the sender's L_dir from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BounceSource {
    Raw,
    Blurred,
}

impl Named for GtaoQuality {
    const ALL: &'static [GtaoQuality] = &[GtaoQuality::Low, GtaoQuality::Medium, GtaoQuality::High, GtaoQuality::Ultra];
    fn name(self) -> &'static str {
        GtaoQuality::name(self)
    }
}

impl Named for BounceSource {
    const ALL: &'static [BounceSource] = &[BounceSource::Raw, BounceSource::Blurred];
    fn name(self) -> &'static str {
        match self {
            BounceSource::Raw => "raw",
            BounceSource::Blurred => "blurred",
        }
    }
}

impl Named for BouncePatch {
    const ALL: &'static [BouncePatch] = &[BouncePatch::SolidAngle, BouncePatch::Disc, BouncePatch::Fixed];
    fn name(self) -> &'static str {
        match self {
            BouncePatch::SolidAngle => "solid_angle",
            BouncePatch::Disc => "disc",
            BouncePatch::Fixed => "fixed",
        }
    }
}

impl Named for Output {
    const ALL: &'static [Output] = &Output::ALL;
    fn name(self) -> &'static str {
        Output::name(self)
    }
}
