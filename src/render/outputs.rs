//! The buffers a user can look at (`--output NAME`, the viewer's test rendering).

use super::names::ImageName;
use crate::settings::{Mode, Output};

/// How a buffer is turned into a picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Linear radiance, times the exposure, sRGB-encoded.
    Radiance,
    /// A colour in [0, 1] shown as it is.
    Color,
    /// One channel in [0, 1] as grey.
    Channel(u32),
    /// A unit vector as 0.5 + 0.5·v.
    SignedVector,
    /// Linear depth on a log scale.
    Depth,
    /// White where one channel is above zero.
    Mask(u32),
}

/// One output of the test rendering.
#[derive(Clone, Copy, Debug)]
pub struct OutputInfo {
    pub name: &'static str,
    pub target: ImageName,
    pub view: View,
    pub description: &'static str,
    /// What the frame must run for this output to exist, for the listing.
    pub needs: &'static str,
    /// Scale applied before display (with the exposure): indirect light is dim.
    pub gain: f32,
}

/// Every output, in the order the viewer's left/right keys step through them.
pub const OUTPUTS: &[OutputInfo] = &[
    OutputInfo {
        name: "final",
        target: ImageName::FINAL,
        view: View::Radiance,
        description: "fColor: the frame (equation 4; equation 1 in SSAO mode; L_pbr in PBR mode; the AO and GTAO modes' sums)",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "view_depth",
        target: ImageName::VIEW_DEPTH,
        view: View::Depth,
        description: "G-buffer: linear view depth (log scale)",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "normal",
        target: ImageName::NORMAL,
        view: View::SignedVector,
        description: "G-buffer: view-space normal",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "albedo",
        target: ImageName::ALBEDO,
        view: View::Color,
        description: "G-buffer: albedo rho",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "coverage",
        target: ImageName::ALBEDO,
        view: View::Mask(3),
        description: "G-buffer: coverage mask in albedo alpha (report 2.2.1): white where a surface was drawn",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "specular_f0",
        target: ImageName::MATERIAL,
        view: View::Color,
        description: "G-buffer: specular reflectance F0",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "roughness",
        target: ImageName::MATERIAL,
        view: View::Channel(3),
        description: "G-buffer: GGX roughness",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "bounce_senders",
        target: ImageName::NORMAL,
        view: View::Mask(3),
        description: "G-buffer: surfaces that send indirect light (the per-object bounce flag, sign of normal w)",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "backface_depth",
        target: ImageName::BACKFACE_DEPTH,
        view: View::Depth,
        description: "back-face depth for depth peeling (report fig. 5)",
        needs: "mode=ssdo, backface=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "ldir_raw",
        target: ImageName::LDIR_RAW,
        view: View::Radiance,
        description:
            "L_dir of equation 2 before the blur (with the bounce's prefiltered senders, black where nothing sends)",
        needs: "mode=ssdo",
        gain: 1.0,
    },
    OutputInfo {
        name: "visibility_raw",
        target: ImageName::DO_RATIO,
        view: View::Channel(3),
        description: "plain directional occlusion: mean visibility V over the cosine-distributed directions",
        needs: "mode=ssdo",
        gain: 1.0,
    },
    OutputInfo {
        name: "do_ratio_raw",
        target: ImageName::DO_RATIO,
        view: View::Color,
        description: "L_dir over its value with nothing occluded (the part the blur smooths), per channel",
        needs: "mode=ssdo",
        gain: 1.0,
    },
    OutputInfo {
        name: "do_ratio_blurred",
        target: ImageName::DO_RATIO_BLURRED,
        view: View::Color,
        description: "the DO ratio after the geometry-aware blur",
        needs: "mode=ssdo, blur=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "visibility_blurred",
        target: ImageName::DO_RATIO_BLURRED,
        view: View::Channel(3),
        description: "DO visibility after the geometry-aware blur",
        needs: "mode=ssdo, blur=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "ldiffuse",
        target: ImageName::LDIFFUSE,
        view: View::Radiance,
        description: "Lambertian radiance with shadows and no occlusion (L_dir = DO ratio x this)",
        needs: "mode=ssdo",
        gain: 1.0,
    },
    OutputInfo {
        name: "lind_raw",
        target: ImageName::LIND_RAW,
        view: View::Radiance,
        description: "L_ind of equation 3 before the blur (shown 8x brighter)",
        needs: "mode=ssdo, bounce=on",
        gain: 8.0,
    },
    OutputInfo {
        name: "lind_blurred",
        target: ImageName::LIND_BLURRED,
        view: View::Radiance,
        description: "L_ind after the geometry-aware blur (shown 8x brighter)",
        needs: "mode=ssdo, bounce=on, blur=on",
        gain: 8.0,
    },
    OutputInfo {
        name: "shadow_raw",
        target: ImageName::SHADOW_RAW,
        view: View::Color,
        description:
            "shadow factor per shadow-casting light, 1 where in shadow and 0 where lit (slots 0, 1, 2 in red, green, blue), after the bias and the DO correction",
        needs: "mode=ssdo, shadows=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "shadow_blurred",
        target: ImageName::SHADOW_BLURRED,
        view: View::Color,
        description: "per-light shadow factors (1 where in shadow) after the geometry-aware blur",
        needs: "mode=ssdo, shadows=on, blur=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "lspecular",
        target: ImageName::LSPECULAR,
        view: View::Radiance,
        description: "GGX specular of the lights and the sky",
        needs: "mode=ssdo",
        gain: 1.0,
    },
    OutputInfo {
        name: "lpbr",
        target: ImageName::LPBR,
        view: View::Radiance,
        description: "PBR reference: diffuse + specular, no occlusion",
        needs: "any mode",
        gain: 1.0,
    },
    OutputInfo {
        name: "ssao_raw",
        target: ImageName::SSAO_RAW,
        view: View::Channel(0),
        description: "SSAO occlusion of equation 1 before the blur (white = occluded)",
        needs: "mode=ssao",
        gain: 1.0,
    },
    OutputInfo {
        name: "ssao_blurred",
        target: ImageName::SSAO_BLURRED,
        view: View::Channel(0),
        description: "SSAO occlusion after the geometry-aware blur",
        needs: "mode=ssao, blur=on",
        gain: 1.0,
    },
    OutputInfo {
        name: "gtao_visibility",
        target: ImageName::GTAO_RAW,
        view: View::Channel(3),
        description: "GTAO visibility before the blur: the slices' mean cosine-weighted visible arc (white = open)",
        needs: "mode=gtao",
        gain: 1.0,
    },
    OutputInfo {
        name: "gtao_bent_normal",
        target: ImageName::GTAO_RAW,
        view: View::SignedVector,
        description: "GTAO bent normal before the blur: the mean open direction, view space",
        needs: "mode=gtao",
        gain: 1.0,
    },
    OutputInfo {
        name: "gtao_blurred",
        target: ImageName::GTAO_BLURRED,
        view: View::Channel(3),
        description: "GTAO visibility after the geometry-aware blur",
        needs: "mode=gtao, blur=on",
        gain: 1.0,
    },
];

