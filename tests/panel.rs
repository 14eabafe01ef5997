//! The viewer panel's changes, without a window: a widget hands `key=value` to the
//! viewer's state (the settings table `--set` uses) and the state to the renderer,
//! so a record-time setting changes the frame without allocating and a mode change
//! builds the frame again. Validation on, as everywhere.

mod common;

use common::*;
use ssdo::settings::{kind_of, record_time, ValueKind};
use ssdo::viewer::state::ViewerState;
use ssdo::{Renderer, RendererOptions, Scene, Settings};

/// A value the panel's widget for `key` offers that differs from the current one: the
/// other switch state, another choice, or another number in the range.
fn offered(key: &str, state: &ViewerState) -> String {
    let current = state.settings.get(key).unwrap();
    match kind_of(key).unwrap() {
        ValueKind::Switch => if current == "on" { "off" } else { "on" }.into(),
        ValueKind::Choice(names) => names.iter().find(|n| **n != current).unwrap().to_string(),
        ValueKind::Number { min, max, integer, word } => {
            // Leaving the word starts from what it stands for, as the widget does.
            let v: f64 = if word == Some(current.as_str()) { state.radius() as f64 } else { current.parse().unwrap() };
            let stepped = if v != 0.0 && (v * 1.5) <= max { v * 1.5 } else { min + (max - min) * 0.25 };
            if integer {
                format!("{}", stepped.round() as i64)
            } else {
                format!("{}", stepped as f32)
            }
        }
        ValueKind::Text => panic!("{key}: a record-time setting typed as text"),
    }
}

#[test]
fn a_record_time_change_from_the_panel_allocates_nothing_and_a_mode_change_rebuilds() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let start = settings(&scene, &[]);
    let mut state = ViewerState::new(start.clone(), scene.lights.len(), scene.auto_radius());
    let mut r = Renderer::new(device.clone(), &scene, &start, 120, 68, RendererOptions::default()).unwrap();
    r.render().unwrap();
    let check = |s: &Settings| ssdo::plan_for_scene(&scene, s).map(|_| ()).map_err(|e| e.to_string());
    let passes_before: Vec<String> = r.plan().passes.iter().map(|p| p.name.clone()).collect();
    for key in record_time() {
        let value = offered(key, &state);
        let images = device.images_created();
        assert_eq!(state.set(key, &value, &check), Ok(true), "{key}={value} changes the settings");
        r.set_settings(&state.settings).unwrap();
        r.render().unwrap();
        assert_eq!(device.images_created(), images, "{key}={value} from the panel allocated images");
        let passes: Vec<String> = r.plan().passes.iter().map(|p| p.name.clone()).collect();
        assert_eq!(passes, passes_before, "{key}={value} changed the passes");
    }
    // The frame drawn is the one a renderer built with those settings from the start draws.
    let fresh = {
        let mut f =
            Renderer::new(device.clone(), &scene, &state.settings, 120, 68, RendererOptions::default()).unwrap();
        f.render().unwrap();
        f.read_display().unwrap()
    };
    assert_eq!(r.read_display().unwrap(), fresh, "the panel's changes draw what --set draws");

    let images = device.images_created();
    assert_eq!(state.set("mode", "ao", &check), Ok(true));
    r.set_settings(&state.settings).unwrap();
    r.render().unwrap();
    assert!(device.images_created() > images, "a new mode builds the frame again");
    let passes: Vec<String> = r.plan().passes.iter().map(|p| p.name.clone()).collect();
    assert!(passes != passes_before && !passes.iter().any(|p| p == "ssdo"), "{passes:?}");
    drop(r);
    assert_clean(&device);
}

#[test]
fn the_panel_refuses_what_the_frame_cannot_render_and_keeps_the_settings() {
    let scene = Scene::builtin().unwrap();
    let mut state = ViewerState::new(settings(&scene, &[]), scene.lights.len(), scene.auto_radius());
    let check = |s: &Settings| ssdo::plan_for_scene(&scene, s).map(|_| ()).map_err(|e| e.to_string());
    let before = state.settings.clone();
    // Out of range and unknown: the parser's message, nothing changed.
    let e = state.set("direction_steps", "15", &check).unwrap_err();
    assert!(e.starts_with("direction_steps=15"), "{e}");
    assert!(state.set("no_such_key", "1", &check).is_err());
    // An output this mode does not produce.
    let e = state.set("output", "gtao_visibility", &check).unwrap_err();
    assert!(e.contains("gtao_visibility"), "{e}");
    assert_eq!(state.settings, before);
    // A test output that a new mode does not produce falls back to the frame.
    assert_eq!(state.set("output", "visibility_raw", &check), Ok(true));
    assert_eq!(state.test_output.map(|i| ssdo::render::outputs::OUTPUTS[i].name), Some("visibility_raw"));
    assert_eq!(state.set("mode", "pbr", &check), Ok(true));
    assert_eq!(state.settings.output, ssdo::settings::Output::Final);
    assert_eq!(state.test_output, None);
    // Setting the value it has changes nothing.
    assert_eq!(state.set("mode", "pbr", &check), Ok(false));
}