/// The output called `name`.
pub fn find(name: &str) -> Option<&'static OutputInfo> {
    OUTPUTS.iter().find(|o| o.name == name)
}

/// What output `o` shows (`OUTPUTS` lists them in the order of `Output::ALL`, which a
/// test holds it to).
pub fn info(o: Output) -> &'static OutputInfo {
    &OUTPUTS[o as usize]
}

/// The target that holds output `o` in `mode` (in PBR mode the frame is L_pbr).
pub fn target_in(o: &OutputInfo, mode: Mode) -> ImageName {
    if o.target == ImageName::FINAL && mode == Mode::Pbr {
        ImageName::LPBR
    } else {
        o.target
    }
}

/// The listing printed by `--list-outputs`.
pub fn listing() -> String {
    let width = OUTPUTS.iter().map(|o| o.name.len()).max().unwrap_or(0);
    OUTPUTS
        .iter()
        .map(|o| format!("{:width$}  {}  [{}]", o.name, o.description, o.needs))
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_output_has_its_row_in_order() {
        assert_eq!(OUTPUTS.len(), Output::ALL.len());
        for (row, o) in OUTPUTS.iter().zip(Output::ALL) {
            assert_eq!(row.name, o.name());
            assert_eq!(info(o).name, o.name());
            assert_eq!(Output::from_name(row.name), Some(o));
        }
    }
}
